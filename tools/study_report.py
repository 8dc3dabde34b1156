#!/usr/bin/python3
"""Report of an `isph study` folder (or of one `isph run` folder).

    /usr/bin/python3 tools/study_report.py DIR

Writes DIR/report.html (self-contained: the PNGs are embedded as base64), the PNGs in
DIR/plots/, and DIR/summary.md (the summary table). Called by `isph study` after the runs and
by `isph plot DIR`; it only reads the run outputs, so it can be rerun at any time.

Inputs: DIR/study.json (written by `isph study`: variants and the resolved case
configuration) or DIR/run.json (a single run). Per variant: diagnostics.csv, probes.csv,
forces.csv, gauges.csv, exact_errors.csv, run.json, particles.pvd and particles_NNNNNN.vtu.

Units: the case's [report] scales multiply the simulated values (time_scale, pressure_scale,
force_scale, elevation_scale) so they are shown in the paper's units; [[reference]] curves are
multiplied by their own time_scale and value_scale. Error against a reference: the simulated
curve is interpolated linearly onto the reference's times inside the RMS window
([report] rms_window in report time units, else the overlap of the reference's and the run's
time ranges); peak value and peak time errors are simulated minus reference, both peaks taken
inside that window.

Resolution sweep (`isph study --spacing`, variants recorded with a base and a spacing): for
each base variant and each error measure, the error at each spacing and the observed order
p = log(e1/e2)/log(dx1/dx2) between consecutive spacings (coarse to fine), in the summary,
in DIR/resolution.csv and in plots/resolution.png. The measures: the RMS error against each
reference (as in the reference table) and each column of exact_errors.csv at the run's last
row (its end); a run that did not complete is left out.
"""
import base64
import csv
import html
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import impact_score  # noqa: E402

# ---------------------------------------------------------------------------------------------
# Reading


def read_csv(path):
    """Columns of a CSV file with a header row, as float arrays in the file's order; None when
    absent or empty. Rows that do not parse (the last line of a run still being written, or of
    one killed while writing) are skipped. tools/plot_run.py reads with this too."""
    if not os.path.isfile(path):
        return None
    with open(path, newline="", encoding="utf-8", errors="replace") as f:
        rows = list(csv.reader(f))
    if len(rows) < 1:
        return None
    header = [h.strip() for h in rows[0]]
    data = []
    for r in rows[1:]:
        if len(r) != len(header):
            continue
        try:
            data.append([float(x) for x in r])
        except ValueError:
            continue
    arr = np.array(data, dtype=float).reshape(-1, len(header))
    return {h: arr[:, i] for i, h in enumerate(header)}


VTK_TYPES = {"Float64": "<f8", "Float32": "<f4", "UInt8": "u1", "Int64": "<i8", "Int32": "<i4",
             "UInt64": "<u8"}


