#!/usr/bin/env bash
# Bad input to every subcommand, table-driven: each row must give exit code 2, exactly
# one line on stderr that contains the expected text (naming the problem), nothing on stdout, no
# stack trace (C++ terminate or Python traceback), and no output (the row's --out directory is not
# created; plot leaves no figures).
#   bad_input.sh SUPERTWIST_BINARY WORK_DIR
# Unreadable files: as root, the rows marked "nobody" run as uid 65534 through setpriv (root reads
# mode-000 files); without setpriv they are skipped and said so.
set -uo pipefail
cli=$1
W=$2
rm -rf "$W" && mkdir -p "$W" && chmod 755 "$W"
fail=0
rows=0
skipped=()

# ---- Fixtures ----
: > "$W/empty.yaml"
head -c 512 /dev/urandom > "$W/binary.yaml"; printf '\0' >> "$W/binary.yaml"
mkdir -p "$W/dir.yaml"
printf 'duration: 2\nphases: [[0, 1], [1, 2]]\nfault: {start: 0.5, end: 1.5}\ncompensation: {off: never}\n' > "$W/ok.yaml"
printf 'vehicle: {mass: heavy}\n' > "$W/wrong_type.yaml"
printf 'vehicle: {mass: -0.8}\n' > "$W/out_of_range.yaml"
printf 'duration: .nan\n' > "$W/nan.yaml"
printf 'thrust: {calibrate_hover: 121}\n' > "$W/calib_long.yaml"
printf 'thrust: {calibrate_hover: -1}\n' > "$W/calib_negative.yaml"
printf 'controller: cascaded-pid\nthrust: {calibrate_hover: 5}\n' > "$W/calib_pid.yaml"
printf 'duration: 2\ncontroller: cascaded-pid\n' > "$W/pid.yaml"
printf 'duration: "20"\n' > "$W/quoted_number.yaml"
printf 'log: {decimation: '"'2'"'}\n' > "$W/quoted_integer.yaml"
printf 'name: twin\nduration: 2\nphases: [[0, 2]]\n' > "$W/twin_a.yaml"
cp "$W/twin_a.yaml" "$W/twin_b.yaml"
echo "duration: 10" > "$W/unreadable.yaml"; chmod 000 "$W/unreadable.yaml"
mkdir -p "$W/readonly"; chmod 555 "$W/readonly"
mkdir -p "$W/mplconfig"; chmod 777 "$W/mplconfig"
echo "x" > "$W/a_file"
# Hostile files: a FIFO nobody writes, 28 MB of keys, duplicate keys, two documents, a tag,
# a name that is not UTF-8.
mkfifo "$W/fifo.yaml"
awk 'BEGIN { for (i = 0; i < 2500000; i++) printf "k%d: 1\n", i }' > "$W/huge.yaml"
printf 'duration: 10\nduration: 20\n' > "$W/dup_key.yaml"
printf 'vehicle:\n  mass: 0.8\n  mass: 0.9\n' > "$W/dup_nested.yaml"
printf 'duration: 2\nphases: [[0, 2]]\n---\nduration: 3\n' > "$W/two_docs.yaml"
printf 'fault:\n  start: 15\n ,ramp: 15 # a stray comma\n' > "$W/stray_comma.yaml"
printf 'a: &x [1, *x]\n' > "$W/alias_loop.yaml"
printf 'observer: {gain_max: 50}\n' > "$W/adaptive_key.yaml"
printf 'observer: {design: adaptive, implicit: yes}\n' > "$W/adaptive_switch.yaml"
printf 'observer: {design: adaptive, gain_min: 2, refine_trigger: 1.5}\n' > "$W/adaptive_trigger.yaml"
printf 'duration: !foo 5\n' > "$W/tag.yaml"
printf 'name: caf\351\nduration: 2\n' > "$W/latin1.yaml"
printf 'name: ../../escape\nduration: 2\n' > "$W/name_path.yaml"
printf 'seed: 18446744073709551616\n' > "$W/seed_big.yaml"
campaign() {  # name, body -> $W/NAME.yaml (a campaign over ok.yaml)
  printf 'name: %s\nscenario: {duration: 1, phases: [[0, 1]]}\n%s' "$1" "$2" > "$W/$1.yaml"
}
campaign c_ok $'runs: 2\nparameters:\n  vehicle.mass: {uniform: [0.78, 0.82]}\n'
campaign c_runs_negative $'runs: -3\n'
campaign c_runs_text $'runs: many\n'
campaign c_runs_quoted $'runs: "2"\n'
campaign c_bad_range $'runs: 2\nparameters:\n  vehicle.mass: {uniform: [0.9, 0.7]}\n'
campaign c_unknown_field $'runs: 2\nparameters:\n  vehicle.colour: {choice: [red]}\n'
printf 'name: c_base_missing\nbase: does_not_exist.yaml\nruns: 2\n' > "$W/c_base_missing.yaml"
printf 'name: c_base_zero\nbase: /dev/zero\nruns: 2\n' > "$W/c_base_zero.yaml"
printf 'name: c_base_fifo\nbase: fifo.yaml\nruns: 2\n' > "$W/c_base_fifo.yaml"
printf 'name: [a]\nscenario: {duration: 1}\n' > "$W/c_name_list.yaml"
campaign c_seed_huge $'seed: 1e300\n'
campaign c_seed_2_64 $'seed: 18446744073709551616\n'
campaign c_dup_param $'parameters:\n  vehicle.mass: {uniform: [0.7, 0.8]}\n  vehicle.mass: {uniform: [0.7, 0.9]}\n'
campaign c_index_huge $'parameters:\n  vehicle.inertia[99999999999]: {uniform: [0.01, 0.02]}\n'
grid16=$'parameters:\n'
for key in vehicle.mass 'vehicle.inertia[0]' 'vehicle.inertia[1]' 'vehicle.inertia[2]' model.mass \
           model.c_lift model.c_drag duration fault.magnitude fault.start fault.end observer.alpha \
           observer.beta initial.yaw rates.mocap log.decimation; do
  grid16+="  $key: {grid: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16]}"$'\n'
