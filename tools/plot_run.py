#!/usr/bin/python3
"""Plots one or more isph run folders side by side.

Usage:
    tools/plot_run.py RUN [RUN ...] [--out DIR] [--column-width A] [--normalise-pressure H]

Each RUN is an output folder of `isph run` (diagnostics.csv, probes.csv, maybe forces.csv,
run.json). Draws into DIR (default: a `plots` folder beside the first run):

    probe_<name>.png     pressure history at each probe, all runs overlaid
    errors.png           E_den(t) (Eq. 21) and E_div(t) (Eq. 22), two panels
    front.png            surge front x(t); with --column-width A as Z = x/A against
                         T = t sqrt(2g/A), with the Martin & Moyce (1952) n^2 = 2 data
    kinetic_energy.png   kinetic energy per metre of width
    force_<name>.png     force history at each force gauge, when the runs have forces.csv

Runs are labelled by their PPE source term (and theta for mixed). A run that failed early
(shorter files, even a half-written last line) is drawn as far as it got and marked "failed".
Reference data are read from ../shared/reference beside the repository, or from the folder
in the environment variable ISPH_REFERENCE_DIR.

Needs only numpy and matplotlib (Debian's /usr/bin/python3).
"""

import argparse
import glob
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (the backend must be chosen first)
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
# The study report's CSV reader and colours, so a figure reads the same way in every plot.
from study_report import COLOURS, OTHER_COLOURS, read_csv  # noqa: E402


def reference_dir():
    """The reference data folder: $ISPH_REFERENCE_DIR, else <repo>/../shared/reference."""
    env = os.environ.get("ISPH_REFERENCE_DIR")
    if env:
        return env
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    return os.path.join(os.path.dirname(repo), "shared", "reference")


class Run:
    """One run folder: its tables, its configuration and a label for legends."""

    def __init__(self, folder):
        self.folder = folder.rstrip("/") or folder
        self.name = os.path.basename(os.path.abspath(self.folder))
        self.diagnostics = read_csv(os.path.join(folder, "diagnostics.csv"))
        self.probes = read_csv(os.path.join(folder, "probes.csv"))
        self.forces = read_csv(os.path.join(folder, "forces.csv"))
        self.info = {}
        try:
            with open(os.path.join(folder, "run.json"), encoding="utf-8") as f:
                self.info = json.load(f)
        except (OSError, ValueError):
            pass  # a run still going, or killed, has no run.json yet
        config = self.info.get("configuration", {})
        fluid = config.get("fluid", {})
        self.rest_density = float(fluid.get("rest_density", 1000.0))
        self.gravity = math.hypot(*fluid.get("gravity", [0.0, -9.81]))
        ppe = config.get("ppe", {})
        self.source_term = ppe.get("source_term")
        if self.source_term is None and self.name in COLOURS:
            self.source_term = self.name  # tools/quickstart.sh names folders by source term
        self.theta = ppe.get("theta")
        self.status = self.info.get("status", "unknown" if not self.info else "completed")
        self.label = self.base_label()
        if self.status == "failed":
            t = self.info.get("simulated_time")
            self.label += f" (failed at t = {t:.3g} s)" if t is not None else " (failed)"
        elif self.status == "unknown":
            self.label += " (no run.json)"

    def base_label(self):
        if self.source_term == "mixed" and self.theta is not None:
            return f"mixed, θ = {self.theta:g}"
        return self.source_term or self.name

    def colour(self, index):
        return COLOURS.get(self.source_term, OTHER_COLOURS[index % len(OTHER_COLOURS)])

    def has(self, table, column):
        t = getattr(self, table)
        return t is not None and column in t and len(t[column]) > 0


def disambiguate(runs):
    """Runs that would share a label (same source term) also get their folder name."""
    counts = {}
    for r in runs:
        counts[r.base_label()] = counts.get(r.base_label(), 0) + 1
    for r in runs:
        if counts[r.base_label()] > 1:
            r.label = r.label.replace(r.base_label(), f"{r.base_label()} [{r.name}]", 1)


def styles(runs):
    """Colour and line style per run; repeated source terms get dashed, dotted, ... lines."""
    seen = {}
    out = []
    dashes = ["-", "--", ":", "-."]
    for i, r in enumerate(runs):
        k = seen.get(r.source_term, 0)
        seen[r.source_term] = k + 1
        out.append({"color": r.colour(i) if k == 0 else OTHER_COLOURS[(i + k) % len(OTHER_COLOURS)],
                    "linestyle": dashes[k % len(dashes)]})
    return out


