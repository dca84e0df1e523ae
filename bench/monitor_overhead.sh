#!/usr/bin/env bash
# The monitor's cost to the team: the three-robot coordinated soccer (case B, GSPN world) with
# `tasknet launch --monitor` and its page open in headless Chromium (with), with the monitor and
# no page (monitor), or with no monitor (without). Prints the team's episode throughput (episodes
# / the run's seconds from results.json). MODE is the world's pace: lockstep (the default: as
# fast as the machine goes, every CPU cycle the monitor and the browser take is the team's) or
# factor:K (K times real time, as a team is watched).
#
#   bench/monitor_overhead.sh with|monitor|without [EPISODES] [MODE]
#   farm-bench -n 5 --timeout 900 --vs 'bench/monitor_overhead.sh without 300' -- bench/monitor_overhead.sh with 300
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mode=${1:?usage: monitor_overhead.sh with|monitor|without [EPISODES] [MODE]}
episodes=${2:-30}
pace=${3:-lockstep}
bin=${TASKNET_BUILD_DIR:-$root/build}/bin
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
args=("$root/configs/thesis/coordinated_soccer.yaml" --set case=B --world gspn --episodes "$episodes"
      --max-time 20 --seed 7 --mode "$pace" --no-prediction --no-progress -o "$out/run")
if [[ $mode == monitor ]]; then
  port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  "$bin/tasknet" launch "${args[@]}" --monitor "$port" 2>"$out/launch.log"
elif [[ $mode == with ]]; then
  port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  "$bin/tasknet" launch "${args[@]}" --monitor "$port" 2>"$out/launch.log" &
  launch=$!
  for _ in $(seq 1 600); do [[ -s $out/run/logs/monitor.address ]] && break; sleep 0.05; done
  # A real page stays attached until the stream ends with the run (virtual time waits for it).
  chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$out/profile" --virtual-time-budget=3600000 --dump-dom \
    "http://127.0.0.1:$port/" >"$out/page.html" 2>/dev/null &
  browser=$!
  wait "$launch"
  # Chromium's helpers carry the profile on their command lines: stop them all.
  pkill -f -- "--user-data-dir=$out/profile" 2>/dev/null || true
  wait "$browser" 2>/dev/null || true
else
  "$bin/tasknet" launch "${args[@]}" 2>"$out/launch.log"
fi
python3 - "$out/run/results.json" <<'PY'
import json, sys
point = json.load(open(sys.argv[1]))["points"][0]
n = point["episodes"]
print(f"{n} episodes in {point['seconds']:.2f} s: {n / point['seconds']:.3f} episodes/s")
PY