done
campaign c_grid_16x16 "$grid16"
campaign c_other $'runs: 1\n'
"$cli" sweep "$W/c_other.yaml" --out "$W/taken" -q > /dev/null 2>&1 || { echo "FAIL setup: sweep c_other"; fail=1; }
# Results directories for plot: one complete run, then damaged copies.
"$cli" run "$W/ok.yaml" --out "$W/good" -q --no-timing > /dev/null 2>&1 || { echo "FAIL setup: run ok.yaml"; fail=1; }
mkdir -p "$W/plot_empty"
cp -r "$W/good" "$W/plot_junk";  head -c 400 /dev/urandom > "$W/plot_junk/log.csv"; head -c 400 /dev/urandom > "$W/plot_junk/summary.json"
cp -r "$W/good" "$W/plot_types"; printf '{"phases": 3, "observer": 1}\n' > "$W/plot_types/summary.json"
cp -r "$W/good" "$W/plot_text";  printf 't,x\nfoo,bar\n' > "$W/plot_text/log.csv"
cp -r "$W/good" "$W/plot_unreadable"; chmod 000 "$W/plot_unreadable/summary.json"
mkdir -p "$W/plot_campaign_junk"; printf 'run,seed,valid\n1,2,3\n' > "$W/plot_campaign_junk/runs.csv"
mkdir -p "$W/plot_campaign_short"
printf 'run,seed,valid,crashed,diverged,landed,max_abs_e,error\n0,1,1,0,0,0,0.5\n' > "$W/plot_campaign_short/runs.csv"
chmod -R a+rX "$W/good" "$W/plot_"{empty,junk,types,text}

as_nobody=()
if [ "$(id -u)" = 0 ]; then
  if command -v setpriv > /dev/null; then as_nobody=(setpriv --reuid=65534 --regid=65534 --clear-groups); else as_nobody=(none); fi
fi
have_matplotlib=1
/usr/bin/python3 -c 'import matplotlib' 2> /dev/null || have_matplotlib=0

