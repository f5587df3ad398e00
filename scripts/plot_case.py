#!/usr/bin/python3
"""Draws an archdem case file (docs/case-format.md) so the model can be checked before a run:
zones (thin grey), block outlines, block boundaries coloured by interface kind, platen, fixed
gridpoints, the loaded group and the history gridpoints (like the paper's Figures 5, 6, 8, 13).

usage: scripts/plot_case.py case.h5 [-o case.png] [--xlim X0 X1] [--ylim Y0 Y1]
"""
import argparse

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402

# BlockKind and InterfaceKind numbering of include/archdem/types.hpp.
VOUSSOIR, FILL, CELL, PLATEN, ABUTMENT, BASE, GENERIC = range(7)
BLOCK_FACE = {VOUSSOIR: "#c98b6b", FILL: "#e8d9a8", CELL: "#e8d9a8", PLATEN: "#7f8fa6",
              ABUTMENT: "#a0785a", BASE: "#a0785a", GENERIC: "#dddddd"}
INTERFACE = {0: ("mortar", "#b2182b"), 1: ("ring-backfill", "#2166ac"), 2: ("backfill-backfill", "#4d9221"),
             3: ("platen-backfill", "#e08214"), 4: ("generic", "#777777")}


def interface_kind(a, b):
    """Mirror of interface_kind() in src/solver/model.cpp."""
    fill = (FILL, CELL)
    if a == VOUSSOIR and b == VOUSSOIR:
        return 0
    if (a == VOUSSOIR and b in fill) or (a in fill and b == VOUSSOIR):
        return 1
    if a in fill and b in fill:
        return 2
    if (a == PLATEN and b in fill) or (a in fill and b == PLATEN):
        return 3
    if (a == VOUSSOIR and b in (ABUTMENT, BASE)) or (b == VOUSSOIR and a in (ABUTMENT, BASE)):
        return 0
    if (a in fill and b in (ABUTMENT, BASE)) or (b in fill and a in (ABUTMENT, BASE)):
        return 1
    return 4


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("-o", "--output", help="PNG to write (default: case name + .png)")
    ap.add_argument("--xlim", nargs=2, type=float)
    ap.add_argument("--ylim", nargs=2, type=float)
    args = ap.parse_args()

    with h5py.File(args.case, "r") as f:
        x, y = f["gridpoints/x0"][:], f["gridpoints/y0"][:]
        fix = f["gridpoints/fix"][:]
        zgp = f["zones/gp"][:]
        kind = f["blocks/kind"][:]
        roff, rgp = f["blocks/ring_offset"][:], f["blocks/ring_gp"][:]
        groups = {k: f["groups"][k][:] for k in f["groups"]}
        hist = [(f["histories"][k].attrs["name"], int(f["histories"][k].attrs["kind"]),
                 int(f["histories"][k].attrs["gridpoint"])) for k in sorted(f["histories"])]
        name = f.attrs["name"]
        name = name.decode() if isinstance(name, bytes) else str(name)
        rounding = float(f.attrs["rounding"])

    fig, ax = plt.subplots(figsize=(14, 5), dpi=150)
    # Blocks filled by kind, zones as thin lines.
    polys = [np.column_stack([x[rgp[roff[b]:roff[b + 1]]], y[rgp[roff[b]:roff[b + 1]]]]) for b in range(len(kind))]
    ax.add_collection(PolyCollection(polys, facecolors=[BLOCK_FACE.get(int(k), "#ddd") for k in kind],
                                     edgecolors="none", zorder=1))
    tri = np.stack([np.column_stack([x[zgp[:, i]], y[zgp[:, i]]]) for i in range(3)], axis=1)
    ax.add_collection(PolyCollection(tri, facecolors="none", edgecolors="#00000030", linewidths=0.3, zorder=2))

    # Boundary edges: an edge shared with another block (same midpoint, as the mesher puts the same
    # boundary points on both sides) is coloured by the interface kind of the pair; free edges black.
    scale = max(np.ptp(x), np.ptp(y))
    key = lambda px, py: (round(px / scale * 1e7), round(py / scale * 1e7))  # noqa: E731
    owner = {}
    edges = []
    for b in range(len(kind)):
        ring = rgp[roff[b]:roff[b + 1]]
        for i in range(len(ring)):
            p, q = ring[i], ring[(i + 1) % len(ring)]
            k = key(0.5 * (x[p] + x[q]), 0.5 * (y[p] + y[q]))
            owner.setdefault(k, []).append(b)
            edges.append((b, p, q, k))
    by_kind = {}
    for b, p, q, k in edges:
        others = [o for o in owner[k] if o != b]
        ik = interface_kind(int(kind[b]), int(kind[others[0]])) if others else -1
        by_kind.setdefault(ik, []).append([(x[p], y[p]), (x[q], y[q])])
    ax.add_collection(LineCollection(by_kind.get(-1, []), colors="k", linewidths=0.8, zorder=3))
    for ik, (label, colour) in INTERFACE.items():
        if ik in by_kind:
            ax.add_collection(LineCollection(by_kind[ik], colors=colour, linewidths=1.6, zorder=4, label=label))

    fixed = fix == 3
    ax.plot(x[fixed], y[fixed], "^", ms=3, color="k", zorder=5, label="fixed x, y")
    partial = (fix == 1) | (fix == 2)
    if partial.any():
        ax.plot(x[partial], y[partial], "s", ms=3, color="grey", zorder=5, label="fixed x or y")
    if "platen_top" in groups:
        g = groups["platen_top"]
        ax.plot(x[g], y[g], "v", ms=5, color="#e08214", zorder=6, label="platen_top (prescribed velocity)")
    pts = [(n, gp) for n, k, gp in hist if k in (4, 5) and gp >= 0]
    if pts:
        ax.plot([x[gp] for _, gp in pts], [y[gp] for _, gp in pts], "o", ms=5, mfc="none", mec="m", zorder=7,
                label="history gridpoints")
        for n, gp in pts:
            n = n.decode() if isinstance(n, bytes) else str(n)
            ax.annotate(n.replace("uy_", ""), (x[gp], y[gp]), textcoords="offset points", xytext=(0, -10),
                        fontsize=6, color="m", ha="center")

    ax.set_aspect("equal")
    ax.autoscale_view()
    if args.xlim:
        ax.set_xlim(*args.xlim)
    if args.ylim:
        ax.set_ylim(*args.ylim)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{name}: {len(kind)} blocks, {len(x)} gridpoints, {len(zgp)} zones, rounding {rounding:.3g} m")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), fontsize=7, ncol=7, frameon=False)
    fig.tight_layout()
    out = args.output or f"{name}.png"
    fig.savefig(out)
    print(out)


if __name__ == "__main__":
    main()
