#!/bin/bash
# Run a command only when this machine is in one of its slow spells (docs/PERFORMANCE.md,
# issue 6 item 6: the Zen 3 VM's speed drifts by about x2 with its host's load). Every 20 s
# the clock probe (`cargo run --release --example clock_probe -- 1`: one thread, one second)
# is read; when it reads under LIMIT G iterations/s the command runs under /usr/bin/time.
# Prints, per run, the probe before, the wall and user seconds, and the probe after.
#
#   LIMIT=1.6 RUNS=3 MINUTES=25 scripts/slow_spell.sh ratchet table1 --quiet --out /tmp/t1-slow
#
# Environment: LIMIT (default 1.6), RUNS (default 3) runs at most, MINUTES (default 25) of
# waiting at most, PROBE (default: the clock_probe example in the target directory).
set -euo pipefail
if [ $# -lt 1 ]; then
    echo "usage: $0 COMMAND [ARGS...]" >&2
    exit 2
fi
limit=${LIMIT:-1.6}
runs=${RUNS:-3}
target=${CARGO_TARGET_DIR:-$HOME/.cache/grain-ratchet/target}
probe=${PROBE:-$target/release/examples/clock_probe}
if [ ! -x "$probe" ]; then
    echo "no clock probe at $probe: build it with cargo build --release --example clock_probe, or set PROBE" >&2
    exit 2
fi
read_probe() { "$probe" 1 | tail -1 | awk '{print $4}' | tr -d ,; }
end=$(($(date +%s) + 60 * ${MINUTES:-25}))
done_runs=0
times=$(mktemp)
trap 'rm -f "$times"' EXIT
while [ "$(date +%s)" -lt "$end" ] && [ "$done_runs" -lt "$runs" ]; do
    p=$(read_probe)
    if awk -v p="$p" -v l="$limit" 'BEGIN { exit !(p < l) }'; then
        /usr/bin/time -o "$times" -f "%e %U" "$@" >/dev/null
        after=$(read_probe)
        read -r wall user <"$times"
        echo "probe $p  wall $wall s  user $user s  probe after $after"
        done_runs=$((done_runs + 1))
    else
        sleep 20
    fi
done
echo "$done_runs run(s) in slow spells"