def safe_name(name):
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name) or "unnamed"


def finish(fig, ax_list, path):
    for ax in ax_list:
        ax.grid(True, alpha=0.3)
        handles, _ = ax.get_legend_handles_labels()
        if handles:
            ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)
    print(f"plot_run: wrote {path}")


def plot_probes(runs, style, out, normalise_h):
    names = []
    for r in runs:
        if r.probes:
            names += [n for n in r.probes if n != "time" and n not in names]
    for name in names:
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for r, s in zip(runs, style):
            if not r.has("probes", name):
                continue
            t, p = r.probes["time"], r.probes[name]
            if normalise_h:
                ax.plot(t * math.sqrt(r.gravity / normalise_h),
                        p / (r.rest_density * r.gravity * normalise_h),
                        lw=0.8, alpha=0.85, label=r.label, **s)
            else:
                ax.plot(t, p / 1000.0, lw=0.8, alpha=0.85, label=r.label, **s)
        if normalise_h:
            ax.set_xlabel(f"t (g/H)$^{{1/2}}$   (H = {normalise_h:g} m)")
            ax.set_ylabel("p / (ρ g H)")
        else:
            ax.set_xlabel("t (s)")
            ax.set_ylabel("pressure (kPa)")
        ax.set_title(f"Wall pressure at probe {name}")
        finish(fig, [ax], os.path.join(out, f"probe_{safe_name(name)}.png"))


def plot_forces(runs, style, out):
    names = []
    for r in runs:
        if r.forces:
            names += [n for n in r.forces if n != "time" and n not in names]
    for name in names:
        fig, ax = plt.subplots(figsize=(8, 4.5))
        for r, s in zip(runs, style):
            if r.has("forces", name):
                ax.plot(r.forces["time"], r.forces[name] / 1000.0, lw=0.8, label=r.label, **s)
        ax.set_xlabel("t (s)")
        ax.set_ylabel("force (kN per m width)")
        ax.set_title(f"Wall force at gauge {name}")
        finish(fig, [ax], os.path.join(out, f"force_{safe_name(name)}.png"))


def plot_errors(runs, style, out):
    fig, (ax_den, ax_div) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for r, s in zip(runs, style):
        d = r.diagnostics
        if r.has("diagnostics", "E_den"):
            ax_den.plot(d["time"], 100.0 * d["E_den"], lw=0.9, label=r.label, **s)
        if r.has("diagnostics", "E_div"):
            ax_div.plot(d["time"], d["E_div"], lw=0.9, label=r.label, **s)
    ax_den.set_ylabel("E_den (%)")
    ax_den.set_title("Density error, Eq. 21 (mean |ρ − ρ0|/ρ0 over inner fluid particles)")
    ax_div.set_ylabel("E_div (1/s)")
    ax_div.set_title("Divergence error, Eq. 22 (mean |∇·u| over inner fluid particles)")
    ax_div.set_xlabel("t (s)")
    finish(fig, [ax_den, ax_div], os.path.join(out, "errors.png"))


def martin_moyce_sets(folder):
    """The n^2 = 2 surge-front sets (Z = x/a against T = t sqrt(2g/a)): label -> (T, Z)."""
    sets = []
    for path in sorted(glob.glob(os.path.join(folder, "mm1952_front_n2sq2_a*_pysph.csv"))):
        m = re.search(r"_a(\d+)p(\d+)in_", os.path.basename(path))
        a = f"{m.group(1)}.{m.group(2)} in" if m else "?"
        marker = "o" if not sets else "^"
        sets.append((f"Martin & Moyce (1952), n² = 2, a = {a}", path, marker))
    ko = os.path.join(folder, "koshizuka_oka1996_front_exp_pysph.csv")
    if os.path.isfile(ko):
        sets.append(("Koshizuka & Oka (1996), experiment", ko, "s"))
    out = []
    for label, path, marker in sets:
        data = read_csv(path)
        if data and len(data) >= 2:
            t_col, z_col = list(data)[:2]
            out.append((label, data[t_col], data[z_col], marker))
    return out


