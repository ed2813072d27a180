# Paper, Section IV, Fig. 2(c): abrupt effectiveness loss of 10 % (f_loss = 0.10 * f_th),
# 15-45 s over a 0.1 s ramp; compensation on until 30 s.
name: abrupt_effectiveness
description: "Abrupt effectiveness loss 10 %, 15-45 s; compensation on until 30 s"
fault:
  type: effectiveness
  shape: abrupt
  magnitude: 0.10  # delta k
  start: 15
  end: 45
compensation: {on: 0, off: 30}
