#!/usr/bin/python3
"""contact_lengths.py: contact tributary lengths of a run against the joint lengths of its case.

usage: contact_lengths.py CASE.h5 CHECKPOINT.h5

Per interface (pair of block kinds): the number of point contacts in the checkpoint, the sum of their
tributary lengths (`length_target`, the length of the last detection), the part of it on lone corners
(state bit 16: a corner with no facing edge, docs/theory-contacts.md section 3), how many of those are
bonded and how much normal force they carry, and the length of the block edges the case's meshes
share (matched gridpoints at the reference positions). The contact length rule makes the non-lone
sum equal the shared length; lone corners carry a length for when they close but, apart, no force.
A checkpoint at the start of a run (`archdem-mpi CASE.h5 -o DIR --stop-after-steps 1`) shows the
lengths as detected on the undeformed model. Lengths are per unit width (m).
"""
import sys
from collections import defaultdict

import h5py
import numpy as np

# BlockKind numbering of include/archdem/types.hpp (plot_case.py mirrors it too).
KIND = {0: "voussoir", 1: "fill", 2: "cell", 3: "platen", 4: "abutment", 5: "base", 6: "generic"}
LONE = 16


def shared_edge_lengths(case):
    kind = case["blocks/kind"][:]
    off = case["blocks/ring_offset"][:]
    ring = case["blocks/ring_gp"][:]
    x0, y0 = case["gridpoints/x0"][:], case["gridpoints/y0"][:]
    # Edges keyed by their end points (matched gridpoints have the same reference position).
    key = lambda g: (round(float(x0[g]), 9), round(float(y0[g]), 9))
    edges = defaultdict(list)
    for b in range(len(kind)):
        r = ring[off[b]:off[b + 1]]
        for k in range(len(r)):
            g0, g1 = r[k], r[(k + 1) % len(r)]
            edges[tuple(sorted((key(g0), key(g1))))].append((b, float(np.hypot(x0[g1] - x0[g0], y0[g1] - y0[g0]))))
    shared = defaultdict(float)
    for lst in edges.values():
        if len(lst) == 2:
            shared[tuple(sorted((int(kind[lst[0][0]]), int(kind[lst[1][0]]))))] += lst[0][1]
    return kind, shared


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    case, ck = h5py.File(argv[1], "r"), h5py.File(argv[2], "r")
    kind, shared = shared_edge_lengths(case)
    index = {int(g): i for i, g in enumerate(case["blocks/gid"][:])}
    c = ck["contacts"]
    ba, bb = c["block_a"][:], c["block_b"][:]
    length, state, failed, fn = c["length_target"][:], c["state"][:], c["failed"][:], c["fn"][:]
    rows = defaultdict(lambda: defaultdict(float))
    for a, b, l, s, f, n in zip(ba, bb, length, state, failed, fn):
        r = rows[tuple(sorted((int(kind[index[int(a)]]), int(kind[index[int(b)]]))))]
        r["contacts"] += 1
        r["length"] += l
        r["fn"] += n
        if s & LONE:
            r["lone"] += 1
            r["lone_length"] += l
            r["lone_bonded"] += f == 0
            r["lone_fn"] += n
    print("interface          contacts   length (m)  lone: n / length / bonded / share of fn   shared edges (m)  non-lone / shared")
    for k in sorted(set(rows) | set(shared)):
        r = rows[k]
        share = r["lone_fn"] / r["fn"] if r["fn"] else 0.0
        ratio = (r["length"] - r["lone_length"]) / shared[k] if shared[k] else float("nan")
        print(f"{'-'.join(KIND[i] for i in k):18s} {int(r['contacts']):8d} {r['length']:12.4f}   "
              f"{int(r['lone']):5d} / {r['lone_length']:8.4f} / {int(r['lone_bonded']):4d} / {share:7.2%}"
              f"   {shared[k]:14.4f}  {ratio:10.6f}")


if __name__ == "__main__":
    main(sys.argv)
