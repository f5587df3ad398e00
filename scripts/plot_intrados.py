#!/usr/bin/python3
"""Vertical displacements along the intrados at the peak load (the paper's Figure 20), from the
history points p-4 ... p4 (intrados, 1/8 of the span apart) and p5 (extrados under the platen).

    scripts/plot_intrados.py RUN_DIR [RUN_DIR ...] -o intrados.png [--case CASE.h5] [--label NAME ...]

RUN_DIR is an archdem-mpi output folder. Positions: the history gridpoints' x from the case file
(--case, or RUN_DIR/../case.h5 as laid out by scripts/study.py), else the nominal fractions of the
span (6.55 m) the description asks for. Displacements are those of the record nearest the peak of
the loading stage (the smoothed-load peak of summary.json) (histories every `interval` steps), relative to the start of the loading stage.
"""
import argparse
import json
import pathlib
import re

import h5py
import numpy as np

from plot_load_displacement import loading_curve

SPAN = 6.550


def point_positions(case_h5, names):
    """x of each history gridpoint, by history name (uy_<point>)."""
    out = {}
    with h5py.File(case_h5, "r") as f:
        x0 = f["gridpoints/x0"][()]
        for k in f["histories"]:
            if not k.isdigit():
                continue
            a = f["histories"][k].attrs
            name = a["name"].decode() if isinstance(a["name"], bytes) else str(a["name"])
            if name in names and int(a["gridpoint"]) >= 0:
                out[name] = float(x0[int(a["gridpoint"])])
    return out


def intrados_at_peak(run_dir, case_h5=None):
    """(names, x m, uy mm) of the intrados points at the peak, and the extrados point p5 if present."""
    run_dir = pathlib.Path(run_dir)
    disp, load, peak = loading_curve(run_dir)
    with h5py.File(run_dir / "results.h5", "r") as f:
        h = f["histories"]
        step = h["step"][()]
        names = sorted((k for k in h if re.fullmatch(r"uy_p-?\d+", k)), key=lambda k: int(k[4:]))
        uy = {k: h[k][()] for k in names}
        pr = h["platen_reaction"][()]
    # The loading stage's records are those whose platen reaction is not exactly the gravity value:
    # take the same selection as loading_curve (records after the stages before the last).
    n_load = load.size
    sel = np.arange(step.size)[-n_load:]
    i_peak = sel[peak]
    i_start = sel[0]
    case_h5 = case_h5 or (run_dir.parent / "case.h5")
    xs = point_positions(case_h5, set(names)) if pathlib.Path(case_h5).exists() else {}
    pts = []
    for k in names:
        idx = int(k[4:])
        x = xs.get(k, (idx + 4) / 8 * SPAN if -4 <= idx <= 4 else 0.75 * SPAN)
        # The loading stage resets displacements at its start (reset_displacements), so uy is already
        # relative to it; subtracting the first loading record removes the one-record lag.
        pts.append((k[3:], x, (uy[k][i_peak] - uy[k][i_start]) * 1e3))
    summ = json.loads((run_dir / "summary.json").read_text())
    peak_kn = summ.get("peak_load_kN")
    return pts, float(peak_kn) if peak_kn is not None else float(pr[i_peak]) * 1e-3


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+")
    ap.add_argument("-o", "--output", default="intrados.png")
    ap.add_argument("--case", help="case file for the history positions (one run only)")
    ap.add_argument("--label", action="append", default=[])
    ap.add_argument("--title", default="Vertical displacement along the intrados at the peak load")
    a = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    labels = a.label + [pathlib.Path(r).resolve().name for r in a.runs[len(a.label):]]
    fig, ax = plt.subplots(figsize=(7, 4))
    for lab, r in zip(labels, a.runs):
        pts, peak = intrados_at_peak(r, a.case)
        intr = [p for p in pts if p[0] != "p5"]
        ax.plot([p[1] for p in intr], [p[2] for p in intr], "o-", label=f"{lab} (peak {peak:.0f} kN)")
        for name, x, u in pts:
            print(f"{lab}: {name:>4} x = {x:6.3f} m  uy = {u:8.3f} mm")
        ext = [p for p in pts if p[0] == "p5"]
        if ext:
            ax.plot([ext[0][1]], [ext[0][2]], "s", color=ax.lines[-1].get_color(), mfc="none",
                    label=f"{lab}: p5 (extrados)")
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(0.75 * SPAN, color="0.6", ls=":", lw=0.9, label="platen")
    ax.set_xlabel("x along the span (m)")
    ax.set_ylabel("vertical displacement (mm)")
    ax.grid(alpha=0.3)
    ax.set_title(a.title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.output, dpi=150)
    print(f"wrote {a.output}")


if __name__ == "__main__":
    main()