# row NAME WHO EXPECT -- ARGS...   (WHO: "-" as we are, "nobody" for the unreadable cases)
# "@OUT" in ARGS stands for the row's own, not yet existing, output directory.
row() {
  local name=$1 who=$2 expect=$3
  shift 4
  local out="$W/out_$name" args=() a
  for a in "$@"; do args+=("${a//@OUT/$out}"); done
  local prefix=()
  if [ "$who" = nobody ] && [ ${#as_nobody[@]} -gt 0 ]; then
    if [ "${as_nobody[0]}" = none ]; then skipped+=("$name (root without setpriv)"); return; fi
    # HOME stays root's: give matplotlib a cache it may write, as any real user has.
    prefix=(env MPLCONFIGDIR="$W/mplconfig" "${as_nobody[@]}")
  fi
  rows=$((rows + 1))
  local err="$W/$name.err" outf="$W/$name.out" rc
  "${prefix[@]}" "$cli" "${args[@]}" > "$outf" 2> "$err"; rc=$?
  local msg; msg=$(cat "$err")
  local problems=()
  [ $rc -eq 2 ] || problems+=("exit $rc (want 2)")
  grep -qF -- "$expect" "$err" || problems+=("message lacks '$expect'")
  [ "$(wc -l < "$err")" -eq 1 ] || problems+=("$(wc -l < "$err") lines on stderr (want 1)")
  [ -s "$outf" ] && problems+=("stdout not empty: $(head -c 200 "$outf")")
  grep -qE 'Traceback|terminate called|what\(\):|Aborted|core dumped|AddressSanitizer|runtime error' "$err" &&
    problems+=("stack trace / crash")
  [ -e "$out" ] && problems+=("output written to $out")
  if [ ${#problems[@]} -gt 0 ]; then
    fail=1
    echo "FAIL $name: ${problems[*]}"
    echo "     $ supertwist ${args[*]}"
    printf '     | %s\n' "$msg"
  fi
}

# ---- run ----
row run_missing        -      "does_not_exist.yaml: cannot open the scenario file" -- run "$W/does_not_exist.yaml" --out @OUT
row run_unreadable     nobody "unreadable.yaml: cannot open the scenario file" -- run "$W/unreadable.yaml" --out @OUT
row run_empty          -      "empty.yaml: (top level): the scenario is empty" -- run "$W/empty.yaml" --out @OUT
row run_binary         -      "binary.yaml" -- run "$W/binary.yaml" --out @OUT
row run_directory      -      "dir.yaml: is a directory" -- run "$W/dir.yaml" --out @OUT
row run_fifo           -      "fifo.yaml: is a FIFO, not a scenario file" -- run "$W/fifo.yaml" --out @OUT
row run_dev_zero       -      "/dev/zero: is a character device, not a scenario file" -- run /dev/zero --out @OUT
row run_dev_urandom    -      "/dev/urandom: is a character device" -- run /dev/urandom --out @OUT
row run_huge           -      "huge.yaml: is 28888890 bytes (27.6 MiB), more than the 1048576 bytes (1.0 MiB) a scenario file may hold" -- run "$W/huge.yaml" --out @OUT
row run_duplicate_key  -      "dup_key.yaml:2:1: duration: given twice in this mapping" -- run "$W/dup_key.yaml" --out @OUT
row run_duplicate_nested -    "dup_nested.yaml:3:3: vehicle.mass: given twice" -- run "$W/dup_nested.yaml" --out @OUT
row run_two_documents  -      "two_docs.yaml:4:1: (top level): a second YAML document" -- run "$W/two_docs.yaml" --out @OUT
row run_stray_comma    -      "stray_comma.yaml:3:2: not valid YAML" -- run "$W/stray_comma.yaml" --out @OUT
row run_alias_loop     -      "alias_loop.yaml:1:4: a[1]: an alias (*name) inside the value it names" -- run "$W/alias_loop.yaml" --out @OUT
row run_adaptive_key   -      "adaptive_key.yaml:1:22: observer.gain_max: belongs to design: adaptive" -- run "$W/adaptive_key.yaml" --out @OUT
row run_adaptive_switch -     "adaptive_switch.yaml:1:40: observer.implicit: 'yes' is not true or false" -- run "$W/adaptive_switch.yaml" --out @OUT
row run_adaptive_trigger -    "adaptive_trigger.yaml:1:59: observer.refine_trigger: 1.5 is not above observer.gain_min (2)" -- run "$W/adaptive_trigger.yaml" --out @OUT
row run_unknown_tag    -      "tag.yaml:1:11: duration: tag '!foo' is not supported" -- run "$W/tag.yaml" --out @OUT
row run_not_utf8       -      "latin1.yaml:1:10: is not UTF-8 text (byte 0xe9" -- run "$W/latin1.yaml" --out @OUT
row run_name_path      -      "name_path.yaml:1:7: name: '../../escape' must not start with '.'" -- run "$W/name_path.yaml" --out @OUT
row run_seed_big       -      "seed_big.yaml:1:7: seed: 18446744073709551616 is out of range" -- run "$W/seed_big.yaml" --out @OUT
row run_wrong_type     -      "vehicle.mass: 'heavy' is not a number" -- run "$W/wrong_type.yaml" --out @OUT
row run_out_of_range   -      "vehicle.mass: -0.8 is out of range" -- run "$W/out_of_range.yaml" --out @OUT
row run_calib_too_long -      "calib_long.yaml:1:27: thrust.calibrate_hover: 121 is out of range (allowed [0, 120] s)" -- run "$W/calib_long.yaml" --out @OUT
row run_calib_negative -      "calib_negative.yaml:1:27: thrust.calibrate_hover: -1 is out of range (allowed [0, 120] s)" -- run "$W/calib_negative.yaml" --out @OUT
row run_calib_no_observer -   "calib_pid.yaml:2:27: thrust.calibrate_hover: needs the paper's observer: controller stc-sto or stc-only (not cascaded-pid)" -- run "$W/calib_pid.yaml" --out @OUT
row run_non_finite     -      "duration: '.nan' is not finite" -- run "$W/nan.yaml" --out @OUT
row run_quoted_number  -      "quoted_number.yaml:1:11: duration: must be a number, not a string" -- run "$W/quoted_number.yaml" --out @OUT
row run_quoted_integer -      "log.decimation: must be an integer, not a string" -- run "$W/quoted_integer.yaml" --out @OUT
row run_no_scenario    -      "scenario is required" -- run
row run_no_out         -      "--out is required" -- run "$W/ok.yaml"
row run_out_is_file    -      "a_file: cannot create the output directory" -- run "$W/ok.yaml" --out "$W/a_file"
row run_out_readonly   nobody "readonly/sub: cannot create the output directory" -- run "$W/ok.yaml" --out "$W/readonly/sub"
row run_unknown_option -      "--bogus" -- run "$W/ok.yaml" --out @OUT --bogus
row no_subcommand      -      "A subcommand is required" --
row unknown_subcommand -      "'nosuch' is not a subcommand" -- nosuch
# ---- paper ----
row paper_jobs_negative -     "--jobs" -- paper --out @OUT --jobs -1
row paper_jobs_text    -      "--jobs" -- paper --out @OUT --jobs many
row paper_jobs_huge    -      "--jobs" -- paper --out @OUT --jobs 99999
row paper_out_is_file  -      "a_file: cannot create the output directory" -- paper --out "$W/a_file" --no-figures -q
row paper_out_readonly nobody "readonly/sub: cannot create the output directory" -- paper --out "$W/readonly/sub" --no-figures -q
row paper_extra_arg    -      "extra" -- paper --out @OUT extra
# ---- plot ----
row plot_missing       -      "does_not_exist" -- plot "$W/does_not_exist"
row plot_file          -      "a_file" -- plot "$W/a_file"
row plot_no_dir        -      "dir is required" -- plot
if [ $have_matplotlib = 1 ]; then
  row plot_empty_dir   -      "plot_empty: no results here" -- plot "$W/plot_empty" --out @OUT
  row plot_binary_junk -      "plot_junk" -- plot "$W/plot_junk" --out @OUT
  row plot_wrong_types -      "plot_types" -- plot "$W/plot_types" --out @OUT
  row plot_text_numbers -     "plot_text" -- plot "$W/plot_text" --out @OUT
  row plot_unreadable  nobody "plot_unreadable" -- plot "$W/plot_unreadable" --out @OUT
  row plot_default_out -      "plot_types" -- plot "$W/plot_types"
  row plot_campaign_junk -    "plot_campaign_junk/runs.csv: not a campaign's runs.csv" -- plot "$W/plot_campaign_junk" --out @OUT
  row plot_campaign_short -   "plot_campaign_short/runs.csv:2: 7 fields, the header has 8" -- plot "$W/plot_campaign_short" --out @OUT
  [ -e "$W/plot_types/figures" ] && { echo "FAIL plot_default_out: partial figures left in plot_types/figures"; fail=1; }
else
  row plot_no_matplotlib -    "matplotlib" -- plot "$W/good" --out @OUT
fi
# ---- replay, calibrate (and identify below: the same logs) ----
flight=$(cd "$(dirname "$0")/../.." && pwd)/examples/logs/px4_sitl_hover.ulg
printf 'ULog\001\0225' > "$W/magic_only.ulg"
head -c 3000 /dev/urandom > "$W/junk.ulg"
mkdir -p "$W/csv_junk" && cp "$W/ok.yaml" "$W/csv_junk/scenario.yaml" && printf 'a,b\n1,2\n' > "$W/csv_junk/log.csv"
cp "$flight" "$W/flight_unreadable.ulg" && chmod 000 "$W/flight_unreadable.ulg"
row replay_missing     -      "does_not_exist.ulg: no such file" -- replay "$W/does_not_exist.ulg" --out @OUT
row replay_directory   -      "dir.yaml: not a file" -- replay "$W/dir.yaml" --out @OUT
row replay_fifo        -      "fifo.yaml: not a file" -- replay "$W/fifo.yaml" --out @OUT
row replay_unreadable  nobody "flight_unreadable.ulg: cannot open (Permission denied)" -- replay "$W/flight_unreadable.ulg" --out @OUT
row replay_junk        -      "junk.ulg: not a ULog, and no scenario.yaml beside it" -- replay "$W/junk.ulg" --out @OUT
row replay_magic_only  -      "magic_only.ulg" -- replay "$W/magic_only.ulg" --out @OUT
row replay_csv_columns -      "csv_junk/log.csv: no column t " -- replay "$W/csv_junk/log.csv" --out @OUT
row replay_bad_scenario -     "'heavy' is not a number" -- replay "$flight" --scenario "$W/wrong_type.yaml" --out @OUT
row replay_observer    -      "kalman not in {paper,adaptive}" -- replay "$flight" --observer kalman --out @OUT
row replay_rate        -      "--rate" -- replay "$flight" --rate 5 --out @OUT
row replay_hover       -      "--hover" -- replay "$flight" --hover 1.5 --out @OUT
row replay_no_out      -      "--out is required" -- replay "$flight"
row replay_out_is_file -      "a_file" -- replay "$flight" --out "$W/a_file/sub"
row calibrate_no_flight -     "magic_only.ulg" -- calibrate "$W/magic_only.ulg" --out @OUT
row calibrate_exists   -      "a_file: exists (give --force to replace it)" -- calibrate "$flight" --out "$W/a_file"
[ "$(cat "$W/a_file")" = x ] || { echo "FAIL calibrate_exists: the existing file was changed"; fail=1; }
# ---- identify ----
row identify_missing   -      "does_not_exist.ulg: no such file" -- identify "$W/does_not_exist.ulg" --out @OUT
row identify_junk      -      "junk.ulg: not a ULog, and no scenario.yaml beside it" -- identify "$W/junk.ulg" --out @OUT
row identify_csv_columns -    "csv_junk/log.csv: no column t " -- identify "$W/csv_junk/log.csv" --out @OUT
row identify_hop       -      "C_L and C_D are not identifiable from this log: it has no horizontal manoeuvre" -- identify "$flight" --out @OUT
row identify_only      -      "lift not in {all,hover}" -- identify "$flight" --only lift --out @OUT
row identify_motor_lag -      "--motor-lag" -- identify "$flight" --motor-lag 2 --out @OUT
row identify_window    -      "--window" -- identify "$flight" --window -1 --out @OUT
row identify_mass      -      "--mass" -- identify "$flight" --mass 0 --out @OUT
row identify_no_out    -      "--out is required" -- identify "$flight"
row identify_exists    -      "a_file: exists (give --force to replace it)" -- identify "$flight" --only hover --out "$W/a_file"
[ "$(cat "$W/a_file")" = x ] || { echo "FAIL identify_exists: the existing file was changed"; fail=1; }
# ---- compare ----
row compare_missing    -      "does_not_exist.yaml: cannot open the scenario file" -- compare "$W/does_not_exist.yaml" --out @OUT
row compare_unreadable nobody "unreadable.yaml: cannot open the scenario file" -- compare "$W/unreadable.yaml" --out @OUT
row compare_empty      -      "the scenario is empty" -- compare "$W/empty.yaml" --out @OUT
row compare_binary     -      "binary.yaml" -- compare "$W/binary.yaml" --out @OUT
row compare_wrong_type -      "'heavy' is not a number" -- compare "$W/wrong_type.yaml" --out @OUT
row compare_no_out     -      "--out is required" -- compare "$W/ok.yaml"
row compare_bad_controller - "'pid' is not one of" -- compare "$W/ok.yaml" --out @OUT --controllers stc-sto,pid
row compare_empty_controller - "'' is not one of" -- compare "$W/ok.yaml" --out @OUT --controllers ''
row compare_twice_controller - "'stc-sto' is given twice" -- compare "$W/ok.yaml" --out @OUT --controllers stc-sto,stc-sto
row compare_same_name  -      "have the same name 'twin'" -- compare "$W/twin_a.yaml" "$W/twin_b.yaml" --out @OUT
row compare_jobs_text  -      "--jobs" -- compare "$W/ok.yaml" --out @OUT --jobs many
# ---- sweep ----
row sweep_missing      -      "does_not_exist.yaml: cannot open the campaign file" -- sweep "$W/does_not_exist.yaml" --out @OUT
row sweep_unreadable   nobody "unreadable.yaml: cannot open the campaign file" -- sweep "$W/unreadable.yaml" --out @OUT
row sweep_empty        -      "empty.yaml" -- sweep "$W/empty.yaml" --out @OUT
row sweep_binary       -      "binary.yaml" -- sweep "$W/binary.yaml" --out @OUT
row sweep_directory    -      "dir.yaml" -- sweep "$W/dir.yaml" --out @OUT
row sweep_runs_negative -     "runs: -3 is out of range (allowed [1, 100000000])" -- sweep "$W/c_runs_negative.yaml" --out @OUT
row sweep_runs_text    -      "runs: 'many' is not an integer" -- sweep "$W/c_runs_text.yaml" --out @OUT
row sweep_runs_quoted  -      "runs: must be an integer, not a string" -- sweep "$W/c_runs_quoted.yaml" --out @OUT
row sweep_fifo         -      "fifo.yaml: is a FIFO, not a campaign file" -- sweep "$W/fifo.yaml" --out @OUT
row sweep_dev_zero     -      "/dev/zero: is a character device, not a campaign file" -- sweep /dev/zero --out @OUT
row sweep_huge         -      "a campaign file may hold" -- sweep "$W/huge.yaml" --out @OUT
row sweep_base_zero    -      "/dev/zero: is a character device, not a scenario file" -- sweep "$W/c_base_zero.yaml" --out @OUT
row sweep_base_fifo    -      "fifo.yaml: is a FIFO, not a scenario file" -- sweep "$W/c_base_fifo.yaml" --out @OUT
row sweep_name_list    -      "c_name_list.yaml:1:7: name: must be a string" -- sweep "$W/c_name_list.yaml" --out @OUT
row sweep_seed_1e300   -      "c_seed_huge.yaml:3:7: seed: '1e300' is not an integer" -- sweep "$W/c_seed_huge.yaml" --out @OUT
row sweep_seed_2_64    -      "c_seed_2_64.yaml:3:7: seed: 18446744073709551616 is out of range (allowed [0, 18446744073709551615])" -- sweep "$W/c_seed_2_64.yaml" --out @OUT
row sweep_dup_param    -      "c_dup_param.yaml:5:3: parameters.vehicle.mass: given twice" -- sweep "$W/c_dup_param.yaml" --out @OUT
row sweep_index_huge   -      "c_index_huge.yaml:4:3: parameters.vehicle.inertia[99999999999]: index 99999999999 of 'inertia' is out of range" -- sweep "$W/c_index_huge.yaml" --out @OUT
row sweep_grid_16x16   -      "c_grid_16x16.yaml:10:24: parameters.model.c_drag: with this one, the 7 grid parameters make more than 100000000 grid cells" -- sweep "$W/c_grid_16x16.yaml" --out @OUT
row sweep_bad_range    -      "parameters.vehicle.mass: uniform needs lo <= hi" -- sweep "$W/c_bad_range.yaml" --out @OUT
row sweep_unknown_field -     "parameters.vehicle.colour: is not a scenario field" -- sweep "$W/c_unknown_field.yaml" --out @OUT
row sweep_base_missing -      "base: 'does_not_exist.yaml' not found (relative to the campaign file's folder $W)" -- sweep "$W/c_base_missing.yaml" --out @OUT
row sweep_shard_text   -      "--shard: 'x' must be K/N" -- sweep "$W/c_ok.yaml" --out @OUT --shard x
row sweep_shard_range  -      "--shard: '3/2' must be K/N" -- sweep "$W/c_ok.yaml" --out @OUT --shard 3/2
row sweep_shard_zero   -      "--shard: '0/0' must be K/N" -- sweep "$W/c_ok.yaml" --out @OUT --shard 0/0
row sweep_shard_negative -    "--shard: '1/-2' must be K/N" -- sweep "$W/c_ok.yaml" --out @OUT --shard 1/-2
row sweep_shard_space  -      "--shard: ' 0/2' must be K/N" -- sweep "$W/c_ok.yaml" --out @OUT --shard " 0/2"
row sweep_shard_plus   -      "--shard: '+0/2' must be K/N" -- sweep "$W/c_ok.yaml" --out @OUT --shard +0/2
row sweep_shard_huge   -      "--shard: '0/18446744073709551617' must be K/N" -- sweep "$W/c_ok.yaml" --out @OUT --shard 0/18446744073709551617
row sweep_jobs_huge    -      "--jobs" -- sweep "$W/c_ok.yaml" --out @OUT --jobs 99999
row sweep_no_out       -      "--out is required" -- sweep "$W/c_ok.yaml"
row sweep_run_range    -      "--run: 2 is not a run of $W/c_ok.yaml (it has runs 0-1)" -- sweep "$W/c_ok.yaml" --out @OUT --run 2
row sweep_run_text     -      "--run" -- sweep "$W/c_ok.yaml" --out @OUT --run first
row sweep_run_negative -      "'-1' is not a run index" -- sweep "$W/c_ok.yaml" --out @OUT --run -1
row sweep_run_space    -      "' 1' is not a run index" -- sweep "$W/c_ok.yaml" --out @OUT --run " 1"
row sweep_run_shard    -      "--shard excludes --run" -- sweep "$W/c_ok.yaml" --out @OUT --run 0 --shard 0/2
row sweep_print_no_run -      "--print-scenario requires --run" -- sweep "$W/c_ok.yaml" --print-scenario
row sweep_out_is_file  -      "a_file" -- sweep "$W/c_ok.yaml" --out "$W/a_file"
before=$(cd "$W/taken" && find . -type f -exec md5sum {} + | sort)
row sweep_other_campaign - "holds results of a different campaign" -- sweep "$W/c_ok.yaml" --out "$W/taken"
after=$(cd "$W/taken" && find . -type f -exec md5sum {} + | sort)
[ "$before" = "$after" ] || { echo "FAIL sweep_other_campaign: the other campaign's files changed"; fail=1; }
# ---- observe-demo ----
row demo_nan           -      "'nan' is not a finite number" -- observe-demo --velocity-noise nan
row demo_inf           -      "'inf' is not a finite number" -- observe-demo --loss inf
row demo_text          -      "--duration" -- observe-demo --duration long
row demo_range         -      "--velocity-noise" -- observe-demo --velocity-noise -1
row demo_conflict      -      "--onset: must be at least 2 s before the end of --duration" -- observe-demo --duration 10 --onset 9
row demo_unknown_option -     "--bogus" -- observe-demo --bogus
# ---- fly / sitl: option errors only (no vehicle, no network) ----
if "$cli" fly --help > /dev/null 2>&1; then
  row fly_no_scenario  -      "--scenario is required" -- fly --out @OUT
  row fly_bad_sysid    -      "--sysid" -- fly --connect udp://127.0.0.1:9 --scenario "$W/ok.yaml" --out @OUT --sysid 300
  row fly_bad_number   -      "--land-speed" -- fly --connect udp://127.0.0.1:9 --scenario "$W/ok.yaml" --out @OUT --land-speed fast
  row fly_calib_too_long -    "--calibrate-hover" -- fly --connect udp://127.0.0.1:9 --scenario "$W/ok.yaml" --out @OUT --calibrate-hover 121
  row fly_calib_no_observer -  "--calibrate-hover: thrust.calibrate_hover: needs the paper's observer" -- fly --connect udp://127.0.0.1:9 --scenario "$W/pid.yaml" --out @OUT --calibrate-hover 5
  row fly_unknown_option -    "--bogus" -- fly --connect udp://127.0.0.1:9 --scenario "$W/ok.yaml" --out @OUT --bogus
  # A signing key is never echoed: neither a mistyped one nor a key file's content.
  row fly_short_key    -      "--signing-key: 62 hexadecimal characters given instead of 64, and no such file" -- fly --connect udp://127.0.0.1:9 --scenario "$W/ok.yaml" --out @OUT --signing-key c0ffee00c0ffee00c0ffee00c0ffee00c0ffee00c0ffee00c0ffee00c0ffee
  row fly_key_directory -     "dir.yaml: not a regular file" -- fly --connect udp://127.0.0.1:9 --scenario "$W/ok.yaml" --out @OUT --signing-key "$W/dir.yaml"
fi
if "$cli" sitl --help > /dev/null 2>&1; then
  row sitl_no_scenario -      "--scenario is required" -- sitl
  row sitl_bad_frame   -      "--odometry-frame" -- sitl --scenario "$W/ok.yaml" --odometry-frame sideways
  row sitl_bad_number  -      "--realtime-factor" -- sitl --scenario "$W/ok.yaml" --realtime-factor 1000
  row sitl_unknown_option -   "--bogus" -- sitl --scenario "$W/ok.yaml" --bogus
  printf '%s\n' deadbeefdeadbeefdeadbeefdeadbeefdeadbeefdeadbeefdeadbeefdeadbeeX > "$W/bad.key"
  row sitl_bad_key_file -     "bad.key: must hold exactly 64 hexadecimal characters (a 32-byte key), holds 64 characters, not all hexadecimal" -- sitl --scenario "$W/ok.yaml" --signing-key "$W/bad.key"
  row sitl_missing_key -      "no_such.key: neither 64 hexadecimal characters nor a readable file" -- sitl --scenario "$W/ok.yaml" --signing-key "$W/no_such.key"
fi
if grep -lqi -e c0ffee00 -e deadbeef "$W"/*.err 2> /dev/null; then
  fail=1
  echo "FAIL: a signing key was printed: $(grep -li -e c0ffee00 -e deadbeef "$W"/*.err | tr '\n' ' ')"
fi

chmod -R u+rwX "$W" 2> /dev/null
for s in "${skipped[@]}"; do echo "skipped: $s"; done
[ $fail -eq 0 ] && echo "bad input: ok ($rows rows, ${#skipped[@]} skipped)"
exit $fail
