#!/usr/bin/python3
"""Log-log plot of the verification errors against the particle spacing.

Usage:
    tools/plot_verification.py CSV [CSV ...] --out FILE.png [--time T] [--title TEXT]

Each CSV is written by bench/verification_rates (--csv): one row per run and sample time
(problem, source_term, spacing, time, error, energy_error, ...). Draws, for each source term,
the error at the sample time closest to T (default: the last one) against dx, with the
observed order of the finest pair in the legend and dashed first- and second-order slopes.

Needs only numpy and matplotlib (Debian's /usr/bin/python3).
"""

import argparse
import csv
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)

TERM_COLOURS = {"density": "tab:blue", "divergence": "tab:orange", "mixed": "tab:green"}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--out", required=True)
    ap.add_argument("--time", type=float, default=None)
    ap.add_argument("--title", default="")
    ap.add_argument("--column", default="error", choices=["error", "energy_error", "minor_error", "pressure_error"])
    a = ap.parse_args()
    rows = []
    for f in a.csv:
        with open(f) as fh:
            rows += list(csv.DictReader(fh))
    fig, ax = plt.subplots(figsize=(5.5, 4.2))
    all_dx, anchor = [], None
    for term in ["density", "divergence", "mixed"]:
        mine = [r for r in rows if r["source_term"] == term]
        if not mine:
            continue
        times = sorted({float(r["time"]) for r in mine})
        want = times[-1] if a.time is None else min(times, key=lambda t: abs(t - a.time))
        # Each run measured at the first step at or after the wanted time: its nearest sample.
        pts = {}
        for r in mine:
            dx, t = float(r["spacing"]), float(r["time"])
            if dx not in pts or abs(t - want) < abs(pts[dx][0] - want):
                pts[dx] = (t, float(r[a.column]))
        pts = {d: e for d, (t, e) in pts.items()}
        dx = sorted(pts, reverse=True)
        err = [pts[d] for d in dx]
        all_dx += dx
        anchor = max(anchor or 0.0, err[0])
        label = term
        if len(dx) >= 2:
            order = math.log(err[-2] / err[-1]) / math.log(dx[-2] / dx[-1])
            label += f" (order {order:.2f})"
        ax.loglog(dx, err, "o-", color=TERM_COLOURS[term], label=label)
    if all_dx:
        lo, hi = min(all_dx), max(all_dx)
        ref = 1.5 * anchor
        for order, style in [(1, "k--"), (2, "k:")]:
            ax.loglog([hi, lo], [ref, ref * (lo / hi) ** order], style, lw=0.8,
                      label=f"slope {order}")
    ax.set_xlabel("dx (m)")
    ax.set_ylabel(a.column.replace("_", " "))
    ax.set_title(a.title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.out, dpi=120)


if __name__ == "__main__":
    main()
