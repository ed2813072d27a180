#!/usr/bin/env bash
# `supertwist fly` through `supertwist sitl` on loopback, in real time, while a third process attacks
# the link (README "the bridge under bad conditions"). One case per call, so ctest reports them
# separately; every case flies examples/fly_short.yaml (the clean reference flight of empty, junk
# and signed once, as the case `reference`, when its folder is given as a fourth argument):
#   empty    a clean flight first, then the same flight with 5000 zero-length datagrams/s for 2 s
#            (from 6 s of flight time, in the 5-12 s phase) sent to fly's port and, as many, to
#            sitl's port, from other local ports: the flight completes with no failsafe, its RMS
#            altitude error is within 1.2x of the clean flight's over 5-12 s and over the flood
#            itself (6-8.5 s, from log.csv), and both ends counted (nearly) every datagram of the
#            flood (fly.link.empty, sitl's "link" event).
#   junk     the same with junk datagrams: 1 byte, 64 random bytes, a MAVLink-looking 0xFD start, and
#            one in ten larger than the receive buffer (3000 bytes): same bounds; counted as empty,
#            oversize or from another address.
#   hijack   during the whole flight another local port sends sitl 1-byte junk at 1 kHz, a second
#            client's HEARTBEATs (sysid 250), and COMMAND_LONGs (disarm with the force code, land)
#            as sysid 250 and as fly's own sysid 245: sitl stays locked to fly (it gets its
#            ODOMETRY: no failsafe, the flight completes), none of those commands is obeyed or
#            acknowledged, and sitl counted them (foreign_address, rejected_commands, one client).
#   hardland sitl loses 60 % of every motor's effectiveness at 8 s of physics time (--motor-loss):
#            the vehicle goes down; fly sees the fast descent at ground contact: status crashed,
#            failure "hard touchdown ...", fly.failed true, exit 1; the touchdown speed fly saw (the
#            mocap-rate, delayed state) is at least 60 % of the one sitl simulated.
#   signed   MAVLink 2 signing: a clean unsigned flight, then the same flight with both ends given the
#            same --signing-key (sitl from a key file, fly as 64 hex characters): it completes with no
#            failsafe, RMS e_z over 5-12 s within 1.2x of the unsigned flight's, every frame both ways
#            signed and accepted (0 unsigned, 0 bad signatures, 0 replayed at either end).
#   badkey   sitl and fly given different keys: sitl accepts nothing from fly (so it never takes fly
#            as its client and sends it nothing), fly never gets a vehicle state: status not_flown,
#            exit non-zero, no state accepted, and sitl counted fly's frames as bad signatures.
# When this process may use SCHED_FIFO (root), fly runs with --rt-priority 50 and sitl under
# chrt -f 40, as README recommends for a companion computer: the bounds are about the link, not about
# a shared host's scheduler; otherwise normal scheduling. The attacker always runs normally.
# Usage: fly_sitl_hostile.sh CLI WORKDIR CASE [REFERENCE_WORKDIR].
# Random free ports; every process is killed on exit, whatever happens.
set -euo pipefail
cli=$1
work=$2
case_name=$3
reference=${4:-}  # the folder of a reference flight already flown (case reference), if any
[ "$case_name" = reference ] && reference=""  # the reference case flies it
source "$(dirname "${BASH_SOURCE[0]}")/loopback.sh" "$work"

scenario=$fly_short
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
case "$case_name" in
reference | empty | junk | hijack | hardland | signed | badkey) ;;
*) echo "unknown case $case_name"; exit 2 ;;
esac

