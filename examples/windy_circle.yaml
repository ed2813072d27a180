# The paper's circle, fault-free, in a 3 m/s wind with moderate turbulence (the low-altitude Dryden
# model of MIL-F-8785C) and a 2 m/s cross gust at 30 s. Fly it with
#   build/apps/supertwist run examples/windy_circle.yaml --out out/windy
# The vehicle's lift is C_L = 0.01 N s^2/m^2 from the horizontal air-relative speed, not the paper's
# C_L = 1.2 (identified below 0.5 m/s): at 3 m/s that would push 10.8 N down, more than the 7.8 N
# the vehicle weighs, and the default vehicle does not survive a 2 m/s wind (README "Wind").
name: windy_circle
description: "paper's circle, no fault, 3 m/s wind along +x, moderate turbulence, 2 m/s gust along +y at 30 s"
duration: 60
vehicle: {c_lift: 0.01, lift: horizontal}   # the controller's model takes c_lift 0.01 too
fault: {type: none}
wind:
  mean: [3, 0, 0]            # [m/s], where the air moves to
  turbulence: moderate       # none | light | moderate | severe, or {sigma: [u, v, w], length: [u, v, w]}
  gust: {amplitude: 2, direction: [0, 1, 0], start: 30, length: 2}   # 1 - cos, peak at 31 s
phases: [[0, 15], [15, 30], [30, 45], [45, 60]]
