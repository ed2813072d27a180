# The fault envelope: where does each controller keep the vehicle, and where does the observer
# converge? Every thrust loss of the envelope, abrupt or coming on at a rate, during hover, the
# paper's circle and a lemniscate, with the controller's model off from the plant, flown by the
# super-twisting controller with the paper's observer and with the adaptive one, and by the
# cascaded PID baseline. 32 faults x 3 trajectories x 2 controllers x 2 observer designs = 384 grid
# cells, 5 runs (seeds) each: 1920 flights of 40 s, about 45 s on 2 cores (measured: 42 s wall,
# 29 s of CPU, on a shared machine). From the repository:
#   supertwist sweep campaigns/envelope.yaml --out out/envelope
#   less out/envelope/aggregate.md     # ends with the per-cell table; cells.csv has it as CSV
# (campaigns/envelope_quick.yaml is the same table for three faults on the circle, in a third of a
# second.)
#
# Each fault acts from 5 s to 35 s: it comes on over `ramp` seconds from 5 s and goes over the
# same `ramp` before 35 s. max |e_z| after the onset is over 5-10 s, after the removal over the
# 5 s from its start (35 s - ramp); the observer's convergence (abrupt onsets only: faster than
# its beta) and its RMS error / fault size are summary.json's. The observer's beta is 0.825 N/s: for
# it the ramps of 5 and 1 N/s are abrupt (convergence is measured), those of 0.2 N/s gradual.
# Fault sizes: an additive fault.magnitude is an acceleration [m/s^2]; the loss in newtons is
# magnitude x the mass 0.8 kg (0.3125 -> 0.25 N, 1.25 -> 1 N, 2.5 -> 2 N, 3.125 -> 2.5 N). An
# effectiveness magnitude is the fraction of thrust lost (0.05-0.3: 5-30 %, of a hover thrust of
# 7.85 N). A ramp of R N/s lasts size / R seconds.
# The model mismatch is drawn per run: the plant's mass +-10 % of the controller's 0.8 kg, the
# controller's C_L +-25 % of the plant's 1.2, and the thrust normaliser's hover thrust (thrust.hover,
# the normalised thrust the controller believes holds the vehicle) +-5 % of the plant's 0.2803.
# Sensor noise: the defaults.
# A parameter that names a section (fault, trajectory, observer) takes mappings, each replacing
# the section. cascaded-pid has no observer: its rows for observer design paper and adaptive are
# the same controller on different seeds (10 runs per fault and trajectory).
name: envelope
scenario:
  description: "Fault envelope: thrust losses 5-35 s, three trajectories, three controllers"
  duration: 40
  compensation: {on: 0, off: never}
  phases: [[0, 5], [5, 35], [35, 40]]