# fly_one NAME ATTACK [sitl options...]: one flight into $work/NAME; ATTACK (none, empty, junk,
# hijack) starts with the mission; fly gets the options in the array fly_args. Leaves fly's exit
# status in $work/NAME/rc.
fly_args=()
fly_one() {
  local name=$1 attack=$2
  shift 2
  local dir="$work/$name" sport fport
  mkdir -p "$dir"
  sport=$(free_port)
  fport=$(free_port)
  "${sitl_rt[@]}" "$cli" sitl --listen "udp://127.0.0.1:$sport" --scenario "$scenario" --events "$dir/sitl_events.jsonl" \
    --once --max-time 80 "$@" 2> "$dir/sitl.err" &
  local sitl_pid=$!
  pids+=("$sitl_pid")
  sleep 0.3
  "$cli" fly --connect "udp://127.0.0.1:$sport" --local-port "$fport" --scenario "$scenario" --arm \
    --out "$dir/fly" --quiet "${rt[@]}" "${fly_args[@]}" 2> "$dir/fly.err" &
  local fly_pid=$!
  pids+=("$fly_pid")
  if [ "$attack" != none ]; then
    wait_for "$dir/fly.err" mission_start 20
    # The floods start 6 s into the flight (mission_start is printed at t = 0), in the 5-12 s phase.
    local after=6
    [ "$attack" = hijack ] && after=0
    /usr/bin/python3 "$here/link_attack.py" "$attack" "$fport" "$sport" "$after" > "$dir/attack.json" &
    attack_pid=$!
    pids+=("$attack_pid")
  fi
  local rc=0
  wait "$fly_pid" || rc=$?
  echo "$rc" > "$dir/rc"
  # The flight is over: a long attack stops now (what it sent, sitl is still there to count).
  if [ "$attack" != none ]; then kill -TERM "$attack_pid" 2>/dev/null || true; fi
  # --once: sitl exits by itself when the flight has ended, writing its "link" counters.
  for ((i = 0; i < 200; i++)); do kill -0 "$sitl_pid" 2>/dev/null || break; sleep 0.05; done
  kill -TERM "$sitl_pid" 2>/dev/null || true
  wait "$sitl_pid" || { echo "sitl exited non-zero"; cat "$dir/sitl.err"; exit 1; }
  wait  # the attack, if any
}

# fly_reference: the clean flight the attacked one is measured against, into $work/clean. It is a
# yardstick, not the subject: when a loaded host starves it of real time (a failsafe in a flight
# with nothing attacking the link), it is flown again, at most three times in all, and each
# discarded try is printed. The attacked flight is never flown again.
fly_reference() {
  local try
  if [ -n "$reference" ]; then  # flown once for every case that needs it (ctest fixture)
    [ -s "$reference/clean/fly/summary.json" ] || { echo "no reference flight in $reference"; exit 1; }
    cp -r "$reference/clean" "$work/clean"
    return 0
  fi
  for try in 1 2 3; do
    fly_one clean none
    if /usr/bin/python3 - "$work/clean" <<'PY'
import json, sys
d = sys.argv[1]
s = json.load(open(f"{d}/fly/summary.json"))
rc = int(open(f"{d}/rc").read())
ok = rc == 0 and s["status"] == "completed" and s["fly"]["failsafes"] == []
if not ok:
    print(f"reference flight discarded: exit {rc}, status {s['status']}, failure {s['failure']}, "
          f"failsafes {s['fly']['failsafes']}")
sys.exit(0 if ok else 1)
PY
    then return 0; fi
    [ "$try" -lt 3 ] && rm -rf "$work/clean"
  done
  return 0  # the checks below report the last try's failure
}

case "$case_name" in
reference)  # the clean flight alone, for the cases that measure against it
  fly_reference
  exit 0
  ;;
empty | junk)
  fly_reference
  fly_one flood "$case_name"
  ;;
