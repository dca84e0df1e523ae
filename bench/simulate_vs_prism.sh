#!/usr/bin/env bash
# The statistical engine against PRISM's simulator, in one run, on the same model and property:
# Kanban-PT-00005 with every rate 1 (PRISM's model written by ../shared/tools/pnml2prism.py) and
# P=? [ F<=10 p_P1=0 ], N paths each (default 100000). Prints both sampling rates (PRISM's own
# "Sampling complete" figure, start-up excluded) and their ratio, then bench_simulate's figures.
#   bench/simulate_vs_prism.sh [N]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
paths=${1:-100000}
prism=${PRISM:-$root/../shared/tools/prism}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
model=$root/tests/data/mcc/Kanban-PT-00005/model.pnml
python3 "$root/../shared/tools/pnml2prism.py" "$model" 5 >"$work/kanban.sm" 2>/dev/null
"$prism" "$work/kanban.sm" -pf 'P=? [ F<=10 p_P1=0 ]' -sim -simsamples "$paths" >"$work/prism.out" 2>&1
prism_line=$(grep -E '^Sampling complete' "$work/prism.out")
prism_seconds=$(sed -E 's/.* in ([0-9.]+) seconds.*/\1/' <<<"$prism_line")
prism_result=$(grep -E '^Result' "$work/prism.out")
echo "PRISM:   $prism_line"
echo "PRISM:   $prism_result"
tasknet_out=$("$root/build/bench/bench_simulate" "$paths")
echo "$tasknet_out"
tasknet_seconds=$(grep -E '^kanban, 2 threads:' <<<"$tasknet_out" | sed -E 's/.*: +([0-9.]+) s,.*/\1/')
tasknet_one=$(grep -E '^kanban, 1 thread:' <<<"$tasknet_out" | sed -E 's/.*: +([0-9.]+) s,.*/\1/')
awk -v p="$prism_seconds" -v t="$tasknet_seconds" -v o="$tasknet_one" -v n="$paths" 'BEGIN {
  printf "paths per second: PRISM %.0f, TaskNet %.0f on 2 threads (%.0f on 1): %.1fx PRISM (%.1fx on 1 thread)\n",
         n / p, n / t, n / o, p / t, p / o }'
