#!/usr/bin/python3
"""Crest height and speed of a solitary wave from a run's gauges.csv (bench/solitary_flat.sh).

For each gauge: the still-water reading is the last gauge's first reading (the wave has not
reached it; it carries the gauge's lattice bias, about -0.05 dx); the crest height (above still
water) is the vertex of a least-squares parabola through the readings above 90 % of the
gauge's peak (the highest reading where that vertex falls outside them), and the wave's time at the gauge the centroid in time of the reading above half
the peak (a crest that flattens or sharpens moves its vertex, not that centroid). The speed
is the least-squares slope of gauge position against that time over all gauges, and also
between neighbouring gauges. A gauge the wave has not passed by the end is left out.

usage: solitary_flat.py RUN_DIR H C [--x-scale S]   (H in m, C the solution's speed in m/s;
gauge names are x<position in m / S>)
"""
import csv
import sys

import numpy as np


def crests(run, height):
    rows = list(csv.DictReader(open(run + "/gauges.csv")))
    t = np.array([float(r["time"]) for r in rows])
    names = [k for k in rows[0] if k != "time"]
    still = float(rows[0][names[-1]])
    out = []
    for k in names:
        y = np.array([float(r[k]) for r in rows]) - still
        i = int(np.argmax(y))
        if y[i] < 0.5 * height or y[-1] > 0.5 * y[i]:
            continue  # the wave has not passed this gauge
        sel = np.nonzero(y > 0.9 * y[i])[0]
        sel = sel[(sel >= i - 200) & (sel <= i + 200)]
        a, b, c = np.polyfit(t[sel] - t[i], y[sel], 2)
        vertex = -b / (2 * a) if a < 0 else np.inf
        # A crest that is not one smooth hump there (a flat or double top) gives no vertex
        # inside the readings: take the highest reading instead.
        top = c - b * b / (4 * a) if t[sel[0]] <= t[i] + vertex <= t[sel[-1]] else y[i]
        lo, hi = i, i  # the passage: the readings around the peak above half of it
        while lo > 0 and y[lo - 1] > 0.5 * y[i]:
            lo -= 1
        while hi + 1 < len(y) and y[hi + 1] > 0.5 * y[i]:
            hi += 1
        w = y[lo:hi + 1] - 0.5 * y[i]
        out.append((k, float(np.sum(w * t[lo:hi + 1]) / np.sum(w)), top))
    return out


def main():
    args = sys.argv[1:]
    scale = 1.0
    if "--x-scale" in args:
        j = args.index("--x-scale")
        scale = float(args[j + 1])
        del args[j:j + 2]
    run, height, speed = args[0], float(args[1]), float(args[2])
    got = crests(run, height)
    x = np.array([float(k[1:]) * scale for k, _, _ in got])
    tc = np.array([tt for _, tt, _ in got])
    hc = np.array([h for _, _, h in got])
    fit = np.polyfit(tc, x, 1)[0] if len(got) > 1 else float("nan")
    seg = np.diff(x) / np.diff(tc) / speed
    print(f"{run}: gauges at x = {', '.join(f'{v:g}' for v in x)} m")
    print("  crest / H:         " + " ".join(f"{h / height:.3f}" for h in hc))
    print("  speed / c between: " + " ".join(f"{s:.4f}" for s in seg))
    print(f"  speed / c (fit over {x[-1] - x[0]:g} m): {fit / speed:.4f}   "
          f"height / H from {hc.min() / height:.3f} to {hc.max() / height:.3f}")


if __name__ == "__main__":
    main()
