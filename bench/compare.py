#!/usr/bin/python3
"""Before and after: the benchmarks of two builds, run in turns on the same machine.

    bench/compare.py BEFORE_BENCH AFTER_BENCH [--filter REGEX] [--rounds N] [--repetitions N]

BEFORE_BENCH and AFTER_BENCH are two supertwist_bench executables (e.g. a build of an older
commit and this one). On a shared machine the same build runs 10-25 % faster or slower from one
minute to the next, so the two are run alternately, ROUNDS times each (before, after, then after,
before, ...: neither always goes first), and every figure is the median over the rounds of each
round's median of REPETITIONS (at least 2, for Google Benchmark to report a median). The table gives both, their ratio,
and each build's ratio to the yardsticks (bench/yardstick_bench.cpp) from its own rounds.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

YARDSTICKS = {"BM_Flight60s": "BM_YardstickFlight60s", "BM_ControlStep": "BM_YardstickSE3Step"}


def run(bench, regex, repetitions):
    """The median of each benchmark in one run of `bench` (times in its own unit; campaigns in
    flights per second)."""
    with tempfile.NamedTemporaryFile(suffix=".json", delete=False) as f:
        out = f.name
    try:
        subprocess.run([bench, f"--benchmark_filter={regex}",
                        f"--benchmark_repetitions={repetitions}",
                        f"--benchmark_out={out}", "--benchmark_out_format=json"],
                       check=True, stdout=subprocess.DEVNULL)
        with open(out) as fh:
            data = json.load(fh)
    finally:
        os.unlink(out)
    medians = {}
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate" and b.get("aggregate_name") == "median":
            value = b.get("flights_per_s", b["real_time"])
            unit = "flights/s" if "flights_per_s" in b else b["time_unit"]
            medians[b["run_name"]] = (value, unit)
    return medians


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--filter", default="Flight60s|ControlStep$|SE3Step|SimulatorTick|Campaign")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repetitions", type=int, default=5)
    a = ap.parse_args()
    if a.rounds < 1 or a.repetitions < 2:
        sys.exit("compare.py: --rounds must be at least 1 and --repetitions at least 2")
    for b in (a.before, a.after):
        if not (os.path.isfile(b) and os.access(b, os.X_OK)):
            sys.exit(f"compare.py: {b}: not an executable benchmark")
    rounds = {"before": [], "after": []}
    for r in range(a.rounds):
        order = (("before", a.before), ("after", a.after))
        for side, bench in order if r % 2 == 0 else order[::-1]:
            print(f"round {r + 1}/{a.rounds}: {side}", file=sys.stderr)
            rounds[side].append(run(bench, a.filter, a.repetitions))

    def figure(side, name):
        values = [m[name][0] for m in rounds[side] if name in m]
        return statistics.median(values) if values else None

    names = sorted({n for side in rounds.values() for m in side for n in m})
    unit = {n: m[n][1] for side in rounds.values() for m in side for n in m}
    print(f"medians over {a.rounds} alternating rounds of {a.repetitions} repetitions")
    print(f"{'benchmark':36} {'before':>12} {'after':>12}  after/before "
          "(times: below 1 is faster; flights/s: above 1 is faster)")
    for n in names:
        b, f = figure("before", n), figure("after", n)
        show = lambda v: "-" if v is None else f"{v:.4g} {unit[n]}"
        ratio = f"{f / b:.3f}" if b and f else "-"
        print(f"{n:36} {show(b):>12} {show(f):>12}  {ratio}")
    for ours, yard in YARDSTICKS.items():
        line = []
        for side in ("before", "after"):
            o, y = figure(side, ours), figure(side, yard)
            line.append(f"{side} {o / y:.2f}x" if o and y else f"{side} -")
        print(f"{ours} against {yard}: " + ", ".join(line))
    # BM_Campaign/JOBS/100[/LOCKSTEP]/real_time (older builds have no LOCKSTEP).
    groups = sorted({n[len("BM_Campaign/1/100"):-len("/real_time")] for n in names
                     if n.startswith("BM_Campaign/1/100") and n.endswith("/real_time")})
    for g in groups:
        one, two = f"BM_Campaign/1/100{g}/real_time", f"BM_Campaign/2/100{g}/real_time"
        what = f" (lock-step {g[1:]})" if g else ""
        for side in ("before", "after"):
            o, t = figure(side, one), figure(side, two)
            if o and t:
                print(f"campaign{what}, {side}: {o:.1f} flights/s on 1 job, {t:.1f} on 2: "
                      f"efficiency {100 * t / (2 * o):.1f} %")


if __name__ == "__main__":
    main()