runs: 1920                                       # 5 per grid cell (run i is cell i mod 384)
seed: 1
parameters:
  fault:
    grid:
      # additive 0.25 N: abrupt (0.1 s), then ramps of 5, 1 and 0.2 N/s
      - {type: additive, shape: abrupt, magnitude: 0.3125, start: 5, end: 35}
      - {type: additive, shape: gradual, magnitude: 0.3125, start: 5, end: 35, ramp: 0.05}
      - {type: additive, shape: gradual, magnitude: 0.3125, start: 5, end: 35, ramp: 0.25}
      - {type: additive, shape: gradual, magnitude: 0.3125, start: 5, end: 35, ramp: 1.25}
      # additive 1 N: abrupt (0.1 s), then ramps of 5, 1 and 0.2 N/s
      - {type: additive, shape: abrupt, magnitude: 1.25, start: 5, end: 35}
      - {type: additive, shape: gradual, magnitude: 1.25, start: 5, end: 35, ramp: 0.2}
      - {type: additive, shape: gradual, magnitude: 1.25, start: 5, end: 35, ramp: 1}
      - {type: additive, shape: gradual, magnitude: 1.25, start: 5, end: 35, ramp: 5}
      # additive 2 N: abrupt (0.1 s), then ramps of 5, 1 and 0.2 N/s
      - {type: additive, shape: abrupt, magnitude: 2.5, start: 5, end: 35}
      - {type: additive, shape: gradual, magnitude: 2.5, start: 5, end: 35, ramp: 0.4}
      - {type: additive, shape: gradual, magnitude: 2.5, start: 5, end: 35, ramp: 2}
      - {type: additive, shape: gradual, magnitude: 2.5, start: 5, end: 35, ramp: 10}
      # additive 2.5 N: abrupt (0.1 s), then ramps of 5, 1 and 0.2 N/s
      - {type: additive, shape: abrupt, magnitude: 3.125, start: 5, end: 35}
      - {type: additive, shape: gradual, magnitude: 3.125, start: 5, end: 35, ramp: 0.5}
      - {type: additive, shape: gradual, magnitude: 3.125, start: 5, end: 35, ramp: 2.5}
      - {type: additive, shape: gradual, magnitude: 3.125, start: 5, end: 35, ramp: 12.5}
      # effectiveness 5 % (0.39 N at hover): abrupt (0.1 s), then ramps of 5, 1 and 0.2 N/s
      - {type: effectiveness, shape: abrupt, magnitude: 0.05, start: 5, end: 35}
      - {type: effectiveness, shape: gradual, magnitude: 0.05, start: 5, end: 35, ramp: 0.07848}
      - {type: effectiveness, shape: gradual, magnitude: 0.05, start: 5, end: 35, ramp: 0.3924}
      - {type: effectiveness, shape: gradual, magnitude: 0.05, start: 5, end: 35, ramp: 1.962}
      # effectiveness 10 % (0.78 N at hover): abrupt (0.1 s), then ramps of 5, 1 and 0.2 N/s
      - {type: effectiveness, shape: abrupt, magnitude: 0.1, start: 5, end: 35}
      - {type: effectiveness, shape: gradual, magnitude: 0.1, start: 5, end: 35, ramp: 0.157}
      - {type: effectiveness, shape: gradual, magnitude: 0.1, start: 5, end: 35, ramp: 0.7848}
      - {type: effectiveness, shape: gradual, magnitude: 0.1, start: 5, end: 35, ramp: 3.924}
      # effectiveness 20 % (1.57 N at hover): abrupt (0.1 s), then ramps of 5, 1 and 0.2 N/s
      - {type: effectiveness, shape: abrupt, magnitude: 0.2, start: 5, end: 35}
      - {type: effectiveness, shape: gradual, magnitude: 0.2, start: 5, end: 35, ramp: 0.3139}
      - {type: effectiveness, shape: gradual, magnitude: 0.2, start: 5, end: 35, ramp: 1.57}
      - {type: effectiveness, shape: gradual, magnitude: 0.2, start: 5, end: 35, ramp: 7.848}
      # effectiveness 30 % (2.35 N at hover): abrupt (0.1 s), then ramps of 5, 1 and 0.2 N/s
      - {type: effectiveness, shape: abrupt, magnitude: 0.3, start: 5, end: 35}
      - {type: effectiveness, shape: gradual, magnitude: 0.3, start: 5, end: 35, ramp: 0.4709}
      - {type: effectiveness, shape: gradual, magnitude: 0.3, start: 5, end: 35, ramp: 2.354}
      - {type: effectiveness, shape: gradual, magnitude: 0.3, start: 5, end: 35, ramp: 11.77}
  trajectory:
    grid:
      - {type: hover}                            # at [0, 0, 1.5] m
      - {type: circle}                           # the paper's: radius 1 m, 0.5 rad/s, 1.5 m high
      - {type: lemniscate, half_width: 1.5, period: 16, center: [0, 0, 1.2]}
  controller: {grid: [stc-sto, cascaded-pid]}
  observer: {grid: [{design: paper}, {design: adaptive}]}
  vehicle.mass: {uniform: [0.72, 0.88]}          # the plant; the controller's model keeps 0.8 kg
  model.c_lift: {uniform: [0.9, 1.5]}            # the controller's C_L, +-25 % of the plant's 1.2
  thrust.hover: {uniform: [0.2663, 0.2943]}      # the normaliser's hover thrust, +-5 % of 0.2803
