# A campaign that runs in about a second: 24 flights of 25 s around the paper's circle, each with
# an abrupt additive thrust loss of one of three sizes, a plant heavier or lighter than the
# controller believes, and a controller whose lift coefficient C_L is off. From the repository:
#   supertwist sweep campaigns/quick.yaml --out out/quick       # runs.csv, aggregate.{csv,md}
#   supertwist plot out/quick                                   # out/quick/figures/campaign_*.png
#   supertwist sweep campaigns/quick.yaml --run 8 --out out/quick_8   # one run's full log.csv
# No run crashes or diverges: the largest loss is 1.5 m/s^2 (15 % of gravity). (Beware with
# `fault.type: effectiveness`: there the magnitude is a fraction, and 1.0 is a 100 % loss.)
# The observer sees a mass error as a thrust loss too ((m - m_model) g), so with these mismatches
# its estimate settles on loss + mismatch, and convergence_time (within 5 % of the true loss
# alone) is n/a for most runs: that is the finding, not a failure of the campaign.
name: quick                                      # runs are named quick_0, quick_1, ...
base: ../scenarios/paper/abrupt_additive.yaml    # the paper's Fig. 2(a) flight (relative to this file's folder)
overrides:                                       # merged into the base key by key, before sampling:
  description: "Quick campaign: abrupt additive loss 5-20 s, compensation on until 17 s (25 s flight)"
  duration: 25                                   # [s], not the paper's 60; the circle takes 12.6 s a lap
  fault: {start: 5, end: 20}                     # the loss acts 5-20 s; type and shape stay the base's
  compensation: {on: 0, off: 17}                 # the estimate is fed back until 17 s, then not
  phases: [[0, 5], [5, 17], [17, 20], [20, 25]]  # reporting [s]: no fault, compensated, not, fault removed
runs: 24                                         # 8 per grid cell; raise it and re-run to fly only the new ones
seed: 1                                          # the campaign's seed: run i's draws depend on (seed, i) alone
parameters:
  fault.magnitude: {grid: [0.5, 1.0, 1.5]}       # the loss [m/s^2] (x the mass: newtons); run i uses cell i mod 3
  vehicle.mass: {uniform: [0.72, 0.88]}          # the true mass [kg], +-10 % around the controller's 0.8
  model.c_lift: {normal: [1.2, 0.12]}            # the controller's C_L (mean: the plant's 1.2, sigma 10 %)
