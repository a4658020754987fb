#!/usr/bin/env bash
# Cost per atom-step against N for LAMMPS and for ours on the same work (issue 6, item 3, as
# context): the flat-base monomer scene of compare.sh copied REPS times side by side in x
# (LAMMPS: `replicate R 1 1` of mono.data; ours: flat-200-monomers.toml with box.width 20 R and
# 200 R monomers), each program on one core, run in turn ROUNDS times. Prints ns per atom-step
# of every run, and for each program its fastest figure at each N over its fastest at the first.
#
#   benches/lammps/scaling.sh                        # REPS="5 50 500" (10^3, 10^4, 10^5 atoms)
#   ROUNDS=3 REPS="5 500" ATOM_STEPS=4e7 benches/lammps/scaling.sh
#
# Each run settles SETTLE time units (default 20) untimed, then times ATOM_STEPS / N steps
# (at least 200). Every timed run is checked as in compare.sh: LAMMPS's timed loop has the
# steps asked, its last thermo line the step and all 200 R atoms, no ERROR; ours exits 0 and
# reports the steps asked.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
ROUNDS=${ROUNDS:-3}
REPS=${REPS:-"5 50 500"}
ATOM_STEPS=${ATOM_STEPS:-2e7}
SETTLE=${SETTLE:-20}
source "$here/common.sh"

lammps_ns() { # reps steps -> ns per atom-step of the timed run
  local rep=$1 steps=$2 n=$((200 * $1)) log="$tmp/lmp.log"
  local last=$((settle_steps + steps))
  (cd "$here" && "$LMP" -in in.mono -log none -screen "$log" -var rep "$rep" -var dt "$DT" -var settle "$settle_steps" \
     -var steps "$steps" -var wallk "$WALLK" -var skin "$SKIN") >/dev/null 2>&1 || { echo "LAMMPS rep $rep failed:" >&2; tail -5 "$log" >&2; exit 1; }
  if grep -q "ERROR" "$log"; then echo "LAMMPS rep $rep: $(grep ERROR "$log" | head -1)" >&2; exit 1; fi
  local loop; loop=$(grep "^Loop time of" "$log" | tail -1)
  [[ "$(awk '{print $9}' <<<"$loop")" == "$steps" ]] || { echo "LAMMPS rep $rep: timed loop is not $steps steps" >&2; exit 1; }
  local end; end=$(awk -v s="$last" '$1 == s && NF == 3 {print $2}' "$log" | tail -1)
  [[ "$end" == "$n" ]] || { echo "LAMMPS rep $rep: did not reach step $last with $n atoms" >&2; exit 1; }
  awk -v s="$steps" -v n="$n" '{printf "%.2f", $4 / s / n * 1e9}' <<<"$loop"
}

ours_ns() { # reps steps -> ns per sub-grain-step of the timed sample
  local rep=$1 steps=$2 csv="$tmp/ours.csv"
  "$RATCHET" bench --scenes "$here/flat-200-monomers.toml" --wide '' --steps "$steps" --settle "$SETTLE" --dt "$DT" \
     --repeats 1 --set "box.width=$((20 * rep))" --set "species.0.count=$((200 * rep))" --csv "$csv" >/dev/null \
     || { echo "ratchet bench rep $rep failed" >&2; exit 1; }
  [[ "$(awk -F, 'NR == 2 {print $5}' "$csv")" == "$steps" ]] || { echo "ratchet rep $rep: not $steps timed steps" >&2; exit 1; }
  awk -F, 'NR == 2 {printf "%.2f", $9}' "$csv"
}

echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'); load: $(cut -d' ' -f1-3 /proc/loadavg)"
export OMP_NUM_THREADS=1 RAYON_NUM_THREADS=1
echo "dt $DT, $ATOM_STEPS atom-steps timed per run after $SETTLE time units, skin $SKIN, LAMMPS wall spring $WALLK, $ROUNDS rounds"
printf "%8s %5s %14s %14s\n" atoms round lammps_ns ours_ns
declare -A bl bo
for r in $(seq "$ROUNDS"); do
  for rep in $REPS; do
    n=$((200 * rep))
    steps=$(awk -v a="$ATOM_STEPS" -v n="$n" 'BEGIN{s = int(a / n + 0.5); if (s < 200) s = 200; print s}')
    l=$(lammps_ns "$rep" "$steps"); o=$(ours_ns "$rep" "$steps")
    printf "%8d %5d %14s %14s\n" "$n" "$r" "$l" "$o"
    bl[$rep]=$(awk -v a="$l" -v b="${bl[$rep]:-1e30}" 'BEGIN{print (a < b) ? a : b}')
    bo[$rep]=$(awk -v a="$o" -v b="${bo[$rep]:-1e30}" 'BEGIN{print (a < b) ? a : b}')
  done
done
first=${REPS%% *}
echo "fastest of $ROUNDS, ns per atom-step (and against $((200 * first)) atoms):"
for rep in $REPS; do
  printf "%8d  LAMMPS %10s (x%s)  ours %8s (x%s)  LAMMPS/ours %s\n" $((200 * rep)) "${bl[$rep]}" \
    "$(awk -v a="${bl[$rep]}" -v b="${bl[$first]}" 'BEGIN{printf "%.2f", a / b}')" "${bo[$rep]}" \
    "$(awk -v a="${bo[$rep]}" -v b="${bo[$first]}" 'BEGIN{printf "%.2f", a / b}')" \
    "$(awk -v a="${bl[$rep]}" -v b="${bo[$rep]}" 'BEGIN{printf "%.2f", a / b}')"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
