# The paper's flight without any fault: the circle x_d = [cos 0.5t, sin 0.5t, 1.5] m for 60 s,
# compensation on until 30 s as in the four fault flights.
name: nominal
description: "Paper circle, no fault; compensation on until 30 s"
fault:
  type: none
compensation: {on: 0, off: 30}
