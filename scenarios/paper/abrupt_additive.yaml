# Paper, Section IV, Fig. 2(a): abrupt additive thrust loss of 1.0 m/s^2 (f_loss = M * 1.0 N),
# injected at 15 s over a 0.1 s ramp and removed at 45 s; compensation on until 30 s.
# Everything not written here takes its default (the paper's values, docs/design.md's vehicle).
name: abrupt_additive
description: "Abrupt additive loss 1.0 m/s^2, 15-45 s; compensation on until 30 s"
fault:
  type: additive
  shape: abrupt
  magnitude: 1.0   # m/s^2
  start: 15
  end: 45
compensation: {on: 0, off: 30}
