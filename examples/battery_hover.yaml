# A 10-minute hover on an 1800 mAh 4S pack drained from full to 6 %, no fault: the battery's sag
# takes thrust away slowly (the motors give 68 % of their full-charge thrust at the end), a real loss
# the observer follows that is not a fault. PX4's battery compensation (MC_BAT_SCALE_EN) is on. Fly
# it with
#   build/apps/supertwist run examples/battery_hover.yaml --out out/battery
# On 1700 mAh without the compensation the pack reaches its steep last percent: the paper's observer
# cannot keep up and the vehicle comes down at 588 s (a landing at 0.24 m/s).
name: battery_hover
description: "10 min hover at 1.5 m on an 1800 mAh 4S pack, PX4's battery compensation on, no fault"
duration: 600
trajectory: {type: hover, position: [0, 0, 1.5]}
fault: {type: none}
battery: {enabled: true, cells: 4, capacity: 1800, initial_charge: 1.0, internal_resistance: 0.06, hover_power: 150, px4_compensation: true}
phases: [[0, 100], [100, 300], [300, 500], [500, 600]]
log: {decimation: 20}            # a row every 0.1 s
