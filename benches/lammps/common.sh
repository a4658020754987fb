# Shared by compare.sh and scaling.sh (sourced after each sets `here`, `root` and its own
# defaults): the settings both take, the two programs found and checked, the settle steps,
# the neighbour skin and a scratch directory removed on exit.
#   DT (0.005), SETTLE (time units before timing; the caller's default), WALLK (LAMMPS wall
#   spring, 2000), LMP (lmp), RATCHET (default: the release binary of CARGO_TARGET_DIR or
#   target/).
DT=${DT:-0.005}
WALLK=${WALLK:-2000}
LMP=${LMP:-lmp}
if [[ -z "${RATCHET:-}" ]]; then
  for c in "${CARGO_TARGET_DIR:-$root/target}/release/ratchet" "$root/target/release/ratchet"; do
    [[ -x "$c" ]] && { RATCHET=$c; break; }
  done
fi
[[ -x "${RATCHET:-}" ]] || { echo "no ratchet binary: cargo build --release, or set RATCHET" >&2; exit 1; }
command -v "$LMP" >/dev/null || { echo "no LAMMPS ($LMP): apt-get install lammps" >&2; exit 1; }

settle_steps=$(awk -v t="$SETTLE" -v dt="$DT" 'BEGIN{printf "%d", t/dt + 0.5}')
# The neighbour skin ours takes at this dt (run.skin: 0.1 + 15 dt, at most 0.3), for both.
SKIN=$(awk -v dt="$DT" 'BEGIN{s = 0.1 + 15 * dt; if (s > 0.3) s = 0.3; printf "%.6g", s}')
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
