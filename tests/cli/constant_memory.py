#!/usr/bin/env python3
"""Memory does not grow with the length of a flight or the size of a campaign.

`supertwist run` streams log.csv to disk and computes the summary as it flies, so a 600 s flight
needs about what a 60 s one does (before, the whole log was held: 0.28 MB per simulated second,
+150 MB here). The fault window keeps 24 bytes per controller step for the observer's figures
(2.6 MB for the extra 540 s), so the bound is 12 MB. A campaign holds no list of its runs and one
bit per finished run: 3000 runs need about what 300 do (bound 6 MB), and one of 10^8 runs starts
flying at once within 60 MB. Peak RSS of each child is
read from wait4(). Usage: constant_memory.py CLI WORKDIR
"""
import os
import shutil
import subprocess
import sys


def peak_rss_mb(cmd):
    p = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
    _, status, usage = os.wait4(p.pid, 0)
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"FAIL: {' '.join(cmd)} exited {os.waitstatus_to_exitcode(status)}")
    return usage.ru_maxrss / 1024.0  # kB on Linux


def main():
    cli, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    failures = []
    rss = {}
    for seconds in (60, 600):
        scenario = os.path.join(work, f"flight{seconds}.yaml")
        with open(scenario, "w") as f:
            f.write(f"name: flight{seconds}\nduration: {seconds}\n"
                    f"fault: {{type: additive, start: 5, end: {seconds - 5}}}\n"
                    f"compensation: {{off: {seconds}}}\n")
        out = os.path.join(work, f"run{seconds}")
        rss[seconds] = peak_rss_mb([cli, "run", scenario, "--out", out, "-q"])
        rows = sum(1 for _ in open(os.path.join(out, "log.csv"))) - 1
        if rows != seconds * 200:
            failures.append(f"{seconds} s flight: {rows} log rows, expected {seconds * 200}")
    grow = rss[600] - rss[60]
    print(f"run: 60 s flight {rss[60]:.1f} MB, 600 s flight {rss[600]:.1f} MB (+{grow:.1f} MB)")
    if grow > 12.0:
        failures.append(f"a 600 s flight needs {grow:.1f} MB more than a 60 s one (bound 12 MB)")

    for runs in (300, 3000):
        campaign = os.path.join(work, f"campaign{runs}.yaml")
        with open(campaign, "w") as f:
            f.write(f"name: c{runs}\nscenario: {{duration: 0.2, phases: [[0, 0.2]]}}\n"
                    f"runs: {runs}\nseed: 1\n"
                    "parameters:\n  vehicle.mass: {uniform: [0.75, 0.85]}\n")
        out = os.path.join(work, f"sweep{runs}")
        rss[runs] = peak_rss_mb([cli, "sweep", campaign, "--out", out, "-q"])
        rows = sum(1 for _ in open(os.path.join(out, "runs.csv"))) - 1
        if rows != runs:
            failures.append(f"campaign of {runs}: {rows} rows in runs.csv")
    grow = rss[3000] - rss[300]
    print(f"sweep: 300 runs {rss[300]:.1f} MB, 3000 runs {rss[3000]:.1f} MB (+{grow:.1f} MB)")
    if grow > 6.0:
        failures.append(f"3000 runs need {grow:.1f} MB more than 300 (bound 6 MB)")
    # A campaign of 10^8 runs: nothing is sized by the run count but one bit per run (12.5 MB).
    # Watched for 3 s of flying, then stopped (before, 7.1 GB were reached without flying a run).
    campaign = os.path.join(work, "huge.yaml")
    with open(campaign, "w") as f:
        f.write("name: huge\nscenario: {duration: 0.2, phases: [[0, 0.2]]}\n"
                "runs: 100000000\nseed: 1\n")
    p = subprocess.Popen([cli, "sweep", campaign, "--out", os.path.join(work, "huge"), "-q"])
    try:
        p.wait(timeout=3)
        failures.append(f"a 10^8-run campaign ended after less than 3 s (exit {p.returncode})")
    except subprocess.TimeoutExpired:
        with open(f"/proc/{p.pid}/status") as st:
            hwm = next(int(line.split()[1]) for line in st if line.startswith("VmHWM")) / 1024.0
        p.kill()
        p.wait()
        flown = len(os.listdir(os.path.join(work, "huge", "runs")))
        print(f"sweep: 10^8 runs, after 3 s: {hwm:.1f} MB, {flown} runs flown")
        if hwm > 60.0:
            failures.append(f"a 10^8-run campaign reached {hwm:.1f} MB in 3 s (bound 60 MB)")
        if flown == 0:
            failures.append("a 10^8-run campaign flew no run in 3 s")
    for f in failures:
        print("FAIL:", f)
    if failures:
        sys.exit(1)
    shutil.rmtree(work, ignore_errors=True)
    print("constant memory: ok")


if __name__ == "__main__":
    main()
