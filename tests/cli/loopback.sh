# What every loopback test (sitl and fly on 127.0.0.1) sets up the same way; sourced, not run:
#   source "$(dirname "${BASH_SOURCE[0]}")/loopback.sh" WORKDIR
# WORKDIR is emptied (it is $work afterwards); every process whose pid is added to the array
# `pids` is killed on exit, whatever happens. Also:
#   free_port        prints a free UDP port on 127.0.0.1
#   port             one such port, drawn once
#   rt, sitl_rt      fly's --rt-priority 50 and `chrt -f 40` for sitl when this process may use
#                    SCHED_FIFO (root); empty otherwise
#   fly_short        the absolute path of examples/fly_short.yaml, what the loopback tests fly
#   wait_for FILE PATTERN SECONDS   waits until FILE has a line matching PATTERN (1 on timeout,
#                    FILE printed)
work=$1
rm -rf "$work" && mkdir -p "$work"
pids=()
loopback_cleanup() { for p in "${pids[@]:-}"; do [ -n "$p" ] && kill -9 "$p" 2>/dev/null || true; done; }
trap loopback_cleanup EXIT

free_port() { /usr/bin/python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
port=$(free_port)

rt=() sitl_rt=()
if command -v chrt > /dev/null && chrt -f 1 true 2> /dev/null; then rt=(--rt-priority 50) sitl_rt=(chrt -f 40); fi

fly_short="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/examples/fly_short.yaml"

wait_for() {  # wait_for FILE PATTERN SECONDS
  local i
  for ((i = 0; i < $3 * 20; i++)); do grep -q "$2" "$1" 2>/dev/null && return 0; sleep 0.05; done
  echo "timed out waiting for '$2' in $1"; cat "$1" || true; return 1
}
