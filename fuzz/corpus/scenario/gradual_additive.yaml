# Paper, Section IV, Fig. 2(b): gradual additive loss, 0 -> 1.0 m/s^2 over 15 s (15-30 s), then
# removed at the same rate (30-45 s); compensation on until 30 s.
name: gradual_additive
description: "Gradual additive loss 0 -> 1.0 m/s^2 over 15 s and back; compensation on until 30 s"
fault:
  type: additive
  shape: gradual
  magnitude: 1.0   # m/s^2 at the peak
  start: 15
  end: 45
  ramp: 15         # s, up and down at the same rate
compensation: {on: 0, off: 30}
