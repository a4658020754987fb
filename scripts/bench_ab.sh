#!/bin/bash
# Compare two (or more) builds of `ratchet` on one scene by alternating short benchmarks,
# so that a machine whose speed drifts in spells (docs/PERFORMANCE.md, the Zen 3 VM) gives
# every build samples from the same spells. Prints, per build, the fastest and the median of
# the ns per sub-grain-step of `ratchet bench` (each run: 20 time units of settling, then 2
# samples of --steps steps, the fastest kept).
#
#   scripts/bench_ab.sh SCENE ROUNDS BINARY... 
#   e.g. scripts/bench_ab.sh table1-2-dimers 10 /tmp/ratchet-old target/release/ratchet
#
# Environment: STEPS (default 40000) steps per sample.
set -euo pipefail
if [ $# -lt 3 ]; then
    echo "usage: $0 SCENE ROUNDS BINARY..." >&2
    exit 2
fi
scene=$1
rounds=$2
shift 2
steps=${STEPS:-40000}
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for _ in $(seq "$rounds"); do
    for b in "$@"; do
        v=$("$b" bench --scenes "$scene" --wide '' --repeats 2 --steps "$steps" --settle 20 | awk -v s="$scene" '$1 == s {print $4}')
        if [ -z "$v" ]; then
            echo "$b printed no row for $scene" >&2
            exit 1
        fi
        echo "$b $v" >>"$log"
    done
done
for b in "$@"; do
    awk -v b="$b" '$1 == b {print $2}' "$log" | sort -n |
        awk -v b="$b" -v s="$scene" '{a[NR] = $1} END {printf "%s  %s  fastest %.2f  median %.2f ns per sub-grain-step (%d runs)\n", s, b, a[1], a[int((NR + 1) / 2)], NR}'
done
