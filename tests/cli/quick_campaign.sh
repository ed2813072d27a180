#!/usr/bin/env bash
# campaigns/quick.yaml, the campaign a new user runs first: it must fly all its runs without a
# crash, a divergence or an invalid sample, from any working directory (its base: is relative to
# its own folder), and leave exactly the documented files; with matplotlib, `plot` draws its two
# figures. Usage: quick_campaign.sh CLI SOURCE_DIR WORK_DIR
set -euo pipefail
cli=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
src=$(cd "$2" && pwd)
work=$3
rm -rf "$work" && mkdir -p "$work"
cd "$work"  # not the repository: base: must be found from the campaign file's folder
start=$(date +%s%N)
"$cli" sweep "$src/campaigns/quick.yaml" --out "$work/quick" --jobs 2 > "$work/out.txt" 2> "$work/err.txt"
ms=$((($(date +%s%N) - start) / 1000000))
head -n 1 "$work/quick/aggregate.md" | grep -qxF \
  "Campaign quick: 24 runs: 0 crashed, 0 diverged without crashing (max |e| > 2 m), 0 invalid samples" ||
  { echo "FAIL: $(head -n 1 "$work/quick/aggregate.md")"; exit 1; }
[ "$(cd "$work/quick" && ls | tr '\n' ' ')" = "aggregate.csv aggregate.md campaign.txt cells.csv runs runs.csv " ] ||
  { echo "FAIL: files $(cd "$work/quick" && ls | tr '\n' ' ')"; exit 1; }
[ "$(cd "$work/quick/runs" && ls | sort -n | tr '\n' ' ')" = "$(seq -s ' ' -f '%g.csv' 0 23) " ] ||
  { echo "FAIL: runs/ holds $(cd "$work/quick/runs" && ls | sort -n | tr '\n' ' ')"; exit 1; }
/usr/bin/python3 - "$work/quick/runs.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 24, len(rows)
for r in rows:
    assert (r["valid"], r["crashed"], r["diverged"]) == ("1", "0", "0"), r
    assert 0 < float(r["max_abs_e"]) < 2.0, r
    assert r["fault.magnitude"] == ["0.5", "1.0", "1.5"][int(r["run"]) % 3], r  # the grid, cell i mod 3
    assert 0.72 <= float(r["vehicle.mass"]) <= 0.88, r
    for phase in ("0_5", "5_17", "17_20", "20_25"):
        assert float(r["rms_ez_" + phase]) > 0, (phase, r)
print(f"quick: 24 runs, none failed; max |e| {max(float(r['max_abs_e']) for r in rows):.3f} m at most")
PY
"$cli" sweep "$src/campaigns/quick.yaml" --run 0 --print-scenario | grep -qx "duration: 25" ||
  { echo "FAIL: the overrides did not reach the runs"; exit 1; }
if /usr/bin/python3 -c 'import matplotlib' 2> /dev/null; then
  "$cli" plot "$work/quick" -q
  [ -s "$work/quick/figures/campaign_metrics.png" ] && [ -s "$work/quick/figures/campaign_parameters.png" ] ||
    { echo "FAIL: figures $(ls "$work/quick/figures")"; exit 1; }
  echo "quick: figures drawn"
else
  echo "quick: figures not checked (no matplotlib for /usr/bin/python3)"
fi
echo "quick campaign: ok (${ms} ms wall time for the sweep, for information)"
