#!/usr/bin/python3
"""P1 of the Colagrossi case phase by phase: the mean over each quarter of t* = t (g/H)^0.5
from 2.25 to 7, for Buchner's experiment (Trixi digitisation), the delta-SPH runs of Marrone
et al. (2011) at H/dx = 40 and 320, and every run folder given.

    /usr/bin/python3 tools/impact_phases.py RUN_DIR [RUN_DIR ...]

Each RUN_DIR is an `isph run` folder of cases/dambreak_colagrossi2003.toml (H = 1 m); its
probes.csv is read as is (P1 in Pa, no filtering) and every curve is interpolated linearly on a
grid of dt* = 0.005. tools/impact_score.py gives the RMS over the case's windows; this table
shows where in time a run is off.
"""
import os
import sys

import numpy as np

REF = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared",
                   "reference", "buchner_2002_colagrossi_dambreak")
G, H, RHO = 9.81, 1.0, 1000.0


def main(runs):
    b = np.loadtxt(os.path.join(REF, "buchner2002_P1_exp_trixi.csv"), delimiter=",", skiprows=1)
    m = np.loadtxt(os.path.join(REF, "marrone2011_deltaSPH_P1_trixi.csv"), delimiter=",",
                   skiprows=1)
    curves = {"Buchner": (b[:, 0], b[:, 1]), "dSPH 40": (m[:, 0], m[:, 2]),
              "dSPH 320": (m[:, 0], m[:, 3])}
    for d in runs:
        p = np.genfromtxt(os.path.join(d, "probes.csv"), delimiter=",", names=True)
        curves[os.path.basename(os.path.normpath(d))] = (p["time"] * np.sqrt(G / H),
                                                         p["P1"] / (RHO * G * H))
    print("| t* | " + " | ".join(curves) + " |")
    print("|---" * (len(curves) + 1) + "|")
    edges = np.arange(2.25, 7.001, 0.25)
    for a, c in zip(edges[:-1], edges[1:]):
        grid = np.arange(a, c, 0.005)
        cells = [f"{np.interp(grid, *curves[k]).mean():.3f}" for k in curves]
        print(f"| {a:.2f}-{c:.2f} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1:])
