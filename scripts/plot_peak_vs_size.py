#!/usr/bin/python3
"""Peak load and secant stiffness against Voronoi cell size (the paper's Figs 14 and 18) from the
tables that scripts/study.py writes, with every seed of a size drawn at that size.

    scripts/plot_peak_vs_size.py STUDIES/model3/model3.csv STUDIES/seeds/seeds.csv \\
        --match el-voronoi --title "Model 3" -o model3-size-sweep-peak.png

Rows are taken from every CSV whose case name matches --match and names a cell size ("<N>cm"), whose
status is "ok", and which are not variants of another parameter (names with "-kn" are the stiffness
sweep). The line joins the mean peak of each size; filled markers are runs quasi-static up to their
peak, open ones are not (the study's column quasi_static_to_peak: a load sample above 1.15x its 1-mm
mean before the peak). The experiment
(228 kN, Page 1987) and the paper's single-block model (219 kN) are marked.
"""
import argparse
import collections
import csv
import re
import sys

from plot_load_displacement import EXPERIMENT_KN, PAPER_KN  # one place for the reference loads


def rows_by_size(paths, match):
    """{cell size cm: [row, ...]} of the finished runs whose case name contains `match`."""
    out = collections.defaultdict(list)
    seen = set()
    for p in paths:
        with open(p, newline="") as f:
            for r in csv.DictReader(f):
                name = r["case"]
                m = re.search(r"-(\d+)cm", name)
                if match not in name or not m or "-kn" in name or r.get("status") != "ok":
                    continue
                # Seed 1 of the seeds study is a link to the sweep's case: count it once.
                key = (m.group(1), r["peak_load_kN"], r["steps"])
                if key in seen:
                    continue
                seen.add(key)
                out[int(m.group(1))].append(r)
    return dict(sorted(out.items()))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+", help="study tables (study.py --gather)")
    ap.add_argument("--match", required=True, help="substring of the case names to draw, e.g. el-voronoi")
    ap.add_argument("--title", default="")
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args()

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sizes = rows_by_size(a.csv, a.match)
    if not sizes:
        sys.exit(f"plot_peak_vs_size: no finished run matching '{a.match}' with a cell size in {a.csv}")
    fig, (ax_p, ax_k) = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, col, ylabel in ((ax_p, "peak_load_kN", "peak load (kN)"),
                            (ax_k, "stiffness_1_5mm_kN_per_mm", "secant stiffness 1-5 mm (kN/mm)")):
        xs, means = [], []
        for s, rs in sizes.items():
            rs = [r for r in rs if r.get(col)]
            if not rs:
                continue
            xs.append(s)
            means.append(sum(float(r[col]) for r in rs) / len(rs))
            for r in rs:
                # The peak is drawn, so what counts is the run up to it (an impulse in the collapse
                # leaves the peak a static capacity); tables without that column: the whole run.
                steady = r.get("quasi_static_to_peak", r.get("quasi_static")) != "no"
                ax.plot(s, float(r[col]), "o", color="C0", mfc="C0" if steady else "white", ms=6)
        ax.plot(xs, means, "-", color="C0", lw=1.2, label="archdem (mean of the seeds at a size)")
        ax.set_xlabel("Voronoi cell size (cm)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    ax_p.axhline(EXPERIMENT_KN, color="k", ls="--", lw=1, label=f"experiment {EXPERIMENT_KN:.0f} kN")
    ax_p.axhline(PAPER_KN, color="k", ls=":", lw=1, label=f"paper, model 1 ({PAPER_KN:.0f} kN)")
    ax_p.plot([], [], "o", color="C0", mfc="white", label="not quasi-static to the peak (open)")
    ax_p.legend(fontsize=8)
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    fig.savefig(a.output, dpi=120)
    for s, rs in sizes.items():
        peaks = ", ".join(f"{float(r['peak_load_kN']):.1f}" for r in rs)
        print(f"{s:3d} cm: peaks {peaks} kN")


if __name__ == "__main__":
    main()