def read_vtu(path):
    """Arrays of a VTK XML unstructured grid written by isph (appended raw, UInt64 headers)."""
    with open(path, "rb") as f:
        raw = f.read()
    marker = raw.find(b"<AppendedData")
    start = raw.find(b"_", marker) + 1
    head = raw[:marker].decode("ascii", "replace")
    out = {}
    for m in re.finditer(r"<DataArray([^>]*)/?>", head):
        attrs = dict(re.findall(r'(\w+)="([^"]*)"', m.group(1)))
        off = start + int(attrs["offset"])
        size = int(np.frombuffer(raw, dtype="<u8", count=1, offset=off)[0])
        dtype = np.dtype(VTK_TYPES[attrs["type"]])
        a = np.frombuffer(raw, dtype=dtype, count=size // dtype.itemsize, offset=off + 8)
        nc = int(attrs.get("NumberOfComponents", "1"))
        out[attrs["Name"]] = a.reshape(-1, nc) if nc > 1 else a
    return out


def read_pvd(path):
    """(time, file) of every snapshot of a particles.pvd."""
    if not os.path.isfile(path):
        return []
    text = open(path).read()
    items = re.findall(r'<DataSet\s+timestep="([^"]+)"\s+file="([^"]+)"', text)
    return [(float(t), os.path.join(os.path.dirname(path), f)) for t, f in items]


def load_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


class Variant:
    def __init__(self, name, path, theta=None, source_term=None, status=None, base=None,
                 spacing=None):
        self.name = name
        self.path = path
        self.run = load_json(os.path.join(path, "run.json")) or {}
        self.status = self.run.get("status") or status or "no run.json"
        self.error = self.run.get("error", "")
        # In a resolution sweep: the variant this is one resolution of, at the spacing its
        # run used (the study's record when there is no run.json).
        self.base = base
        self.spacing = self.run.get("configuration", {}).get("particles", {}).get("spacing",
                                                                                 spacing)
        self.exact = read_csv(os.path.join(path, "exact_errors.csv"))
        cfg = self.run.get("configuration", {}).get("ppe", {})
        self.source_term = source_term or cfg.get("source_term", name)
        self.theta = theta if theta is not None else self.run.get("ppe_density_weight", cfg.get("theta"))
        self.diag = read_csv(os.path.join(path, "diagnostics.csv"))
        self.series = {}  # name -> (kind, t, values) in SI units
        for kind, fname in (("pressure", "probes.csv"), ("force", "forces.csv"),
                            ("elevation", "gauges.csv")):
            d = read_csv(os.path.join(path, fname))
            if d is None:
                continue
            for col in list(d)[1:]:
                self.series[col] = (kind, d["time"], d[col])
        self.snapshots = read_pvd(os.path.join(path, "particles.pvd"))

    def nearest_snapshot(self, t):
        if not self.snapshots:
            return None
        return min(self.snapshots, key=lambda s: abs(s[0] - t))


def load_study(d):
    study = load_json(os.path.join(d, "study.json"))
    if study is not None:
        config = study.get("configuration", {})
        variants = [Variant(v["name"], os.path.join(d, v.get("dir", v["name"])), v.get("theta"),
                            v.get("source_term"), v.get("status"), v.get("base"),
                            v.get("spacing")) for v in study["variants"]]
        title = study.get("case_name", config.get("name", "study"))
        return title, config, variants, study.get("case_file", "")
    run = load_json(os.path.join(d, "run.json"))
    if run is None:
        sys.exit(f"study_report: {d}: neither study.json nor run.json")
    config = run.get("configuration", {})
    name = config.get("ppe", {}).get("source_term", "run")
    return config.get("name", "run"), config, [Variant(name, d)], run.get("case_file", "")


def load_reference(ref):
    """(t, value) in report units, sorted by time, or an error string. The file is the one the
    case reader found (resolved_file in run.json, see io/case_reader.cpp)."""
    path = ref.get("resolved_file") or ""
    if not os.path.isfile(path):
        return f"file not found: {ref.get('file')}"
    d = read_csv(path)
    if d is None:
        return f"unreadable: {path}"
    cols = list(d)

    def column(c):
        c = str(c)
        if c in d:
            return d[c]
        if c.isdigit() and int(c) < len(cols):
            return d[cols[int(c)]]
        raise KeyError(f"column '{c}' not in {path} (columns: {', '.join(cols)})")

    try:
        t = column(ref["time_column"]) * float(ref.get("time_scale", 1.0))
        v = column(ref["value_column"]) * float(ref.get("value_scale", 1.0))
    except KeyError as e:
        return str(e)
    order = np.argsort(t, kind="stable")
    return t[order], v[order]


# ---------------------------------------------------------------------------------------------
# Units and helpers


class Units:
    def __init__(self, report):
        self.time = float(report.get("time_scale", 1.0))
        self.time_label = report.get("time_label", "t (s)")
        self.scale = {"pressure": float(report.get("pressure_scale", 1.0)),
                      "force": float(report.get("force_scale", 1.0)),
                      "elevation": float(report.get("elevation_scale", 1.0))}
        self.label = {"pressure": report.get("pressure_label", "p (Pa)"),
                      "force": report.get("force_label", "F (N/m)"),
                      "elevation": report.get("elevation_label", "eta (m)")}


# One colour per source term, and a cycle for the other variants (tools/plot_run.py too).
COLOURS = {"density": "tab:red", "divergence": "tab:blue", "mixed": "tab:green"}
OTHER_COLOURS = ["tab:olive", "tab:purple", "tab:brown", "tab:pink", "tab:cyan", "tab:orange",
                 "tab:gray"]


def colour_of(v, i):
    return COLOURS.get(v.name, OTHER_COLOURS[i % len(OTHER_COLOURS)])


def peak(t, v, window=None):
    if t is None or len(t) == 0:
        return math.nan, math.nan
    m = np.isfinite(v)
    if window is not None:
        m &= (t >= window[0]) & (t <= window[1])
    if not m.any():
        return math.nan, math.nan
    i = np.argmax(np.where(m, v, -np.inf))
    return float(v[i]), float(t[i])


def compare(ts, vs, tr, vr, window):
    """RMS error, peak error, peak time error of (ts, vs) against (tr, vr) in the window."""
    # The stated window, cut to where both curves have data.
    lo, hi = max(ts.min(), tr.min()), min(ts.max(), tr.max())
    if window is not None:
        lo, hi = max(lo, window[0]), min(hi, window[1])
    window = (lo, hi)
    m = (tr >= lo) & (tr <= hi)
    if m.sum() < 2:
        return None
    sim = np.interp(tr[m], ts, vs)
    rms = float(np.sqrt(np.mean((sim - vr[m]) ** 2)))
    ps, pts = peak(ts, vs, window)
    pr, ptr = peak(tr, vr, window)
    return {"window": window, "rms": rms, "peak_sim": ps, "peak_ref": pr, "peak_err": ps - pr,
            "peak_time_err": pts - ptr, "n": int(m.sum())}


def fmt(x, digits=4):
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    if isinstance(x, (int, np.integer)):
        return str(x)
    return f"{x:.{digits}g}"


# ---------------------------------------------------------------------------------------------
# Plots


class Report:
    def __init__(self, d):
        self.dir = d
        self.plot_dir = os.path.join(d, "plots")
        os.makedirs(self.plot_dir, exist_ok=True)
        self.figures = []  # (title, png path, caption)

    def save(self, fig, name, title, caption=""):
        path = os.path.join(self.plot_dir, name + ".png")
        try:
            fig.tight_layout()
        except Exception:  # colour bars can defeat tight_layout; bbox_inches still trims
            pass
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)
        self.figures.append((title, path, caption))


