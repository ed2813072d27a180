# The fault envelope in a third of a second: 12 flights of 25 s around the paper's circle, each with one
# of three thrust losses acting 5-15 s (abrupt 2 N additive, abrupt 20 % effectiveness, 1 N
# additive coming on and going at 0.5 N/s), flown by the super-twisting controller with the paper's
# observer and with the adaptive one, and by the cascaded PID baseline. The plant is off from the
# controller's model as in campaigns/envelope.yaml. From the repository:
#   supertwist sweep campaigns/envelope_quick.yaml --out out/envelope_quick
#   cat out/envelope_quick/aggregate.md      # ends with the per-cell table (also cells.csv)
# An additive fault.magnitude is an acceleration [m/s^2]: the loss in newtons is magnitude x the
# mass 0.8 kg (2.5 -> 2 N). An effectiveness magnitude is the fraction of thrust lost (0.2: 20 %,
# about 1.57 N at hover).
# A parameter that names a section (fault, observer) takes mappings: each replaces the section.
# cascaded-pid has no observer: its two rows (observer design paper / adaptive) are the same
# controller flown on different seeds.
name: envelope_quick
scenario:
  description: "Fault envelope, quick: three losses 5-15 s on the circle, three controllers"
  duration: 25
  compensation: {on: 0, off: never}
  phases: [[0, 5], [5, 15], [15, 25]]
runs: 12                                         # one per grid cell (3 faults x 2 x 2)
seed: 1
parameters:
  fault:
    grid:
      - {type: additive, shape: abrupt, magnitude: 2.5, start: 5, end: 15}
      - {type: effectiveness, shape: abrupt, magnitude: 0.2, start: 5, end: 15}
      - {type: additive, shape: gradual, magnitude: 1.25, start: 5, end: 15, ramp: 2.0}
  controller: {grid: [stc-sto, cascaded-pid]}
  observer: {grid: [{design: paper}, {design: adaptive}]}
  vehicle.mass: {uniform: [0.72, 0.88]}          # the plant; the controller's model keeps 0.8 kg
  model.c_lift: {uniform: [0.9, 1.5]}            # the controller's C_L, +-25 % of the plant's 1.2
  thrust.hover: {uniform: [0.2663, 0.2943]}      # the normaliser's hover thrust, +-5 % of 0.2803
