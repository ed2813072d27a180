# A short flight for `supertwist sitl` + `supertwist fly` (README "Flying a PX4 vehicle"): 20 s on
# the paper's circle (r = 1 m, 0.5 rad/s, centre [0, 0, 1.5] m) with the paper's abrupt additive
# thrust loss of 1.0 m/s^2 (f_loss = M * 1.0 N) from 5 s to 16 s; compensation on until 12 s, so
# 5-12 s shows the compensated fault and 12-16 s the same fault uncompensated. The loopback tests
# (tests/cli/fly_sitl_*.sh) fly this file. Everything not written here takes its default.
#   build/apps/supertwist sitl --scenario examples/fly_short.yaml --once --max-time 60 &
#   build/apps/supertwist fly --scenario examples/fly_short.yaml --arm --out out/fly
name: fly_short
description: "20 s: abrupt additive loss 1.0 m/s^2, 5-16 s; compensation on until 12 s"
duration: 20
fault: {type: additive, shape: abrupt, magnitude: 1.0, start: 5, end: 16}
compensation: {on: 0, off: 12}
phases: [[0, 5], [5, 12], [12, 16], [16, 20]]
