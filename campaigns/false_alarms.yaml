# Fault-free flights of the paper's circle in moderate turbulence and a 2-3 m/s mean wind, both
# observer designs: how often the fault alarm cries wolf, and whether the thrust-margin failsafe
# ever lands a healthy vehicle. 24 runs of 300 s: 2 flight-hours. Run it with
#   build/apps/supertwist sweep campaigns/false_alarms.yaml --out out/false_alarms --jobs 2
name: false_alarms
scenario:
  duration: 300
  vehicle: {c_lift: 0.01, lift: horizontal}   # a physical lift for a 250-class quadrotor
  fault: {type: none}
  compensation: {off: never}
  wind: {mean: [2.5, 0, 0], turbulence: moderate}
  phases: [[0, 300]]
  log: {decimation: 200}
runs: 24
seed: 1
parameters:
  wind.mean[0]: {uniform: [2, 3]}             # [m/s]
  observer: {grid: [{design: paper}, {design: adaptive}]}
