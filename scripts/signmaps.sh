#!/usr/bin/env bash
# Issue 5's reproduction study, part 1: a sign map of the monomer, dimer and trimer drift over
# amplitude × frequency for every reading of the model (docs/REPRODUCTION.md).
# Usage: scripts/signmaps.sh [OUT_DIR] [extra ratchet signmap options]
# About 2.5 minutes per reading on 2 cores (five readings in 13 minutes, idle) with the defaults (6 × 7 cells × 3 species × 2 seeds
# × 1000 time units).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/reproduction}
shift || true
cargo build --release --quiet
bin=${CARGO_TARGET_DIR:-target}/release/ratchet
for r in $("$bin" signmap --list | awk '{print $1}'); do
  echo "== reading $r"
  "$bin" signmap --reading "$r" --out "$out/signmap-$r" --quiet "$@"
done
