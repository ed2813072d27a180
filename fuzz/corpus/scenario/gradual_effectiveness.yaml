# Paper, Section IV, Fig. 2(d): effectiveness from 100 % to 90 % over 15 s (15-30 s), back to
# 100 % at the same rate (30-45 s); compensation on until 30 s.
name: gradual_effectiveness
description: "Gradual effectiveness loss 0 -> 10 % over 15 s and back; compensation on until 30 s"
fault:
  type: effectiveness
  shape: gradual
  magnitude: 0.10
  start: 15
  end: 45
  ramp: 15
compensation: {on: 0, off: 30}
