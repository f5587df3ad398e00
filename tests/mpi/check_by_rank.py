#!/usr/bin/python3
"""check_by_rank.py SUMMARY_NP1 SUMMARY_NPN N: the per-rank block of summary.json (load balance).

On one rank there is none. On N ranks there are N entries of zones, contacts and of every phase
timer; every rank computes some zones; the ranks' zones (owned and ghost) cover the model's zones
at least once and, on this small case, at most twice; every rank's phases add up to no more than
the run's wall time (they time parts of one step loop).
"""
import json
import sys

one, many, n = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), int(sys.argv[3])
errors = []
if "by_rank" in one:
    errors.append("a one-rank run has a by_rank block")
b = many.get("by_rank")
if b is None:
    sys.exit(f"FAIL: no by_rank block in {sys.argv[2]}")
if len(b["zones"]) != n or len(b["contacts"]) != n:
    errors.append(f"expected {n} entries, got zones {b['zones']} contacts {b['contacts']}")
if set(b["phase_seconds"]) != set(many["phase_seconds"]):
    errors.append(f"phases {sorted(b['phase_seconds'])} differ from {sorted(many['phase_seconds'])}")
for name, v in b["phase_seconds"].items():
    if len(v) != n or min(v) < 0:
        errors.append(f"phase {name}: {v}")
if b["phase_seconds"].get("zones", [0])[0] != many["phase_seconds"]["zones"]:
    errors.append("rank 0's entry is not the summary's own phase_seconds")
if min(b["zones"]) <= 0:
    errors.append(f"a rank computes no zone: {b['zones']}")
if not many["zones"] <= sum(b["zones"]) <= 2 * many["zones"]:
    errors.append(f"zones by rank {b['zones']} against {many['zones']} in the model")
for r in range(n):
    total = sum(v[r] for v in b["phase_seconds"].values())
    if total > many["wall_time_s"] * 1.01 + 0.01:
        errors.append(f"rank {r}: phases {total:.3f} s exceed the wall time {many['wall_time_s']:.3f} s")
if errors:
    sys.exit("FAIL: " + "; ".join(errors))
print(f"by_rank on {n} ranks: zones {b['zones']}, contacts {b['contacts']}")
