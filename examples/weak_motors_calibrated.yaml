# Hover calibration: the motors are 20 % weaker than the controller's thrust.hover says (the
# vehicle's motor_max_thrust is 5.6 N, not the 7.0 N the hover thrust 0.2803 was found with: the
# true hover thrust is 0.80 * 9.81 / (4 * 5.6) = 0.3504). Uncalibrated, the observer sees a
# constant 2 N "loss" from the start: the paper's flight drops 0.5 m, its RMS altitude error over
# 0-15 s is 0.21 m, and it crashes once the compensation is switched off at 30 s.
# thrust.calibrate_hover first hovers 5 s at trajectory(0), takes the hover thrust the observer
# implies (the median over the hover's second half; refused if more than 30 % from thrust.hover
# or still moving), sets the normaliser to it, resets the observer and the altitude integrator,
# holds trajectory(0) until the altitude has settled (the paper's slow observer let the vehicle
# sag while it caught up: 12 cm low after the 5 s) and then flies the paper's abrupt additive
# flight, its t = 0 after all this. Fly it with
#   build/apps/supertwist run examples/weak_motors_calibrated.yaml --out out/weak_motors
name: weak_motors_calibrated
description: "Motors 20 % weaker than thrust.hover says, hover calibration 5 s; abrupt additive loss 1.0 m/s^2, 15-45 s"
vehicle: {motor_max_thrust: 5.6}   # the true plant: hover thrust 0.3504
thrust: {hover: 0.2803, calibrate_hover: 5}   # what the controller believes; hover this long first [s]
fault: {type: additive, shape: abrupt, magnitude: 1.0, start: 15, end: 45}   # mission time
compensation: {on: 0, off: 30}
