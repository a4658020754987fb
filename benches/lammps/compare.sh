#!/usr/bin/env bash
# Side by side with LAMMPS (issue 6): the flat-base 200-monomer scene and 100 dimers as rigid
# bodies, each program on one core, run in turn ROUNDS times (so that a machine's load falls
# on both alike); prints steps per second of each run and the ratio ours / LAMMPS.
#
#   benches/lammps/compare.sh                 # 5 rounds of 10^5 timed steps, dt 0.005
#   ROUNDS=3 STEPS=200000 DT=0.001 benches/lammps/compare.sh
#   RATCHET=path/to/ratchet LMP=lmp benches/lammps/compare.sh
#
# Both settle SETTLE time units (default 100) untimed, then time STEPS steps. Every timed run
# is checked to have reached its last step: LAMMPS's log must show the timed loop of STEPS
# steps, the final thermo line at step settle+STEPS with all 200 atoms, and no ERROR (a lost
# atom aborts it: thermo_modify lost error); ours must exit 0 (a blow-up is an error) and
# report STEPS timed steps. Any failed check stops the script with exit 1.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
ROUNDS=${ROUNDS:-5}
STEPS=${STEPS:-100000}
SETTLE=${SETTLE:-100}
source "$here/common.sh"
last=$((settle_steps + STEPS))

lammps_rate() { # input -> steps/s of the timed run
  local log="$tmp/lmp.log"
  (cd "$here" && "$LMP" -in "$1" -log none -screen "$log" -var dt "$DT" -var settle "$settle_steps" \
     -var steps "$STEPS" -var wallk "$WALLK" -var skin "$SKIN") >/dev/null 2>&1 || { echo "LAMMPS $1 failed:" >&2; tail -5 "$log" >&2; exit 1; }
  if grep -q "ERROR" "$log"; then echo "LAMMPS $1: $(grep ERROR "$log" | head -1)" >&2; exit 1; fi
  local loop; loop=$(grep "^Loop time of" "$log" | tail -1)
  local n; n=$(awk '{print $9}' <<<"$loop")
  [[ "$n" == "$STEPS" ]] || { echo "LAMMPS $1: timed loop of $n steps, not $STEPS" >&2; exit 1; }
  # The thermo line printed at the end of the timed run: step and atom count.
  local end; end=$(awk -v s="$last" '$1 == s && NF == 3 {print $2}' "$log" | tail -1)
  [[ "$end" == "200" ]] || { echo "LAMMPS $1: did not reach step $last with 200 atoms" >&2; exit 1; }
  awk -v n="$STEPS" '{printf "%.0f", n / $4}' <<<"$loop"
}

ours_rate() { # scene -> steps/s of the timed sample
  local csv="$tmp/ours.csv"
  "$RATCHET" bench --scenes "$here/$1" --wide '' --steps "$STEPS" --settle "$SETTLE" --dt "$DT" \
     --repeats 1 --csv "$csv" >/dev/null || { echo "ratchet bench $1 failed" >&2; exit 1; }
  local n; n=$(awk -F, 'NR == 2 {print $5}' "$csv")
  [[ "$n" == "$STEPS" ]] || { echo "ratchet $1: $n timed steps, not $STEPS" >&2; exit 1; }
  awk -F, 'NR == 2 {printf "%.0f", $7}' "$csv"
}

echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p'); load: $(cut -d' ' -f1-3 /proc/loadavg)"
export OMP_NUM_THREADS=1 RAYON_NUM_THREADS=1
echo "dt $DT, $STEPS timed steps after $SETTLE time units, skin $SKIN, LAMMPS wall spring $WALLK, $ROUNDS rounds, one thread each"
printf "%-8s %5s %12s %12s %7s\n" case round lammps_st/s ours_st/s ratio
for case in mono dimer; do
  case $case in mono) scene=flat-200-monomers.toml ;; dimer) scene=flat-100-dimers.toml ;; esac
  ratios=(); bl=0; bo=0
  for r in $(seq "$ROUNDS"); do
    l=$(lammps_rate "in.$case"); o=$(ours_rate "$scene")
    ratio=$(awk -v o="$o" -v l="$l" 'BEGIN{printf "%.2f", o / l}')
    ratios+=("$ratio")
    (( l > bl )) && bl=$l; (( o > bo )) && bo=$o
    printf "%-8s %5d %12d %12d %7s\n" "$case" "$r" "$l" "$o" "$ratio"
  done
  med=$(printf "%s\n" "${ratios[@]}" | sort -g | awk '{a[NR]=$1} END{print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}')
  printf "%-8s median ratio %s; fastest of each: LAMMPS %d, ours %d steps/s, ratio %s\n" "$case" "$med" "$bl" "$bo" \
    "$(awk -v o="$bo" -v l="$bl" 'BEGIN{printf "%.2f", o / l}')"
done
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