def plot_series(rep, variants, units, refs, kind, names):
    if not names:
        return
    n = len(names)
    ncol = 1 if n <= 3 else 2
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(7.5 * ncol, 3.2 * nrow), squeeze=False)
    for k, name in enumerate(names):
        ax = axes[k // ncol][k % ncol]
        for i, v in enumerate(variants):
            if name not in v.series:
                continue
            _, t, val = v.series[name]
            ax.plot(t * units.time, val * units.scale[kind], lw=0.9, color=colour_of(v, i),
                    label=v.name)
        for j, (r, data) in enumerate(refs.get(name, [])):
            if isinstance(data, str):
                continue
            if j == 0:
                ax.plot(data[0], data[1], "ko", ms=2.5, label=r["name"])
            else:
                ax.plot(data[0], data[1], ls=":", lw=1.0, color=f"C{(j + 5) % 10}",
                        label=r["name"])
        ax.set_title(name)
        ax.set_xlabel(units.time_label)
        ax.set_ylabel(units.label[kind])
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    for k in range(n, nrow * ncol):
        axes[k // ncol][k % ncol].axis("off")
    title = {"pressure": "Wall pressure at the probes", "force": "Wall force",
             "elevation": "Surface height at the wave gauges"}[kind]
    rep.save(fig, f"{kind}_histories", title,
             "All variants overlaid with the case's reference data (markers: first reference, "
             "dotted: the others).")


def plot_errors(rep, variants, units):
    fig, axes = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for i, v in enumerate(variants):
        if v.diag is None or len(v.diag["time"]) == 0:
            continue
        t = v.diag["time"] * units.time
        axes[0].plot(t, v.diag["E_den"], lw=0.9, color=colour_of(v, i), label=v.name)
        axes[1].plot(t, v.diag["E_div"], lw=0.9, color=colour_of(v, i), label=v.name)
    axes[0].set_ylabel("E_den (Eq. 21)")
    axes[1].set_ylabel("E_div (Eq. 22), 1/s")
    axes[1].set_xlabel(units.time_label)
    for ax in axes:
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
            ax.set_yscale("log")
    rep.save(fig, "errors", "Density and divergence errors",
             "Mean over the inner fluid particles, every step (the paper's Figs. 11-13).")


def particle_axes_layout(bounds, count):
    (x0, x1), (y0, y1) = bounds
    aspect = (x1 - x0) / max(y1 - y0, 1e-9)
    if aspect > 3.0:
        ncol = 1
    else:
        ncol = min(count, 3)
    nrow = math.ceil(count / ncol)
    width = 14.0 if ncol == 1 else 5.2 * ncol
    panel_h = max(1.4, width / ncol / aspect) + 0.6
    return nrow, ncol, width, panel_h * nrow


def draw_particles(ax, snap, field, label, bounds, dx, cmap="viridis", vmin=None, vmax=None,
                   title=""):
    pts = snap["Points"]
    kind = snap["kind"]
    active = snap.get("active", np.ones_like(kind))
    fluid = (kind == 0) & (active == 1)
    solid = kind != 0
    (x0, x1), (y0, y1) = bounds
    # Marker area so a particle covers about one lattice cell.
    bbox = ax.get_window_extent().transformed(ax.figure.dpi_scale_trans.inverted())
    cell_pt = bbox.width * 72.0 / max((x1 - x0) / dx, 1.0)
    s = max(0.05, (0.9 * cell_pt) ** 2)
    ax.scatter(pts[solid, 0], pts[solid, 1], s=s, c="0.6", marker="s", linewidths=0)
    sc = ax.scatter(pts[fluid, 0], pts[fluid, 1], s=s, c=field[fluid], cmap=cmap, vmin=vmin,
                    vmax=vmax, linewidths=0)
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_title(title, fontsize=8)
    ax.tick_params(labelsize=7)
    cb = plt.colorbar(sc, ax=ax, shrink=0.8, pad=0.01)
    cb.set_label(label, fontsize=7)
    cb.ax.tick_params(labelsize=6)


def snapshot_bounds(snap):
    pts = snap["Points"]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    return (lo[0], hi[0]), (lo[1], hi[1])


def plot_snapshots(rep, variants, units, report, dx):
    times = report.get("snapshot_times") or []
    colour = report.get("snapshot_colour", "velocity")
    for i, v in enumerate(variants):
        if not v.snapshots:
            continue
        sel = times or list(np.linspace(v.snapshots[0][0], v.snapshots[-1][0], 4))
        chosen = []
        for t in sel:
            s = v.nearest_snapshot(t)
            if s and s not in chosen:
                chosen.append(s)
        snaps = [(t, read_vtu(f)) for t, f in chosen]
        bounds = snapshot_bounds(snaps[0][1])
        if colour == "pressure":
            vals = [s["pressure"][s["kind"] == 0] * units.scale["pressure"] for _, s in snaps]
            label = units.label["pressure"]
        else:
            vals = [np.linalg.norm(s["velocity"][s["kind"] == 0], axis=1) for _, s in snaps]
            label = "|u| (m/s)"
        allv = np.concatenate(vals) if vals else np.zeros(1)
        vmin, vmax = (0.0, float(np.nanpercentile(allv, 99.5))) if allv.size else (0, 1)
        if colour == "pressure":
            vmin = float(min(0.0, np.nanpercentile(allv, 0.5)))
        nrow, ncol, w, h = particle_axes_layout(bounds, len(snaps))
        fig, axes = plt.subplots(nrow, ncol, figsize=(w, h), squeeze=False)
        for k, (t, s) in enumerate(snaps):
            ax = axes[k // ncol][k % ncol]
            field = (s["pressure"] * units.scale["pressure"] if colour == "pressure"
                     else np.linalg.norm(s["velocity"], axis=1))
            draw_particles(ax, s, field, label, bounds, dx, vmin=vmin, vmax=vmax,
                           title=f"{v.name}, t = {t:.4g} s ({units.time_label} = "
                                 f"{t * units.time:.3g})")
        for k in range(len(snaps), nrow * ncol):
            axes[k // ncol][k % ncol].axis("off")
        rep.save(fig, f"snapshots_{v.name}", f"Particle snapshots: {v.name}",
                 f"Fluid particles coloured by {label}; walls and dummies grey. Nearest "
                 "written snapshot to each requested time.")


def plot_error_maps(rep, variants, units, dx):
    for v in variants:
        if not v.snapshots or v.diag is None or len(v.diag["time"]) == 0:
            continue
        panels = []
        for col, arr, label, cmap in (("E_den", "density_error", "|rho - rho0| / rho0", "magma"),
                                      ("E_div", "velocity_divergence", "|div u| (1/s)",
                                       "magma")):
            k = int(np.nanargmax(v.diag[col]))
            t_max = float(v.diag["time"][k])
            ts, f = v.nearest_snapshot(t_max)
            panels.append((col, arr, label, cmap, t_max, ts, f))
        snaps = {f: read_vtu(f) for *_, f in panels}
        bounds = snapshot_bounds(next(iter(snaps.values())))
        nrow, ncol, w, h = particle_axes_layout(bounds, 2)
        fig, axes = plt.subplots(nrow, ncol, figsize=(w, h), squeeze=False)
        for k, (col, arr, label, cmap, t_max, ts, f) in enumerate(panels):
            s = snaps[f]
            field = np.abs(s[arr])
            fl = s["kind"] == 0
            vmax = float(np.nanpercentile(field[fl], 99)) if fl.any() else 1.0
            draw_particles(axes[k // ncol][k % ncol], s, field, label, bounds, dx, cmap=cmap,
                           vmin=0.0, vmax=vmax if vmax > 0 else None,
                           title=f"{v.name}: {arr}, snapshot t = {ts:.4g} s\n"
                                 f"(largest {col} at t = {t_max:.4g} s)")
        rep.save(fig, f"error_maps_{v.name}", f"Spatial error maps: {v.name}",
                 "Per-particle density error and velocity divergence in the snapshot nearest "
                 "to the step of largest E_den (left/top) and largest E_div (right/bottom).")


def plot_theta(rep, variants, units, rows):
    # The mixed variants of one resolution: those of a sweep (with a base) are not compared.
    mixed = [v for v in variants
             if v.source_term == "mixed" and v.theta is not None and v.base is None]
    if len(mixed) < 2:
        return
    mixed.sort(key=lambda v: v.theta)
    stat = {r["variant"]: r for r in rows}
    first = rows[0]["peaks"][0][0] if rows and rows[0]["peaks"] else None
    fig, axes = plt.subplots(1, 3 if first else 2, figsize=(13 if first else 9, 3.6))
    th = [v.theta for v in mixed]
    items = [("mean E_den", "mean_e_den"), ("mean E_div (1/s)", "mean_e_div")]
    if first:
        items.append((f"peak at {first}", "first_peak"))
    for ax, (label, key) in zip(axes, items):
        y = [stat[v.name][key] for v in mixed]
        ax.plot(th, y, "o-", color="tab:green", label="mixed")
        for ref, c in (("density", "tab:red"), ("divergence", "tab:blue")):
            if ref in stat and math.isfinite(stat[ref][key]):
                ax.axhline(stat[ref][key], color=c, ls="--", lw=1,
                           label=f"{ref} (theta = {1 if ref == 'density' else 0})")
        if min(th) > 0:
            ax.set_xscale("log")
        ax.set_xlabel("theta")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    rep.save(fig, "theta", "Mixed source term: errors and peak against theta",
             "Means over the whole run; the peak is that of the first probe/gauge, in report "
             "units.")


# ---------------------------------------------------------------------------------------------
# Table


def variant_rows(variants, units, names):
    rows = []
    for v in variants:
        r = {"variant": v.name, "status": v.status,
             "wall": v.run.get("wall_clock_seconds", math.nan),
             "steps": v.run.get("steps", 0),
             # the step each variant got: its CFL number and the mean density weight theta
             "cfl": v.run.get("configuration", {}).get("time", {}).get("cfl", math.nan),
             "theta": v.run.get("ppe_density_weight", math.nan),
             "t_end": v.run.get("simulated_time", math.nan)}
        if v.diag is not None and len(v.diag["time"]):
            d = v.diag
            r.update(mean_e_den=float(np.mean(d["E_den"])), max_e_den=float(np.max(d["E_den"])),
                     mean_e_div=float(np.mean(d["E_div"])), max_e_div=float(np.max(d["E_div"])),
                     mean_iter=float(np.mean(d["ppe_iterations"])),
                     escaped=int(d["escaped"][-1]) if "escaped" in d else 0)
        else:
            r.update(mean_e_den=math.nan, max_e_den=math.nan, mean_e_div=math.nan,
                     max_e_div=math.nan, mean_iter=math.nan, escaped=0)
        r["peaks"] = []
        for name in names:
            if name in v.series:
                kind, t, val = v.series[name]
                p, tp = peak(t * units.time, val * units.scale[kind])
                r["peaks"].append((name, p, tp))
            else:
                r["peaks"].append((name, math.nan, math.nan))
        r["first_peak"] = r["peaks"][0][1] if r["peaks"] else math.nan
        rows.append(r)
    return rows


def markdown_table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def html_table(header, rows):
    h = "".join(f"<th>{html.escape(c)}</th>" for c in header)
    b = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>"
                for r in rows)
    return f"<table><tr>{h}</tr>{b}</table>"


def load_references(config):
    """{probe: [(reference, (t, value) or an error string)]} in the case's order, and a note
    for each reference that cannot be read."""
    refs, notes = {}, []
    for r in config.get("reference", []):
        data = load_reference(r)
        if isinstance(data, str):
            notes.append(f"reference '{r['name']}' ({r['probe']}): {data}")
        refs.setdefault(r["probe"], []).append((r, data))
    return refs, notes


def series_names(config, variants):
    """{series: kind}, and the series in the case's order (probes, force gauges, wave gauges)
    followed by any the case does not name."""
    kinds = {}
    for v in variants:
        for name, (kind, _, _) in v.series.items():
            kinds.setdefault(name, kind)
    order = [p["name"] for p in config.get("probe", [])] + \
            [g["name"] for g in config.get("force_gauge", [])] + \
            [g["name"] for g in config.get("wave_gauge", [])]
    return kinds, [n for n in order if n in kinds] + [n for n in kinds if n not in order]


def summary_table(rows, names):
    header = ["variant", "status", "t end (s)", "steps", "cfl", "mean θ", "wall-clock (s)",
              "mean PPE it.",
              "mean E_den", "max E_den", "mean E_div", "max E_div", "escaped"]
    for n in names:
        header += [f"peak {n}", f"t peak {n}"]
    table = []
    for r in rows:
        row = [r["variant"], r["status"], fmt(r["t_end"]), r["steps"], fmt(r["cfl"], 3),
               fmt(r["theta"], 3), fmt(r["wall"], 3),
               fmt(r["mean_iter"], 3), fmt(r["mean_e_den"]), fmt(r["max_e_den"]),
               fmt(r["mean_e_div"]), fmt(r["max_e_div"]), r["escaped"]]
        for _, p, tp in r["peaks"]:
            row += [fmt(p), fmt(tp)]
        table.append(row)
    return header, table


def reference_comparisons(variants, refs, units, window, notes):
    """(variant, probe, reference, compare()) of each variant against each reference of its
    series."""
    out = []
    for v in variants:
        for name, lst in refs.items():
            if name not in v.series:
                continue
            kind, t, val = v.series[name]
            ts, vs = t * units.time, val * units.scale[kind]
            if len(ts) < 2:
                continue
            for r, data in lst:
                if isinstance(data, str):
                    continue
                c = compare(ts, vs, data[0], data[1], tuple(window) if window else None)
                if c is None:
                    notes.append(f"{v.name}: {name} has no time overlap with '{r['name']}' "
                                 "(run too short?)")
                    continue
                out.append((v, name, r, c))
    return out


def reference_table(comparisons):
    header = ["variant", "probe", "reference", "window", "RMS error", "peak sim", "peak ref",
              "peak error", "peak time error"]
    rows = [[v.name, name, r["name"], f"[{fmt(c['window'][0], 3)}, {fmt(c['window'][1], 3)}]",
             fmt(c["rms"]), fmt(c["peak_sim"]), fmt(c["peak_ref"]), fmt(c["peak_err"]),
             fmt(c["peak_time_err"])] for v, name, r, c in comparisons]
    return header, rows


# ---------------------------------------------------------------------------------------------
# Resolution sweep


def variant_errors(v, comparisons):
    """{measure: error} of one variant: the RMS against each reference, and each error of
    exact_errors.csv at its last row."""
    errors = {f"RMS {name} vs {r['name']}": c["rms"] for u, name, r, c in comparisons if u is v}
    if v.exact is not None and len(v.exact["time"]):
        for col in list(v.exact)[1:]:
            errors[f"exact {col} at the end"] = float(v.exact[col][-1])
    return errors


def observed_order(dx1, e1, dx2, e2):
    """p = log(e1/e2)/log(dx1/dx2); nan where an error is not positive."""
    if not (e1 > 0 and e2 > 0):
        return math.nan
    return math.log(e1 / e2) / math.log(dx1 / dx2)


def resolution_series(variants, comparisons, notes):
    """{(base, measure): [(dx, error, order against the next coarser dx)]}, coarse to fine, in
    the order of the variants; empty when the study is no sweep. A run that did not complete
    is left out (its last row is not the end)."""
    points = {}
    for v in variants:
        if v.base is None or v.spacing is None:
            continue
        if v.status != "completed":
            notes.append(f"{v.name}: {v.status}, left out of the resolution table")
            continue
        for measure, e in variant_errors(v, comparisons).items():
            points.setdefault((v.base, measure), []).append((float(v.spacing), e))
    series = {}
    for key, pts in points.items():
        pts.sort(key=lambda p: -p[0])
        series[key] = [(dx, e, observed_order(pts[i - 1][0], pts[i - 1][1], dx, e) if i else
                        math.nan) for i, (dx, e) in enumerate(pts)]
    return series


def resolution_table(series):
    spacings = sorted({dx for pts in series.values() for dx, _, _ in pts}, reverse=True)
    header = ["variant", "error"] + [f"dx = {fmt(dx)}" for dx in spacings] + \
        [f"p {fmt(a)} -> {fmt(b)}" for a, b in zip(spacings, spacings[1:])]
    rows = []
    for (base, measure), pts in series.items():
        at = {dx: (e, p) for dx, e, p in pts}
        rows.append([base, measure] + [fmt(at[dx][0]) if dx in at else "-" for dx in spacings] +
                    [fmt(at[b][1]) if a in at and b in at else "-"
                     for a, b in zip(spacings, spacings[1:])])
    return header, rows


def write_resolution_csv(path, series):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["variant", "measure", "spacing", "error", "order"])
        for (base, measure), pts in series.items():
            for dx, e, p in pts:
                w.writerow([base, measure, repr(dx), repr(e), "" if math.isnan(p) else repr(p)])


def plot_resolution(rep, series):
    measures = list(dict.fromkeys(m for _, m in series))
    ncol = 1 if len(measures) <= 1 else 2
    nrow = math.ceil(len(measures) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(6.5 * ncol, 4.2 * nrow), squeeze=False)
    bases = list(dict.fromkeys(b for b, _ in series))
    for k, measure in enumerate(measures):
        ax = axes[k // ncol][k % ncol]
        for i, base in enumerate(bases):
            pts = [p for p in series.get((base, measure), []) if p[1] > 0]
            if not pts:
                continue
            colour = COLOURS.get(base, OTHER_COLOURS[i % len(OTHER_COLOURS)])
            ax.loglog([p[0] for p in pts], [p[1] for p in pts], "o-", color=colour, label=base)
            for (dx1, e1, _), (dx2, e2, p) in zip(pts, pts[1:]):
                if math.isfinite(p):
                    # One line of labels per variant: equal errors would hide each other.
                    ax.annotate(f"p = {p:.2f}", (math.sqrt(dx1 * dx2), math.sqrt(e1 * e2)),
                                color=colour, fontsize=7, textcoords="offset points",
                                xytext=(4, -4 - 9 * i), va="top")
        ax.set_title(measure, fontsize=9)
        ax.set_xlabel("dx (m)")
        ax.set_ylabel("error")
        ax.grid(alpha=0.3, which="both")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    for k in range(len(measures), nrow * ncol):
        axes[k // ncol][k % ncol].axis("off")
    rep.save(fig, "resolution", "Resolution sweep: error against dx",
             "Each error measure at each particle spacing, per variant; the numbers are the "
             "observed orders p = log(e1/e2)/log(dx1/dx2) between neighbouring spacings.")


RESOLUTION_NOTE = ("Each error at each particle spacing (RMS against a reference as in the "
                   "reference table; exact: the column of exact_errors.csv at the run's last "
                   "row) and the observed order p = log(e1/e2)/log(dx1/dx2) between "
                   "neighbouring spacings. All values in resolution.csv.")


REFERENCE_NOTE = ("RMS of (simulation - reference) on the reference's times inside the window "
                  "(the case's rms_window cut to where both curves have data); peak errors are "
                  "simulation minus reference, peaks taken inside the window.")


def write_markdown(path, title, units_note, tables, notes, figures):
    """tables: (heading, note, header, rows) for each table after the summary."""
    (_, _, header, rows), *others = tables
    md = [f"# {title}: source-term study", "", units_note, "", markdown_table(header, rows), ""]
    for heading, note, header, rows in others:
        md += [f"## {heading}", "", note, "", markdown_table(header, rows), ""]
    if notes:
        md += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    md += ["## Plots", ""] + [f"- {t}: plots/{os.path.basename(p)}" for t, p, _ in figures]
    with open(path, "w") as f:
        f.write("\n".join(md) + "\n")


def write_html(path, title, intro, tables, notes, figures):
    (_, _, header, rows), *others = tables
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}"
             "</title><style>body{font-family:sans-serif;margin:2em;max-width:1400px}"
             "table{border-collapse:collapse;font-size:12px;margin:1em 0}"
             "td,th{border:1px solid #bbb;padding:3px 6px;text-align:right}"
             "th{background:#eee}img{max-width:100%}figure{margin:2em 0}"
             "figcaption{color:#444;font-size:13px}</style></head><body>",
             f"<h1>{html.escape(title)}: source-term study</h1>"] + \
        [f"<p>{html.escape(p)}</p>" for p in intro] + [html_table(header, rows)]
    for heading, note, header, rows in others:
        parts += [f"<h2>{html.escape(heading)}</h2><p>{html.escape(note)}</p>",
                  html_table(header, rows)]
    if notes:
        parts += ["<h2>Notes</h2><ul>"] + [f"<li>{html.escape(n)}</li>" for n in notes] + ["</ul>"]
    for t, p, caption in figures:
        with open(p, "rb") as f:
            b64 = base64.b64encode(f.read()).decode("ascii")
        parts.append(f"<figure><h2>{html.escape(t)}</h2><img src='data:image/png;base64,{b64}'>"
                     f"<figcaption>{html.escape(caption)}</figcaption></figure>")
    parts.append("</body></html>")
    with open(path, "w") as f:
        f.write("\n".join(parts))


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    d = sys.argv[1]
    title, config, variants, case_file = load_study(d)
    report_cfg = config.get("report", {})
    units = Units(report_cfg)
    dx = float(config.get("particles", {}).get("spacing", 0.01))
    rep = Report(d)
    kinds, names = series_names(config, variants)
    refs, notes = load_references(config)

    for kind in ("pressure", "force", "elevation"):
        plot_series(rep, variants, units, refs, kind, [n for n in names if kinds[n] == kind])
    plot_errors(rep, variants, units)
    rows = variant_rows(variants, units, names)
    notes += [f"{v.name} failed: {v.error}" for v in variants if v.error]
    plot_theta(rep, variants, units, rows)
    try:
        plot_snapshots(rep, variants, units, report_cfg, dx)
        plot_error_maps(rep, variants, units, dx)
    except Exception as e:  # a broken snapshot must not cost the rest of the report
        notes.append(f"snapshots: {type(e).__name__}: {e}")

    tables = [(None, None, *summary_table(rows, names))]
    comparisons = reference_comparisons(variants, refs, units,
                                        report_cfg.get("rms_window") or None, notes)
    if comparisons:
        tables.append(("Error against reference data", REFERENCE_NOTE,
                       *reference_table(comparisons)))
    series = resolution_series(variants, comparisons, notes)
    if series:
        tables.append(("Resolution", RESOLUTION_NOTE, *resolution_table(series)))
        write_resolution_csv(os.path.join(d, "resolution.csv"), series)
        plot_resolution(rep, series)
    curves = {v.name: {n: (t * units.time, val * units.scale[k])
                       for n, (k, t, val) in v.series.items()} for v in variants}
    score_header, score = impact_score.score_rows(
        curves, {p: [(r["name"], data) for r, data in lst] for p, lst in refs.items()},
        report_cfg)
    if score:
        tables.append(("Impact score",
                       f"RMS of (curve - {report_cfg.get('score_reference')}) on a uniform grid "
                       f"of step {report_cfg.get('score_step', 0.005)} over each window, both "
                       "curves interpolated linearly, for every variant and every other "
                       "reference of the probe; noise: standard deviation of the step-to-step "
                       "change over the mean (tools/impact_score.py). No curve is filtered in "
                       "time.", score_header, score))
    units_note = (f"Peaks are maxima over the run in report units ({units.time_label}; "
                  + ", ".join(f"{k}: {units.label[k]}" for k in units.label) + ").")
    write_markdown(os.path.join(d, "summary.md"), title, units_note, tables, notes, rep.figures)
    intro = [f"Folder: {os.path.abspath(d)}. Case file: {case_file}.", units_note]
    write_html(os.path.join(d, "report.html"), title, intro, tables, notes, rep.figures)
    print(f"study_report: {os.path.join(d, 'report.html')} ({len(rep.figures)} plots), "
          f"{os.path.join(d, 'summary.md')}")
    for n in notes:
        print(f"study_report: note: {n}", file=sys.stderr)


if __name__ == "__main__":
    main()
