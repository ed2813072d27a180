#!/usr/bin/env bash
# `supertwist run` end to end on a shortened abrupt-additive flight (20 s: fault at 5 s, compensation
# off at 12 s): files, columns, row count, summary fields and numbers, and that the resolved
# scenario re-runs to byte-identical outputs.
set -euo pipefail
cli=$1
work=$2
rm -rf "$work" && mkdir -p "$work"
cat > "$work/short.yaml" <<'YAML'
name: short_abrupt_additive
duration: 20
fault: {type: additive, shape: abrupt, magnitude: 1.0, start: 5, end: 16}
compensation: {on: 0, off: 12}
phases: [[0, 5], [5, 12], [12, 16], [16, 20]]
YAML
"$cli" run "$work/short.yaml" --out "$work/a" --quiet
for f in log.csv summary.json scenario.yaml; do
  [ -s "$work/a/$f" ] || { echo "missing $f"; exit 1; }
done
if ls -A "$work/a" | grep -q '\.tmp'; then echo "temporary files left behind"; exit 1; fi
expected="t,x,y,z,vx,vy,vz,phi,theta,psi,p,q,r,xd,yd,zd,ex,ey,ez,f_th,throttle,f_loss,f_loss_hat,dk_hat,e_v,phi_d,theta_d,psi_d,p_d,q_d,r_d,fault_active,comp_active,alarm"
[ "$(head -1 "$work/a/log.csv")" = "$expected" ] || { echo "bad header"; exit 1; }
rows=$(($(wc -l < "$work/a/log.csv") - 1))
[ "$rows" -eq 4000 ] || { echo "expected 4000 rows (20 s at 200 Hz), got $rows"; exit 1; }
/usr/bin/python3 - "$work/a/summary.json" "$work/a/log.csv" <<'PY'
import csv, json, math, sys
s = json.load(open(sys.argv[1]))
assert s["complete"] is True and s["crashed"] is False and s["rows"] == 4000, s
ph = s["phases"]
assert [(p["t0"], p["t1"]) for p in ph] == [(0, 5), (5, 12), (12, 16), (16, 20)], ph
for p in ph:
    for k in ("rms_ez", "rms_e", "max_abs_ez"):
        assert math.isfinite(p[k]) and p[k] >= 0, (k, p)
assert ph[1]["rms_ez"] < 0.032, ph[1]                      # compensated: at most the paper's value
assert ph[2]["rms_ez"] > 3 * ph[1]["rms_ez"], (ph[1], ph[2])  # compensation off: visibly worse
o = s["observer"]
assert o["convergence_time"] is None or 0 < o["convergence_time"] < 7, o
assert o["faults"][0]["fault_size"] > 0.79 and o["faults"][0]["fault_size"] < 0.81, o
assert s["timing"]["wall_time_s"] > 0 and s["timing"]["real_time_factor"] > 10, s["timing"]
# The summary's phase RMS is the RMS of the log's ez column.
rows = list(csv.DictReader(open(sys.argv[2])))
ez = [float(r["ez"]) for r in rows if 5 <= float(r["t"]) < 12]
rms = math.sqrt(sum(e * e for e in ez) / len(ez))
assert abs(rms - ph[1]["rms_ez"]) < 1e-12, (rms, ph[1]["rms_ez"])
f = [float(r["f_loss"]) for r in rows if 6 <= float(r["t"]) < 15.9]  # before the 0.1 s removal ramp
assert all(abs(v - 0.8) < 1e-9 for v in f), "f_loss must be M * 1.0 m/s^2 on the plateau"
PY
# The resolved scenario reproduces the run byte for byte.
"$cli" run "$work/a/scenario.yaml" --out "$work/b" --quiet
cmp "$work/a/log.csv" "$work/b/log.csv"
cmp "$work/a/scenario.yaml" "$work/b/scenario.yaml"
"$cli" run "$work/a/scenario.yaml" --out "$work/c" --quiet --no-timing
"$cli" run "$work/a/scenario.yaml" --out "$work/d" --quiet --no-timing
cmp "$work/c/summary.json" "$work/d/summary.json"
echo "run end to end: ok"
