#!/usr/bin/python3
"""Where in time a run is off its reference: the mean of each curve over each twentieth of the
span the case scores, beside every reference of the same probe.

    /usr/bin/python3 tools/impact_phases.py DIR [DIR ...]

Each DIR is an `isph run` or `isph study` folder of a case with [report] score_reference and
score_windows (docs/case-file.md), e.g. cases/dambreak_colagrossi2003.toml, whose span t* 2-7
gives quarters of t*. The references, the span, the grid (score_step) and the report units are
those of the first DIR's case, read as tools/impact_score.py reads them; every curve is
interpolated linearly on the grid, with no filtering. impact_score.py gives the RMS over the
windows; this table shows where in time the difference lies.
"""
import os
import sys

import numpy as np

PHASES = 20  # of the scored span


def phase_rows(curves, lo, hi, step):
    """Rows [phase, mean of each curve], curves being [(name, (t, v))] in report units."""
    width = (hi - lo) / PHASES
    rows = []
    for i in range(PHASES):
        a = lo + i * width
        grid = np.arange(a, a + width - 1e-9, step)
        rows.append([f"{a:.3g}-{a + width:.3g}"] +
                    [f"{np.interp(grid, t, v).mean():.3f}" for _, (t, v) in curves])
    return rows


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import study_report as sr  # the study's reader: variants, units, references

    dirs = sys.argv[1:]
    title, config, _, _ = sr.load_study(dirs[0])
    report = config.get("report", {})
    target, windows = report.get("score_reference", ""), report.get("score_windows", [])
    if not target or not windows:
        sys.exit(f"{title}: the case has no [report] score_reference and score_windows")
    units = sr.Units(report)
    lo, hi = min(w[0] for w in windows), max(w[1] for w in windows)
    step = float(report.get("score_step", 0.005))
    variants = [v for d in dirs for v in sr.load_study(d)[2]]
    refs, _ = sr.load_references(config)
    for probe, lst in refs.items():
        if not any(r["name"] == target for r, _ in lst):
            continue
        curves = [(r["name"], d) for r, d in lst if not isinstance(d, str)]
        for v in variants:
            if probe in v.series:
                kind, t, val = v.series[probe]
                curves.append((os.path.basename(os.path.normpath(v.path)),
                               (t * units.time, val * units.scale[kind])))
        print(f"# {title}: {probe}, mean per phase ({units.time_label})")
        print(sr.markdown_table(["phase"] + [n for n, _ in curves],
                                phase_rows(curves, lo, hi, step)))


if __name__ == "__main__":
    main()
