# Throughput: the paper's abrupt-additive 60 s flight 1000 times, each with its own noise seed
# (no parameter is sampled), to measure flights per second:
#   time build/apps/supertwist sweep campaigns/throughput.yaml --out out/throughput -q
name: throughput
base: ../scenarios/paper/abrupt_additive.yaml
runs: 1000
seed: 1
