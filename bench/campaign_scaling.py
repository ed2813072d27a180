#!/usr/bin/env python3
"""Campaign throughput against campaign size: `supertwist sweep` of N short flights (1 s hover,
mass drawn per run) for each N given, written to disk as a user runs it. Prints wall time, time
per run and peak RSS; a constant time per run and a flat RSS mean linear time and constant memory.

Usage: campaign_scaling.py CLI [N ...]   (default N: 1000 10000)
"""
import os
import shutil
import subprocess
import sys
import tempfile
import time


def main():
    cli = os.path.abspath(sys.argv[1])
    sizes = [int(n) for n in sys.argv[2:]] or [1000, 10000]
    work = tempfile.mkdtemp(prefix="supertwist_campaign_scaling_")
    print(f"{'runs':>8} {'wall [s]':>9} {'ms/run':>7} {'peak RSS [MB]':>14}")
    try:
        for n in sizes:
            campaign = os.path.join(work, f"c{n}.yaml")
            with open(campaign, "w") as f:
                f.write(f"name: scaling\nscenario: {{duration: 1, phases: [[0, 1]]}}\nruns: {n}\n"
                        "seed: 1\nparameters:\n  vehicle.mass: {uniform: [0.75, 0.85]}\n")
            t0 = time.monotonic()
            p = subprocess.Popen([cli, "sweep", campaign, "--out", os.path.join(work, f"o{n}"),
                                  "-q"], stdout=subprocess.DEVNULL)
            _, status, usage = os.wait4(p.pid, 0)
            wall = time.monotonic() - t0
            if os.waitstatus_to_exitcode(status) != 0:
                sys.exit(f"sweep of {n} runs failed")
            print(f"{n:>8} {wall:>9.2f} {1000 * wall / n:>7.3f} {usage.ru_maxrss / 1024:>14.1f}",
                  flush=True)
            shutil.rmtree(os.path.join(work, f"o{n}"))
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
