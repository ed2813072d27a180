# The observer's two designs on one flight: a figure-eight with an abrupt 20 % effectiveness loss
# at 12 s, removed at 24 s, compensation on all the time, the default sensors (noise, 10 ms
# latency). Fly it with the paper's observer (the default) or the adaptive one:
#   build/apps/supertwist run examples/adaptive_observer.yaml --out out/adaptive_paper
#   PYTHONPATH=build/python /usr/bin/python3 -m supertwist.observer_figure --out out/adaptive_observer
#     (all three flights: both designs and cascaded-pid, with the figure and their numbers)
# or choose the design in the file: observer: {design: adaptive}.
name: adaptive_observer
description: "lemniscate, abrupt 20 % effectiveness loss 12-24 s, compensation on"
duration: 32
trajectory: {type: lemniscate, half_width: 1.5, period: 16, center: [0, 0, 1.2]}
fault: {type: effectiveness, shape: abrupt, magnitude: 0.20, start: 12, end: 24}
compensation: {on: 0, off: never}
phases: [[0, 12], [12, 22], [22, 24], [24, 32]]
