#!/usr/bin/env python3
"""Search the sign maps of every reading for drive frequencies where the paper's Table I
claims hold: at A_d = 0.75 monomers right, dimers left, trimers ~0; at A_d = 1.5 all right.
Both tooth orientations are checked: reversing the teeth flips every sign (by symmetry), so
the reversed orientation's map is the sign-flipped map.

Usage: scripts/claims.py OUT_DIR   (the directory of scripts/signmaps.sh, or a directory of
READING.csv files such as docs/data/signmaps)
"""
import csv, glob, os, sys


def maps(out):
    """(reading, path) of every sign map under out."""
    found = [(os.path.basename(os.path.dirname(p))[len("signmap-"):], p) for p in sorted(glob.glob(os.path.join(out, "signmap-*", "signmap.csv")))]
    return found or [(os.path.basename(p)[:-4], p) for p in sorted(glob.glob(os.path.join(out, "*.csv")))]


out = sys.argv[1] if len(sys.argv) > 1 else "out/reproduction"
want = {0.75: {1: 1, 2: -1, 3: 0}, 1.5: {1: 1, 2: 1, 3: 1}}
print("reading, orientation, omega: claims met of 6 (A=0.75: mono+, di-, tri0; A=1.5: all+)")
best = []
for reading, path in maps(out):
    rows = list(csv.DictReader(open(path)))
    cell = {(int(r["n"]), float(r["amplitude"]), float(r["omega"])): (int(r["sign"]), float(r["v_cm_s"]), float(r["se_cm_s"])) for r in rows}
    omegas = sorted({k[2] for k in cell})
    for orient, flip in (("as printed", 1), ("reversed", -1)):
        for w in omegas:
            met, detail = 0, []
            for a, species in want.items():
                for n, s in species.items():
                    c = cell.get((n, a, w))
                    if c is None:
                        continue
                    got = flip * c[0]
                    met += got == s
                    detail.append(f"{'mdt'[n-1]}{a}:{'+-0'[[1,-1,0].index(got)]}")
            best.append((met, reading, orient, w, " ".join(detail)))
best.sort(key=lambda b: -b[0])
for met, reading, orient, w, detail in best[:25]:
    print(f"{met}/6  {reading:<18} {orient:<10} ω={w:<6} {detail}")

# Markdown tables for docs/REPRODUCTION.md: every reading at the paper's own drive (69 Hz,
# ω = 2.813, teeth as printed), and each reading's best frequency and orientation.
def fmt(c, flip=1):
    s = "+−0"[[1, -1, 0].index(flip * c[0])]
    return f"{s} {flip * c[1]:+.2f}±{c[2]:.2f}"

print("\n| reading | mono 0.75 | di 0.75 | tri 0.75 | mono 1.5 | di 1.5 | tri 1.5 | claims met | best (ω, teeth): claims met |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for reading, path in maps(out):
    rows = list(csv.DictReader(open(path)))
    cell = {(int(r["n"]), float(r["amplitude"]), float(r["omega"])): (int(r["sign"]), float(r["v_cm_s"]), float(r["se_cm_s"])) for r in rows}
    w = 2.813
    cells = [cell.get((n, a, w)) for a in (0.75, 1.5) for n in (1, 2, 3)]
    if None in cells:
        continue
    met = sum(c[0] == s for c, s in zip(cells, [1, -1, 0, 1, 1, 1]))
    mine = [b for b in best if b[1] == reading]
    top = max(b[0] for b in mine)
    where = ", ".join(f"ω={b[3]} {'rev' if b[2] == 'reversed' else 'printed'}" for b in mine if b[0] == top)
    print(f"| {reading} | " + " | ".join(fmt(c) for c in cells) + f" | {met}/6 | {top}/6 at {where} |")
