# Losses of effectiveness of 30-90 % reached in 0.5-40 s while hovering at 1.5 m, with the
# thrust-margin failsafe and without it: which ones it turns from a crash into a landing, and the
# worst touchdown. 80 runs (5 sizes x 4 ramps x 2 x 2 designs). Run it with
#   build/apps/supertwist sweep campaigns/fault_growth.yaml --out out/fault_growth --jobs 2
name: fault_growth
scenario:
  duration: 60
  vehicle: {lift: horizontal}
  trajectory: {type: hover, position: [0, 0, 1.5]}
  fault: {type: effectiveness, shape: gradual, magnitude: 0.5, start: 5, end: 60, ramp: 10}
  compensation: {off: never}
  phases: [[0, 60]]
  log: {decimation: 200}
runs: 80
seed: 5
parameters:
  fault.magnitude: {grid: [0.3, 0.5, 0.7, 0.8, 0.9]}
  fault.ramp: {grid: [0.5, 5, 20, 40]}
  failsafe: {grid: [{enabled: true}, {enabled: false}]}
  observer: {grid: [{design: paper}, {design: adaptive}]}
