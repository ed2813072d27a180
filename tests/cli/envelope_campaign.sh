#!/usr/bin/env bash
# campaigns/envelope_quick.yaml through the CLI: 12 runs, none failed, and the per-cell table
# (aggregate.md's last table, and cells.csv) with one row per fault x controller x observer design,
# in the grid's order, each with a max |e_z| after the onset and after the removal; campaigns/
# envelope.yaml is read and validated (not flown: it takes tens of seconds).
# Usage: envelope_campaign.sh CLI SOURCE_DIR WORK_DIR
set -euo pipefail
cli=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
src=$(cd "$2" && pwd)
work=$3
rm -rf "$work" && mkdir -p "$work"
cd "$work"
"$cli" sweep "$src/campaigns/envelope_quick.yaml" --out "$work/eq" --jobs 2 > "$work/out.txt" 2> "$work/err.txt"
head -n 1 "$work/eq/aggregate.md" | grep -qxF \
  "Campaign envelope_quick: 12 runs: 0 crashed, 0 diverged without crashing (max |e| > 2 m), 0 invalid samples" ||
  { echo "FAIL: $(head -n 1 "$work/eq/aggregate.md")"; exit 1; }
grep -qF "results in $work/eq/ (runs.csv, aggregate.csv, aggregate.md, cells.csv)" "$work/out.txt" ||
  { echo "FAIL: the sweep did not name cells.csv: $(tail -n 1 "$work/out.txt")"; exit 1; }
/usr/bin/python3 - "$work/eq" <<'PY'
import csv, sys
d = sys.argv[1]
md = open(d + "/aggregate.md").read()
head = ("| fault | controller | observer | runs | failed | converged | rms/size p50 | rms/size worst | "
        "onset p50 | onset worst | removal p50 | removal worst |")
assert head in md, md
table = [l for l in md[md.index(head):].splitlines()[2:] if l.startswith("|")]
faults = ["{type: additive, shape: abrupt, magnitude: 2.5, start: 5, end: 15}",
          "{type: effectiveness, shape: abrupt, magnitude: 0.2, start: 5, end: 15}",
          "{type: additive, shape: gradual, magnitude: 1.25, start: 5, end: 15, ramp: 2.0}"]
expected = [(f, c, o) for o in ("{design: paper}", "{design: adaptive}")
            for c in ("stc-sto", "cascaded-pid") for f in faults]
assert len(table) == 12, table
cells = list(csv.DictReader(open(d + "/cells.csv")))
assert len(cells) == 12, cells
for line, (f, c, o), row in zip(table, expected, cells):
    col = [x.strip() for x in line.strip("|").split("|")]
    assert col[:3] == [f, c, o], (col, f, c, o)
    assert (row["fault"], row["controller"], row["observer"]) == (f, c, o), row
    assert col[3:5] == ["1", "0"], col  # one run, not failed
    # An observer's abrupt window has a convergence verdict; the PID and the gradual fault none.
    assert (col[5] == "n/a") == (c == "cascaded-pid" or "gradual" in f), col
    for k in ("max_abs_ez_after_onset_p50", "max_abs_ez_after_onset_max",
              "max_abs_ez_after_removal_p50", "max_abs_ez_after_removal_max"):
        assert 0 < float(row[k]) < 2.0, (k, row)
    assert row["max_abs_ez_after_onset_p50"] == row["max_abs_ez_after_onset_max"], row  # one run
print("envelope_quick: 12 cells, " + ", ".join(
    f"{r['controller']}/{r['observer'][9:-1]}: {float(r['max_abs_ez_after_onset_max']):.3f} m"
    for r in cells[:1] + cells[3:4] + cells[6:7]) + " after the abrupt 2 N loss")
PY
# The full envelope is valid as shipped: its 384 grid cells are each checked when it is read.
"$cli" sweep "$src/campaigns/envelope.yaml" --run 383 --print-scenario > "$work/last.yaml"
grep -qx "  type: lemniscate" "$work/last.yaml" && grep -qx "  design: adaptive" "$work/last.yaml" &&
  grep -qx "controller: cascaded-pid" "$work/last.yaml" ||
  { echo "FAIL: run 383 of the envelope is not its last cell"; cat "$work/last.yaml"; exit 1; }
echo "envelope campaign: ok"
