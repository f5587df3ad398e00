#!/usr/bin/python3
"""Load-displacement curves of archdem runs (platen load for the full width against the platen's
downward displacement during the loading stage), with the Prestwood experiment (228 kN, Page 1987)
and the paper's single-block model (219 kN) marked.

    scripts/plot_load_displacement.py RUN_DIR [RUN_DIR ...] -o load-displacement.png [--label NAME ...]

RUN_DIR is an archdem-mpi output folder (results.h5 and summary.json). Used by scripts/study.py.
"""
import argparse
import pathlib

import numpy as np

from archdem_results import loading_histories, read_summary

EXPERIMENT_KN = 228.0
PAPER_KN = 219.0


def loading_curve(run_dir):
    """(displacement mm, load kN, peak index) of the last loading stage of a run."""
    summ, disp, load, _ = loading_histories(run_dir)
    # The peak is the run's: the smoothed-load peak of summary.json (docs/theory.md, "Peak load"), at
    # the record nearest its displacement; the raw maximum only for runs without it.
    d_peak = summ.get("displacement_at_peak_mm")
    if not load.size:
        peak = -1
    elif d_peak is not None:
        peak = int(np.argmin(np.abs(disp - d_peak)))
    else:
        peak = int(np.argmax(load))
    return disp, load, peak


def plot_runs(runs, out, title="", mark_reference=True):
    """runs: list of (label, run_dir)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    top_peak, largest = 0.0, 0.0
    for label, d in runs:
        try:
            disp, load, peak = loading_curve(d)
        except (OSError, KeyError) as e:
            print(f"{d}: no curve ({e})")
            continue
        if not load.size:
            continue
        # Label and marker: the run's smoothed peak (summary.json), at its displacement.
        summ = read_summary(d)
        pk = summ.get("peak_load_kN") or float(load[peak])
        line, = ax.plot(disp, load, lw=1.2, label=f"{label} ({pk:.0f} kN)")
        ax.plot(disp[peak], pk, "o", ms=4, color=line.get_color())
        top_peak, largest = max(top_peak, pk), max(largest, float(load.max()))
    if mark_reference:
        ax.axhline(EXPERIMENT_KN, color="k", ls="--", lw=0.9, label=f"experiment {EXPERIMENT_KN:.0f} kN")
        ax.axhline(PAPER_KN, color="0.5", ls=":", lw=0.9, label=f"paper, model 1 {PAPER_KN:.0f} kN")
    ax.set_xlabel("platen displacement (mm)")
    ax.set_ylabel("load, full width (kN)")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    if top_peak > 0 and largest > 1.3 * top_peak:
        # Single-sample impulses (docs/validation.md, "Honest notes") would flatten every curve.
        ax.set_ylim(0, 1.3 * top_peak)
        ax.text(0.02, 0.97, f"samples above {1.3 * top_peak:.0f} kN clipped (largest {largest:.0f} kN)",
                transform=ax.transAxes, va="top", fontsize=7, color="#555555")
    ax.grid(alpha=0.3)
    ax.set_title(title)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    plt.close(fig)


def plot_peak_vs_parameter(points, parameter, out, title=""):
    """points: list of (value, peak kN); value in SI units (cell sizes in m are shown in cm)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pts = sorted(points)
    x = np.array([p[0] for p in pts])
    y = np.array([p[1] for p in pts])
    xlabel = parameter
    if parameter.endswith("cell_size") or parameter.endswith("zone_size"):
        x, xlabel = x * 100, f"{parameter} (cm)"
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(x, y, "o-")
    ax.axhline(EXPERIMENT_KN, color="k", ls="--", lw=0.9, label="experiment 228 kN")
    ax.axhline(PAPER_KN, color="0.5", ls=":", lw=0.9, label="paper, model 1 219 kN")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("peak load (kN)")
    ax.grid(alpha=0.3)
    ax.set_title(title)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=150)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("runs", nargs="+", help="archdem-mpi output folders")
    ap.add_argument("-o", "--output", default="load-displacement.png")
    ap.add_argument("--label", action="append", default=[], help="legend label per run (default: folder)")
    ap.add_argument("--title", default="")
    a = ap.parse_args()
    labels = a.label + [pathlib.Path(r).resolve().name for r in a.runs[len(a.label):]]
    plot_runs(list(zip(labels, a.runs)), a.output, a.title)
    for lab, r in zip(labels, a.runs):
        disp, load, peak = loading_curve(r)
        if load.size:
            print(f"{lab}: peak {load[peak]:.1f} kN at {disp[peak]:.2f} mm")
    print(f"wrote {a.output}")


if __name__ == "__main__":
    main()
