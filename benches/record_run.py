#!/usr/bin/env python3
"""Cost of recording on the whole run: `ratchet run` of a scene (default: the default scene,
table1-1-monomers, its 2·10⁵ steps) without and with `--rrd`, back to back, their order
alternating from round to round; wall time of the whole process (start-up, the run, closing
the recording, writing events.csv, blocks.csv and summary.json).

    cargo build --release
    python3 benches/record_run.py [ROUNDS] [--scene S] [--steps N] [--bin PATH]

Prints fastest, median and the median of the per-round ratios (recorded / plain in the same
round: robust to the machine's speed drifting between rounds).
"""
import argparse, os, statistics, subprocess, sys, tempfile, time

p = argparse.ArgumentParser()
p.add_argument("rounds", nargs="?", type=int, default=20)
p.add_argument("--scene", default="table1-1-monomers")
p.add_argument("--steps", type=int, default=None)
target = os.environ.get("CARGO_TARGET_DIR", os.path.join(os.path.dirname(__file__), "..", "target"))
p.add_argument("--bin", default=os.path.join(target, "release", "ratchet"))
a = p.parse_args()
if not os.path.exists(a.bin):
    sys.exit(f"no binary at {a.bin}: cargo build --release first, or give --bin")
out = tempfile.mkdtemp(prefix="record-run-")
base = [a.bin, "run", "--scene", a.scene, "--quiet", "--out", out] + (["--steps", str(a.steps)] if a.steps else [])
times = {"plain": [], "rrd": []}
for r in range(a.rounds):
    for mode in (("plain", "rrd") if r % 2 == 0 else ("rrd", "plain")):
        cmd = base + (["--rrd", os.path.join(out, "run.rrd")] if mode == "rrd" else [])
        t = time.perf_counter()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        times[mode].append(time.perf_counter() - t)
p_, q = times["plain"], times["rrd"]
ratios = sorted(y / x for x, y in zip(p_, q))
pct = lambda v: f"{100 * (v - 1):+.1f}%"
print(f"{a.scene}, {a.rounds} rounds: plain fastest {min(p_):.3f} s, median {statistics.median(p_):.3f} s; "
      f"recorded fastest {min(q):.3f} s, median {statistics.median(q):.3f} s")
print(f"recording adds: fastest {pct(min(q) / min(p_))}, median {pct(statistics.median(q) / statistics.median(p_))}, "
      f"per-round median {pct(statistics.median(ratios))} (quartiles {pct(ratios[len(ratios) // 4])}, {pct(ratios[3 * len(ratios) // 4])})")