def plot_front(runs, style, out, column_width):
    fig, ax = plt.subplots(figsize=(8, 5))
    t_max, z_max = 0.0, 0.0
    for r, s in zip(runs, style):
        if not r.has("diagnostics", "front_x"):
            continue
        t, x = r.diagnostics["time"], r.diagnostics["front_x"]
        if column_width:
            t, x = t * math.sqrt(2.0 * r.gravity / column_width), x / column_width
        ax.plot(t, x, lw=1.2, label=r.label, **s)
        t_max, z_max = max(t_max, float(t[-1])), max(z_max, float(np.max(x)))
    if column_width:
        folder = os.path.join(reference_dir(), "martin_moyce_1952")
        sets = martin_moyce_sets(folder)
        if not sets:
            print(f"plot_run: no Martin & Moyce data in {folder} (set ISPH_REFERENCE_DIR)",
                  file=sys.stderr)
        for label, t_ref, z_ref, marker in sets:
            ax.plot(t_ref, z_ref, marker, color="black", mfc="none", ms=6, ls="none", label=label)
            # The data run far beyond any tank (Z = 14): show them only where the runs are.
            inside = t_ref <= 1.05 * t_max
            if np.any(inside):
                z_max = max(z_max, float(np.max(z_ref[inside])))
        if t_max > 0:
            ax.set_xlim(0.0, 1.05 * t_max)
            ax.set_ylim(0.8, 1.08 * z_max)
        ax.set_xlabel(f"T = t (2g/a)$^{{1/2}}$   (a = {column_width:g} m)")
        ax.set_ylabel("Z = x_front / a")
        ax.set_title("Surge front against Martin & Moyce (1952)")
    else:
        ax.set_xlabel("t (s)")
        ax.set_ylabel("front x (m)")
        ax.set_title("Surge front (largest x of the fluid)")
    finish(fig, [ax], os.path.join(out, "front.png"))


def plot_kinetic_energy(runs, style, out):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for r, s in zip(runs, style):
        if r.has("diagnostics", "kinetic_energy"):
            ax.plot(r.diagnostics["time"], r.diagnostics["kinetic_energy"], lw=1.0,
                    label=r.label, **s)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("kinetic energy (J per m width)")
    ax.set_title("Kinetic energy of the fluid")
    finish(fig, [ax], os.path.join(out, "kinetic_energy.png"))


def summary(r):
    d = r.diagnostics
    if not r.has("diagnostics", "time"):
        return f"{r.label}: no diagnostics rows"
    text = f"{r.label}: {len(d['time'])} steps to t = {d['time'][-1]:.4g} s"
    if r.has("diagnostics", "E_den") and r.has("diagnostics", "E_div"):
        text += (f", mean E_den = {100 * np.mean(d['E_den']):.3g} %, "
                 f"mean E_div = {np.mean(d['E_div']):.3g} 1/s")
    if r.probes:
        for name in r.probes:
            if name != "time" and len(r.probes[name]):
                text += f", max p[{name}] = {np.max(r.probes[name]) / 1000:.3g} kPa"
    return text


def main(argv=None):
    parser = argparse.ArgumentParser(
        description="Plot isph run folders (probe pressures, E_den/E_div, surge front, "
        "kinetic energy, wall forces).")
    parser.add_argument("runs", nargs="+", help="run output folders")
    parser.add_argument("--out", help="folder for the PNGs (default: plots/ beside the first run)")
    parser.add_argument("--column-width", type=float, metavar="A",
                        help="initial column width a (m): plot the front as Z = x/a against "
                        "T = t sqrt(2g/a) with the Martin & Moyce n^2 = 2 data")
    parser.add_argument("--normalise-pressure", type=float, metavar="H",
                        help="plot probe pressure as p/(rho g H) against t sqrt(g/H)")
    args = parser.parse_args(argv)
    for value, flag in ((args.column_width, "--column-width"),
                        (args.normalise_pressure, "--normalise-pressure")):
        if value is not None and not value > 0:
            parser.error(f"{flag} must be positive")

    runs = []
    for folder in args.runs:
        if not os.path.isdir(folder):
            print(f"plot_run: {folder} is not a folder, skipped", file=sys.stderr)
            continue
        run = Run(folder)
        if run.diagnostics is None:
            print(f"plot_run: {folder} has no diagnostics.csv, skipped", file=sys.stderr)
            continue
        runs.append(run)
    if not runs:
        print("plot_run: nothing to plot", file=sys.stderr)
        return 1
    disambiguate(runs)
    style = styles(runs)

    out = args.out or os.path.join(os.path.dirname(os.path.abspath(runs[0].folder)), "plots")
    os.makedirs(out, exist_ok=True)
    plot_probes(runs, style, out, args.normalise_pressure)
    plot_forces(runs, style, out)
    plot_errors(runs, style, out)
    plot_front(runs, style, out, args.column_width)
    plot_kinetic_energy(runs, style, out)
    for r in runs:
        print("plot_run: " + summary(r))
    return 0


if __name__ == "__main__":
    sys.exit(main())
