# How fast the fault alarm sees an abrupt loss of effectiveness of 10-30 % of the hover thrust,
# flying the paper's circle in light turbulence and a 2.5 m/s wind, with each observer design.
# 64 runs (4 sizes x 2 designs x 8 seeds). Run it with
#   build/apps/supertwist sweep campaigns/detection.yaml --out out/detection --jobs 2
name: detection
scenario:
  duration: 30
  vehicle: {c_lift: 0.01, lift: horizontal}
  fault: {type: effectiveness, shape: abrupt, magnitude: 0.1, start: 15, end: 30}
  compensation: {off: never}
  wind: {mean: [2.5, 0, 0], turbulence: light}
  phases: [[0, 15], [15, 30]]
  log: {decimation: 200}
runs: 64
seed: 3
parameters:
  fault.magnitude: {grid: [0.1, 0.15, 0.2, 0.3]}
  observer: {grid: [{design: paper}, {design: adaptive}]}
