#!/usr/bin/python3
"""load_impulses.py: counts load impulses and unbalanced-force events of archdem runs.

usage: load_impulses.py RUN_DIR [RUN_DIR ...]

For each run folder (results.h5 and summary.json of archdem-mpi) over the loading stage past 0.1 mm
of platen travel: the number of load samples, how many lie above 1.15x the mean load over the 1 mm
of travel around them (the criterion of the Voronoi regression ctest), the largest such ratio and
where, and the number of events in which the unbalanced-force ratio rises above 0.5 (a quasi-static
run sits at 1e-3 to 1e-2; an event is a rise through 0.5), with the travel of the first ones.
A smooth quasi-static run has no sample above 1.15x and few or no events (docs/validation.md,
"Honest notes").
"""
import sys

import numpy as np

from archdem_results import loading_histories  # the loading-stage records, one rule for all


def analyse(run, histories=None):
    """Counts of one run; "above_to_peak" counts only the samples up to the travel of the summary's
    peak (displacement_at_peak_mm): events there make the peak itself suspect, events after it are in
    the collapse. `histories`: the run's loading_histories(run, names with "unbalanced_ratio") when
    the caller has read them already."""
    summ, disp, load, extra = histories if histories is not None else loading_histories(run, ("unbalanced_ratio",))
    sel = disp > 0.1
    u, p, r = disp[sel], load[sel], extra["unbalanced_ratio"][sel]
    if u.size < 10:
        return None
    # Mean over [u - 0.5, u + 0.5) mm, from cumulative sums over the travel-sorted samples.
    order = np.argsort(u, kind="stable")
    us, ps = u[order], p[order]
    cs = np.concatenate([[0.0], np.cumsum(ps)])
    lo = np.searchsorted(us, us - 0.5, side="left")
    hi = np.searchsorted(us, us + 0.5, side="left")
    mean = (cs[hi] - cs[lo]) / np.maximum(hi - lo, 1)
    excess = np.empty_like(p)
    excess[order] = ps / np.where(mean > 0, mean, np.inf)
    events = np.flatnonzero(np.diff((r > 0.5).astype(np.int8)) == 1) + 1
    k = int(np.argmax(excess))
    peak_mm = summ.get("displacement_at_peak_mm")
    to_peak = u <= peak_mm if peak_mm is not None else np.ones_like(u, dtype=bool)
    return dict(samples=int(u.size), above=int((excess > 1.15).sum()), largest=float(excess[k]),
                above_to_peak=int((excess[to_peak] > 1.15).sum()),
                at_mm=float(u[k]), events=int(events.size), event_mm=[round(float(x), 2) for x in u[events][:8]])


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    status = 0
    for run in argv:
        try:
            a = analyse(run)
        except (OSError, KeyError, ValueError) as e:
            print(f"{run}: cannot read ({e})", file=sys.stderr)
            status = 2
            continue
        if a is None:
            print(f"{run}: no loading stage past 0.1 mm")
            continue
        print(f"{run}: {a['samples']} samples, {a['above']} above 1.15x the 1-mm mean (largest {a['largest']:.2f}x "
              f"at {a['at_mm']:.2f} mm; {a['above_to_peak']} of them up to the peak), {a['events']} events of ratio > 0.5 (first at {a['event_mm']} mm)")
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
