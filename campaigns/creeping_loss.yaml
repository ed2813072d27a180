# Hover at 1.5 m while the motors' effectiveness creeps from 0 to 85 % lost over 40 s: with the
# thrust-margin failsafe the vehicle must land, without it it falls. 20 runs (failsafe on and off x
# 10 seeds). Run it with
#   build/apps/supertwist sweep campaigns/creeping_loss.yaml --out out/creeping_loss --jobs 2
name: creeping_loss
scenario:
  duration: 60
  vehicle: {lift: horizontal}                 # a plant that falls as a real one does
  trajectory: {type: hover, position: [0, 0, 1.5]}
  fault: {type: effectiveness, shape: gradual, magnitude: 0.85, start: 0, end: 60, ramp: 40}
  compensation: {off: never}
  phases: [[0, 60]]
  log: {decimation: 200}
runs: 20
seed: 4
parameters:
  failsafe: {grid: [{enabled: true}, {enabled: false}]}
