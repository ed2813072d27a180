# The healthy circle in light turbulence and a 2-3 m/s wind, on a 4S pack drained from full to
# nearly empty over the 300 s flight (the motors lose about a third of their thrust): the slow, real
# loss of a battery's sag must not raise the alarm; the thrust-margin failsafe lands the vehicle
# when the pack can no longer give twice its weight. 24 runs of 300 s: 2 flight-hours. Run it
# with
#   build/apps/supertwist sweep campaigns/false_alarms_battery.yaml --out out/false_alarms_battery --jobs 2
name: false_alarms_battery
scenario:
  duration: 300
  vehicle: {c_lift: 0.01, lift: horizontal}
  fault: {type: none}
  compensation: {off: never}
  wind: {mean: [2.5, 0, 0], turbulence: light}
  battery: {enabled: true, cells: 4, capacity: 900, initial_charge: 1.0, hover_power: 150}
  phases: [[0, 300]]
  log: {decimation: 200}
runs: 24
seed: 2
parameters:
  wind.mean[0]: {uniform: [2, 3]}             # [m/s]
  observer: {grid: [{design: paper}, {design: adaptive}]}
