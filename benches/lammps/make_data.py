#!/usr/bin/env python3
"""Write the LAMMPS data files of the side-by-side benchmark (deterministic, no input).

mono.data: 200 monomers (diameter r_g = 0.4, mass 1) on a 40 x 5 grid of spacing 0.5 above
the flat base, x jittered by up to 0.05; dimer.data: 100 dimers (two such spheres 0.4 apart,
one molecule each) on a 20 x 5 grid of spacing 1.0, at pseudo-random angles. Box: x in
[0, 20) periodic, y in [-5, 60] (fixed), z thin (2d). Both settle before they are timed.
"""
import math

W, YLO, YHI = 20.0, -5.0, 60.0


def lcg(seed):
    s = seed
    while True:
        s = (1103515245 * s + 12345) % 2**31
        yield s / 2**31


def header(f, natoms, title):
    f.write(f"LAMMPS data file: {title}\n\n{natoms} atoms\n1 atom types\n\n")
    f.write(f"0.0 {W} xlo xhi\n{YLO} {YHI} ylo yhi\n-0.5 0.5 zlo zhi\n\n")


def mono(path):
    r = lcg(1)
    with open(path, "w") as f:
        header(f, 200, "200 monomers (grain-ratchet benches/lammps)")
        f.write("Atoms # sphere: id type diameter density x y z\n\n")
        k = 0
        for row in range(5):
            for col in range(40):
                k += 1
                x = 0.25 + 0.5 * col + 0.1 * (next(r) - 0.5)
                y = 1.0 + 0.5 * row
                f.write(f"{k} 1 0.4 1.0 {x:.6f} {y:.6f} 0.0\n")


def dimer(path):
    r = lcg(2)
    with open(path, "w") as f:
        header(f, 200, "100 dimers (grain-ratchet benches/lammps)")
        f.write("Atoms # sphere: id type diameter density x y z\n\n")
        mols = []
        k = 0
        m = 0
        for row in range(5):
            for col in range(20):
                m += 1
                cx, cy = 0.5 + 1.0 * col, 1.0 + 1.0 * row
                th = math.pi * next(r)
                for a in (-0.2, 0.2):
                    k += 1
                    f.write(f"{k} 1 0.4 1.0 {cx + a * math.cos(th):.6f} {cy + a * math.sin(th):.6f} 0.0\n")
                    mols.append((k, m))
        f.write("\nMolecules\n\n")
        for k, m in mols:
            f.write(f"{k} {m}\n")


if __name__ == "__main__":
    mono("mono.data")
    dimer("dimer.data")
