# How much model mismatch, sensor latency and attitude gain does the paper's method tolerate?
# 200 flights of the paper's abrupt-additive experiment with the compensation kept on, each with
# its own plant, model and fault.
#   build/apps/supertwist sweep campaigns/mismatch.yaml --out out/mismatch
# Paths are relative to this file's folder; parameter names are those of the resolved scenario.yaml
# (list elements as key[i]).
name: mismatch
base: ../scenarios/paper/abrupt_additive.yaml   # or   scenario: {fault: {type: additive}}
overrides:                                      # merged into the base, key by key
  compensation: {off: never}                    # the paper switches it off at 30 s
runs: 200
seed: 1                                         # the campaign's seed: run i depends on (campaign, i) only
parameters:
  vehicle.mass: {uniform: [0.72, 0.88]}         # plant mass; the controller's model keeps 0.80
  vehicle.inertia[2]: {normal: [5.0e-3, 2.5e-4]}
  model.c_lift: {normal: [1.2, 0.12]}           # controller's C_L against the plant's 1.2
  model.c_drag: {uniform: [0.02, 0.06]}
  fault.magnitude: {grid: [0.5, 1.0]}           # additive loss [m/s^2] (the paper's is 1.0)
  fault.start: {uniform: [10, 20]}
  sensors.latency: {grid: [0.0, 0.01, 0.02]}
  stc.lambda_omega: {uniform: [1, 4]}