hijack) fly_one flood hijack ;;
hardland) fly_one crash none --motor-loss 0.6 --motor-loss-start 8 ;;
signed | badkey)
  # Test keys only (32 bytes each, as 64 hexadecimal characters); sitl reads its key from a file.
  key_a=5375706572547769737453696e696e67546573744b657941000102030405060a
  key_b=5375706572547769737453696e696e67546573744b657942000102030405060b
  (umask 077 && echo "$key_a" > "$work/sitl.key")
  if [ "$case_name" = signed ]; then
    fly_reference
    fly_args=(--signing-key "$key_a")
    fly_one flight none --signing-key "$work/sitl.key"
  else
    fly_args=(--signing-key "$key_b" --startup-timeout 4)
    fly_one flight none --signing-key "$work/sitl.key"
  fi
  # Neither end ever prints a key.
  if grep -rqi -e "$key_a" -e "$key_b" "$work"/*/*.err "$work"/*/sitl_events.jsonl "$work"/*/fly/summary.json; then
    echo "a signing key was printed"; exit 1
  fi
  ;;
esac

/usr/bin/python3 - "$work" "$case_name" <<'PY'
import json, sys
w, case = sys.argv[1], sys.argv[2]

def flight(name):
    s = json.load(open(f"{w}/{name}/fly/summary.json"))
    ev = [json.loads(l) for l in open(f"{w}/{name}/sitl_events.jsonl")]
    link = next(e for e in ev if e["event"] == "link")
    rc = int(open(f"{w}/{name}/rc").read())
    return s, ev, link, rc

if case in ("empty", "junk", "hijack"):
    s, ev, sl, rc = flight("flood")
    att = json.load(open(f"{w}/flood/attack.json"))
    fl, sc = s["fly"]["link"], sl["counters"]
    print(f"{case}: attack {att}")
    print(f"{case}: fly link {fl}")
    print(f"{case}: sitl link {sc}, client {sl['client']}")
    assert rc == 0, (rc, s["failure"])
    assert s["status"] == "completed" and s["failure"] is None and s["fly"]["failed"] is False, s["failure"]
    assert s["fly"]["failsafes"] == [], s["fly"]["failsafes"]
    assert sc["clients"] == 1 and sl["client"] == f"127.0.0.1:{att['fly_port']}", sl
    if case == "hijack":
        # sitl kept fly as its only client, ignored the rest and never obeyed the stranger.
        assert sc["foreign_address"] >= 0.95 * att["to_sitl"], (sc, att)
        assert sc["gcs_commands"] == 0, sc
        assert not any(e["event"] == "disarmed" and "commanded" in e["text"] for e in ev), ev
        assert not any(e["event"] == "mode_land" for e in ev), [e for e in ev if e["event"].startswith("mode")]
        assert att["answers"] == 0, att  # nothing came back to the stranger's port
        assert fl["states"] > 2000, fl
    else:
        clean, _, _, rc0 = flight("clean")
        assert rc0 == 0 and clean["status"] == "completed" and clean["fly"]["failsafes"] == [], (
            "reference flight", rc0, clean["status"], clean["failure"], clean["fly"]["failsafes"])
        a, b = s["phases"][1]["rms_ez"], clean["phases"][1]["rms_ez"]
        print(f"{case}: rms_ez 5-12 s flood {a:.4f} m, clean {b:.4f} m, ratio {a / b:.3f} (bound 1.2); "
              f"{att['to_fly']} datagrams to fly and {att['to_sitl']} to sitl in {att['seconds']:.2f} s")
        assert a / b <= 1.2, (a, b)
        # And over the flood itself (6-8.5 s of flight time), from every logged controller step.
        def rms_window(name, t0, t1):
            import csv, math
            rows = [r for r in csv.DictReader(open(f"{w}/{name}/fly/log.csv")) if t0 <= float(r["t"]) < t1]
            return math.sqrt(sum(float(r["ez"]) ** 2 for r in rows) / len(rows)), len(rows)
        (fa, fn), (ca, cn) = rms_window("flood", 6.0, 8.5), rms_window("clean", 6.0, 8.5)
        print(f"{case}: rms_ez 6-8.5 s (the flood) {fa:.4f} m over {fn} steps, clean {ca:.4f} m, ratio {fa / ca:.3f}")
        assert fn > 400 and cn > 400 and fa / ca <= 1.2, (fn, cn, fa, ca)
        assert att["to_fly"] >= 9900 and att["to_sitl"] >= 9900 and att["seconds"] < 2.5, att
        if case == "empty":
            assert fl["empty"] >= 0.95 * att["to_fly"], (fl, att)
            assert sc["empty"] >= 0.95 * att["to_sitl"], (sc, att)
        else:
            got_fly = fl["empty"] + fl["oversize"] + fl["foreign_address"]
            got_sitl = sc["empty"] + sc["oversize"] + sc["foreign_address"]
            assert got_fly >= 0.95 * att["to_fly"] and fl["oversize"] > 0, (fl, att)
            assert got_sitl >= 0.95 * att["to_sitl"] and sc["oversize"] > 0, (sc, att)
elif case == "signed":
    s, ev, sl, rc = flight("flight")
    clean, _, _, rc0 = flight("clean")
    fl, sc = s["fly"]["link"], sl["counters"]
    print(f"signed: fly link {fl}")
    print(f"signed: sitl link {sc}")
    assert rc == 0 and rc0 == 0, (rc, rc0, s["failure"], clean["failure"])
    assert s["status"] == "completed" and s["fly"]["failsafes"] == [] and s["fly"]["signed"] is True, s["failure"]
    assert clean["fly"]["signed"] is False
    a, b = s["phases"][1]["rms_ez"], clean["phases"][1]["rms_ez"]
    print(f"signed: rms_ez 5-12 s signed {a:.4f} m, unsigned {b:.4f} m, ratio {a / b:.3f} (bound 1.2); "
          f"fly accepted {fl['states']} states, sitl {sc['frames']} frames")
    assert a / b <= 1.2, (a, b)
    for c in (fl, sc):
        assert c["unsigned"] == 0 and c["bad_signature"] == 0 and c["replayed"] == 0 and c["malformed"] == 0, c
    assert fl["states"] > 2000 and sc["frames"] > 2000 and sc["clients"] == 1, (fl, sc)
elif case == "badkey":
    s, ev, sl, rc = flight("flight")
    fl, sc = s["fly"]["link"], sl["counters"]
    print(f"badkey: fly {s['status']}: {s['failure']}; exit {rc}")
    print(f"badkey: fly link {fl}")
    print(f"badkey: sitl link {sc}")
    assert rc != 0 and s["status"] == "not_flown" and s["fly"]["failed"] is True, (rc, s["status"])
    assert fl["states"] == 0 and fl["frames"] == 0, fl
    sent = fl["heartbeats_sent"] + fl["setpoints_sent"] + fl["commands_sent"]
    # Before it knows a vehicle fly sends only its HEARTBEAT (1 Hz): every one was rejected.
    assert sent >= 3 and sent - 1 <= sc["bad_signature"] <= sent, (sent, sc)
    assert sc["frames"] == 0 and sc["clients"] == 0 and sc["unsigned"] == 0, sc
else:
    s, ev, sl, rc = flight("crash")
    td = next(e for e in ev if e["event"] == "touchdown")
    sitl_vz = float(td["text"].split("vz = ")[1].split(" ")[0])
    print(f"hardland: fly: {s['failure']}; touchdown {s['fly']['touchdown']}; sitl: {td['text']}; exit {rc}")
    assert rc == 1, rc
    assert s["status"] == "crashed" and s["complete"] is False and s["crashed"] is True, s["status"]
    assert s["failure"].startswith("hard touchdown"), s["failure"]
    assert s["crash"]["reason"] == "hard touchdown" and s["crash"]["vz"] < -1.0, s["crash"]
    assert s["fly"]["failed"] is True and s["fly"]["touchdown"]["hard"] is True, s["fly"]
    assert "hard_touchdown" in [f["event"] for f in s["fly"]["failsafes"]], s["fly"]["failsafes"]
    # fly sees the mocap-rate, delayed state: at least 60 % of the speed sitl simulated at contact.
    assert sitl_vz < -1.0 and s["fly"]["touchdown"]["vz"] <= 0.6 * sitl_vz, (s["fly"]["touchdown"], sitl_vz)
PY
echo "fly/sitl hostile $case_name: ok"
