#!/usr/bin/env bash
# Cost per sub-grain-step of settled wide piles (issue 6, item 3) counted, not timed: the
# instructions and the data-cache misses of valgrind's cache model, set to the Zen 3 VM's
# caches (L1d 32 KiB and L2 512 KiB, 8-way, 64-byte lines; valgrind models two levels, so
# its "LL" is the L2 here and an LL miss is a trip to the L3 or beyond). The counts do not
# depend on the machine's load, which on the VM moves a timing by ±10% from one minute to the
# next (docs/PERFORMANCE.md, twenty-fifth session), so they settle differences of 1–5% that
# timings cannot. They are a model, not a time: the time also depends on how well the misses
# overlap.
#
#   benches/callgrind_cost.sh [rows] [sub-grain-steps per sample]
#
# Rows as `examples/settled_scaling.rs` takes them (default 1000,30000,100000; e.g.
# 30000:k8), one callgrind run each, one sample of whole drive periods (at least 1792 steps),
# default 10⁷ sub-grain-steps. Only `World::run` is counted (--toggle-collect), so the
# settling and the copy of the pile are not; piles are settled first, natively, into
# $CACHE (default ~/.cache/grain-ratchet/settled). 30 000 sub-grains is the smallest pile
# that takes time-skewed windows; per sub-grain-step its instructions are within 1% of 10⁵'s
# and its L2 misses within 10% (0.37 against 0.40), in about 5 minutes against 11.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "callgrind_cost: valgrind is needed (Debian: apt-get install valgrind)" >&2; exit 2; }
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$HOME/.cache/grain-ratchet/target}"
cargo build --release --quiet --example settled_scaling
bin="$CARGO_TARGET_DIR/release/examples/settled_scaling"
rows="${1:-1000,30000,100000}"
work="${2:-1e7}"
cache="${CACHE:-$HOME/.cache/grain-ratchet/settled}"
mkdir -p "$cache"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf '%-16s %8s %10s %10s %10s %10s\n' row steps "Ir/sub" "D1miss/sub" "L2miss/sub" "L2 rd/wr"
for row in ${rows//,/ }; do
  n="${row%%:*}"
  # Settled natively (and cached) first: under valgrind that would take an hour at 10⁵.
  CACHE="$cache" "$bin" "$n" 1 1 >/dev/null 2>&1
  CACHE="$cache" WARM=0 valgrind --tool=callgrind --toggle-collect='*World>::run' --cache-sim=yes \
    --D1=32768,8,64 --LL=524288,8,64 --callgrind-out-file="$out/cg" "$bin" "$row" "$work" 1 \
    >"$out/stdout" 2>"$out/stderr"
  way="${row#*:}"; [ "$way" = "$row" ] && way=default
  steps=$(sed -n "s/^row $n:$way: \([0-9]*\) steps per sample$/\1/p" "$out/stderr")
  [ -n "$steps" ] || { echo "callgrind_cost: no step count for row $row (see $out/stderr)" >&2; exit 1; }
  # PROGRAM TOTALS: Ir Dr Dw I1mr D1mr D1mw ILmr DLmr DLmw.
  callgrind_annotate --auto=no "$out/cg" | grep 'PROGRAM TOTALS' | sed 's/([^)]*)//g; s/,//g' |
    awk -v row="$row" -v steps="$steps" -v n="$n" '{
      s = steps * n
      printf "%-16s %8d %10.2f %10.3f %10.4f %5.3f/%.3f\n", row, steps, $1 / s, ($5 + $6) / s, ($8 + $9) / s, $8 / s, $9 / s
    }'
done
