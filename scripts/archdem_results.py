"""Reading an archdem-mpi output folder (summary.json, the histories of results.h5): the one reader of
the platen curve for archdem-report, plot_load_displacement.py and the scripts built on them.
Datasets: docs/parallel.md ("Output")."""
import json
import pathlib

import h5py


def read_summary(run_dir):
    """summary.json of a run folder ({} when there is none: a run in progress)."""
    path = pathlib.Path(run_dir) / "summary.json"
    return json.loads(path.read_text()) if path.exists() else {}


def platen_histories(hist):
    """(step, platen displacement mm downwards, platen load kN for the full width) from an open
    /histories group (KeyError for a run without them)."""
    return hist["step"][()], -hist["platen_uy"][()] * 1e3, hist["platen_reaction"][()] * 1e-3


def loading_start(summ):
    """The step after which the records are the last (loading) stage's. Its steps follow those of the
    stages before it. A run stopped inside a stage (interrupted, failed) lists only the stages it
    completed, whose steps then fall short of the run's: its records past all of them are the running
    stage's."""
    stages = summ.get("stages", [])
    listed = sum(s["steps"] for s in stages)
    return listed if listed < summ.get("steps", listed) else listed - (stages[-1]["steps"] if stages else 0)


def loading_histories(run_dir, names=()):
    """(summary, displacement mm, load kN, {name: history}) over the last loading stage of a run:
    the records after the steps of the stages before it. `names`: further histories to select; those
    the file lacks are left out of the dict (a caller that needs one gets its KeyError there)."""
    run_dir = pathlib.Path(run_dir)
    summ = json.loads((run_dir / "summary.json").read_text())  # required: it says where the stages end
    with h5py.File(run_dir / "results.h5", "r") as f:
        h = f["histories"]
        step, disp, load = platen_histories(h)
        extra = {n: h[n][()] for n in names if n in h}
    sel = step > loading_start(summ)
    return summ, disp[sel], load[sel], {n: v[sel] for n, v in extra.items()}
