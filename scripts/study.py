#!/usr/bin/python3
"""Runs a study: a list of archdem cases (sweeps of cell size, stiffness, seed, loading rate),
one after another, resumable, and gathers peak loads into a CSV table and PNG figures.

    scripts/study.py cases/prestwood/studies/model3.toml            # run here (np from the study)
    scripts/study.py STUDY --np 2 --list                            # show the cases and their state
    scripts/study.py STUDY --gather                                 # table and figures only
    scripts/study.py STUDY --slurm                                  # write a SLURM job-array script
    scripts/study.py STUDY --run-one K                              # one case (what a SLURM task does)

Study file (TOML, or JSON with the same structure), paths relative to the study file:

    name = "model3"                        # output folder name (default: the file's stem)
    title = "..."                          # for the figures
    ranks = 2                              # mpirun -np (overridden by --np)
    base = "../prestwood-el-voronoi-10cm.toml"   # description every case starts from
    [overrides]                            # applied to every case (dotted keys, see below)
    "stages.1.load_drop" = 0.3
    [[cases]]                              # single cases: a description and/or overrides
    name = "kn10"
    base = "../prestwood-el-voronoi-10cm-kn10.toml"
    label = 10.0                           # x value in the peak-vs-parameter figure (optional)
    [[sweeps]]                             # one case per value
    name = "cell-{value_cm}cm"             # {value}, {value_cm}, {value_mm}, {index}
    parameter = "backfill.voronoi.cell_size"
    values = ["0.05 m", "0.10 m"]
    also = {"mesh.zone_size" = "{value}"}  # further overrides per value (optional)

Override keys are dotted paths into the description (docs/case-format.md): "mesh.zone_size",
"joints.backfill_backfill.kn_times_cell_size", "backfill.voronoi.seed", "stages.1.velocity_y"
(array elements by index). The value replaces the one in the description; a missing key is created.

Each case lives in OUT/<study>/<case>/ (OUT = --out, default "studies" under the current folder):
description.toml, case.h5 (archdem-build), run/ (archdem-mpi output: summary.json, results.h5,
checkpoint.h5) and run.log. A case is done when run/summary.json exists and its status is not an
interruption; an interrupted case restarts from run/checkpoint.h5 with --restart. Changing a
case's description rebuilds it and discards its old results. A case whose model (its description
but for the name) is a finished case of any study under OUT is not run again: its run/ becomes a
link to that case's run (seed 1 of the seeds study is the 10 cm case of models 2 and 3).

A run records the engine that made it in run/engine.json: the SHA-256 of the archdem-build and
archdem-mpi binaries (the library is linked statically, so the two files are the whole engine) and
their version line. A finished run made by other binaries than --bin's is "stale": it is kept and
listed as such (column engine_stale of the table, a warning when a case is skipped), is not borrowed
as a twin, and is never restarted from its checkpoint (a run must be one engine's);
--rerun-stale discards such runs and runs them again. Runs made before engines were recorded have
no record: they count as done, with a note.
"""
import argparse
import csv
import hashlib
import json
import os
import pathlib
import re
import shlex
import signal
import subprocess
import sys
import time

try:
    import tomllib
except ImportError:  # Python < 3.11
    tomllib = None

SCRIPTS = pathlib.Path(__file__).resolve().parent
ROOT = SCRIPTS.parent
sys.path.insert(0, str(SCRIPTS))

EXPERIMENT_KN = 228.0  # Page 1987, TRRL collapse test of Prestwood Bridge
PAPER_MODEL1_KN = 219.0  # Sarhosis, Forgacs & Lemos, single-block UDEC model


# ---------------------------------------------------------------- study file and descriptions

def load_toml_or_json(path):
    path = pathlib.Path(path)
    text = path.read_text()
    if path.suffix == ".json":
        return json.loads(text)
    if tomllib is None:
        sys.exit("study.py: TOML needs Python 3.11 (tomllib); use /usr/bin/python3 or a JSON study")
    return tomllib.loads(text)


def set_dotted(doc, key, value):
    """Sets doc[a][b][c] for key "a.b.c"; integer parts index arrays (stages.1.velocity_y)."""
    parts = key.split(".")
    node = doc
    for k, part in enumerate(parts):
        last = k == len(parts) - 1
        if isinstance(node, list):
            idx = int(part)
            if idx >= len(node):
                raise KeyError(f"override '{key}': index {idx} beyond the {len(node)} elements")
            if last:
                node[idx] = value
            else:
                node = node[idx]
        else:
            if last:
                node[part] = value
            else:
                node = node.setdefault(part, {})


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a TOML basic string for the characters we use
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(f"cannot write {type(v)} to TOML")


def is_table_array(v):
    return isinstance(v, list) and v and all(isinstance(x, dict) for x in v)


def toml_dump(doc, prefix=""):
    """Writes the description back: scalars first, then tables, then arrays of tables (TOML order)."""
    out = []
    for k, v in doc.items():
        if not isinstance(v, dict) and not is_table_array(v):
            out.append(f"{k} = {toml_value(v)}")
    for k, v in doc.items():
        name = f"{prefix}{k}"
        if isinstance(v, dict):
            out.append(f"\n[{name}]")
            out.append(toml_dump(v, name + "."))
        elif is_table_array(v):
            for item in v:
                out.append(f"\n[[{name}]]")
                out.append(toml_dump(item, name + "."))
    return "\n".join(x for x in out if x != "")


def number_of(value):
    """0.05 from "0.05 m" or 0.05; "5 cm" -> 0.05 (SI); None when not a quantity."""
    if isinstance(value, bool):
        return None
    if isinstance(value, (int, float)):
        return float(value)
    m = re.fullmatch(r"\s*([-+0-9.eE]+)\s*([A-Za-z/^0-9]*)\s*", str(value))
    if not m:
        return None
    scale = {"": 1, "m": 1, "cm": 1e-2, "mm": 1e-3, "Pa": 1, "kPa": 1e3, "MPa": 1e6, "GPa": 1e9, "m/s": 1,
             "mm/s": 1e-3, "deg": 1, "Pa/m": 1, "kPa/m": 1e3, "MPa/m": 1e6, "GPa/m": 1e9}.get(m.group(2))
    try:
        return float(m.group(1)) * scale if scale is not None else None
    except ValueError:
        return None


class Case:
    def __init__(self, name, base, overrides, label, parameter, group=""):
        self.name, self.base, self.overrides, self.label, self.parameter = name, base, overrides, label, parameter
        self.group = group  # the sweep's name template ("" for single cases): peak spreads are per group

    def description(self):
        doc = load_toml_or_json(self.base)
        for k, v in self.overrides.items():
            set_dotted(doc, k, v)
        doc["name"] = self.name
        return doc


def expand_study(path):
    path = pathlib.Path(path).resolve()
    s = load_toml_or_json(path)
    here = path.parent
    common = dict(s.get("overrides", {}))
    base = s.get("base")
    cases = []
    for c in s.get("cases", []):
        b = c.get("base", base)
        if b is None:
            sys.exit(f"{path}: case '{c.get('name')}' has no base description")
        ov = dict(common)
        ov.update(c.get("overrides", {}))
        cases.append(Case(c["name"], here / b, ov, c.get("label"), c.get("parameter")))
    for sw in s.get("sweeps", []):
        b = sw.get("base", base)
        if b is None:
            sys.exit(f"{path}: sweep '{sw.get('name')}' has no base description")
        for i, value in enumerate(sw["values"]):
            x = number_of(value)
            fmt = dict(value=value, index=i, value_cm=f"{x * 100:g}" if x is not None else value,
                       value_mm=f"{x * 1000:g}" if x is not None else value)
            ov = dict(common)
            ov.update(sw.get("overrides", {}))
            ov[sw["parameter"]] = value
            for k, v in sw.get("also", {}).items():
                ov[k] = v.format(**fmt) if isinstance(v, str) else v
            cases.append(Case(sw["name"].format(**fmt), here / b, ov, x, sw["parameter"], sw["name"]))
    names = [c.name for c in cases]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        sys.exit(f"{path}: case names used twice: {', '.join(sorted(dup))}")
    if not cases:
        sys.exit(f"{path}: no cases")
    return s, cases


# ---------------------------------------------------------------- running

def case_state(d):
    """'done', 'failed', 'interrupted' (restartable), 'partial' (checkpoint, no summary) or 'new'."""
    summ = d / "run" / "summary.json"
    ck = d / "run" / "checkpoint.h5"
    if summ.exists():
        try:
            st = json.loads(summ.read_text()).get("status", "")
        except (json.JSONDecodeError, OSError):
            st = "unreadable"
        if st.startswith("interrupted"):
            return "interrupted" if ck.exists() else "new"
        return "done" if st == "ok" else "failed"
    return "partial" if ck.exists() else "new"


def mpi_env():
    env = dict(os.environ)
    # As scripts/common.sh: root in containers, no cross-memory attach.
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT", "1")
    env.setdefault("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    env.setdefault("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    return env


_ENGINES = {}


def engine_identity(bindir):
    """What makes the results: the two binaries' SHA-256 (short) and the version line, or None when
    the binaries are not there (a --gather on a machine without a build)."""
    bindir = pathlib.Path(bindir).resolve()
    if bindir not in _ENGINES:
        h = hashlib.sha256()
        try:
            for exe in ("archdem-build", "archdem-mpi"):
                h.update((bindir / exe).read_bytes())
            version = subprocess.run([str(bindir / "archdem-mpi"), "--version"], capture_output=True,
                                     text=True, timeout=60).stdout.strip()
            _ENGINES[bindir] = dict(engine=h.hexdigest()[:16], version=version, bin=str(bindir))
        except (OSError, subprocess.SubprocessError):
            _ENGINES[bindir] = None
    return _ENGINES[bindir]


def recorded_engine(d):
    """The engine recorded by the run in d (through a borrowed link too), or None."""
    try:
        return json.loads((d / "run" / "engine.json").read_text()).get("engine")
    except (OSError, ValueError, AttributeError):
        return None


def is_stale(d, engine):
    rec = recorded_engine(d)
    return engine is not None and rec is not None and rec != engine["engine"]


def discard_run(d):
    """Drops a case's results and case file (a borrowed link only, never the twin's files)."""
    if (d / "run").is_symlink():
        (d / "run").unlink()
    for f in ("summary.json", "results.h5", "results.xdmf", "checkpoint.h5", "engine.json"):
        (d / "run" / f).unlink(missing_ok=True)
    (d / "case.h5").unlink(missing_ok=True)


def run_logged(cmd, log, prefix, env=None):
    """Runs cmd, copying its output to the log file and to the terminal (progress lines included)."""
    with open(log, "ab") as lf:
        lf.write(("\n$ " + " ".join(shlex.quote(str(c)) for c in cmd) + "\n").encode())
        # Own session: a Ctrl-C at the terminal reaches only this script, which passes one SIGTERM on
        # (Open MPI's mpirun may abort hard on a second signal).
        p = subprocess.Popen([str(c) for c in cmd], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                             start_new_session=True)
        try:
            while True:
                chunk = p.stdout.read1(4096) if hasattr(p.stdout, "read1") else p.stdout.read(4096)
                if not chunk:
                    break
                lf.write(chunk)
                lf.flush()
                text = chunk.decode(errors="replace")
                sys.stdout.write(text.replace("\r", "\r" + prefix) if "\r" in text else text)
                sys.stdout.flush()
        except KeyboardInterrupt:
            # archdem-mpi writes a checkpoint at its next ratio check and stops (exit 5).
            p.send_signal(signal.SIGTERM)
            print(f"\n{prefix}interrupted: waiting for the checkpoint ...")
            for chunk in iter(lambda: p.stdout.read(4096), b""):
                lf.write(chunk)
            p.wait()
            raise
        return p.wait()


def description_text(case):
    return f"# generated by scripts/study.py from {case.base}\n" + toml_dump(case.description()) + "\n"


def forget_if_changed(case, d):
    """A case whose description changed is another case now: its old results do not belong to it.
    A run borrowed from a twin (a link) is dropped, never the twin's files."""
    desc = d / "description.toml"
    if not desc.exists() or desc.read_text() == description_text(case):
        return
    discard_run(d)
    desc.unlink()


def prepare_case(case, d, bindir, log):
    """Writes description.toml and builds case.h5 when either is missing (run_case has already made a
    changed description forget its case file and results)."""
    d.mkdir(parents=True, exist_ok=True)
    text = description_text(case)
    desc = d / "description.toml"
    h5 = d / "case.h5"
    if desc.exists() and h5.exists():
        return True
    desc.write_text(text)
    rc = run_logged([bindir / "archdem-build", desc, "-o", h5], log, "")
    return rc == 0


def model_text(doc):
    """The description without its name: two cases that differ only in name build the same model and,
    the run being deterministic, give the same results."""
    doc = dict(doc)
    doc.pop("name", None)
    return toml_dump(doc)


def find_twin(case, d, out_root, engine=None):
    """A finished case elsewhere under out_root (any study) with the same model as `case`, made by
    `engine` (or with no engine record), or None."""
    mine = model_text(tomllib.loads(toml_dump(case.description()))) if tomllib else None
    if mine is None:
        return None
    for desc in sorted(out_root.glob("*/*/description.toml")):
        od = desc.parent
        if (od.resolve() == d.resolve() or (od / "run").is_symlink() or case_state(od) != "done"
                or is_stale(od, engine)):
            continue
        try:
            if model_text(load_toml_or_json(desc)) == mine:
                return od
        except (OSError, ValueError, tomllib.TOMLDecodeError):
            continue
    return None


def borrow_twin(case, d, out_root, prefix="", engine=None):
    """A case with no run of its own whose model has already been run in another case (the seeds
    study's seed 1 is model 2's and model 3's 10 cm case): its run/ becomes a link to that run, so the
    tables and figures of both studies show it and it is not computed twice. Returns the twin or None."""
    if d.exists() and (case_state(d) != "new" or (d / "run").is_symlink()):
        return None
    twin = find_twin(case, d, out_root, engine)
    if twin is None:
        return None
    d.mkdir(parents=True, exist_ok=True)
    (d / "description.toml").write_text(description_text(case))
    run = d / "run"
    if run.exists() and not any(run.iterdir()):
        run.rmdir()
    if not run.exists():
        run.symlink_to(os.path.relpath(twin / "run", d))
    print(f"{prefix}same model as {twin.parent.name}/{twin.name}: its run is used (link {run})", flush=True)
    return twin


def run_case(case, d, args, bindir, index, total):
    prefix = f"[{index + 1}/{total}] {case.name}: "
    log = d / "run.log"
    engine = engine_identity(bindir)
    if d.exists():
        forget_if_changed(case, d)
        if is_stale(d, engine) and args.rerun_stale:
            print(f"{prefix}made by another engine ({recorded_engine(d)}, now {engine['engine']}): "
                  "discarded (--rerun-stale)", flush=True)
            discard_run(d)
    borrow_twin(case, d, d.parent.parent, prefix, engine)
    state = case_state(d) if d.exists() else "new"
    rec = recorded_engine(d)
    stale = is_stale(d, engine)
    if state == "done" or (state == "failed" and not args.retry_failed):
        note = ""
        if stale:
            note = f" (made by another engine: {rec}, --bin is {engine['engine']}; --rerun-stale runs it again)"
        elif rec is None:
            note = " (no engine record: run made before study.py recorded engines)"
        print(f"{prefix}{state}, skipped{note}")
        return state
    if stale:
        # A restart would continue another engine's run with this one: the result would be neither's.
        print(f"{prefix}{state} run of another engine ({rec}, --bin is {engine['engine']}): "
              "not restarted; --rerun-stale starts it over")
        return "stale"
    if state == "new" and d.exists():
        discard_run(d)  # a case file left by an earlier build may be another builder's: build it again
    print(f"{prefix}building case file", flush=True)
    if not prepare_case(case, d, bindir, log):
        print(f"{prefix}archdem-build failed (see {log})")
        return "failed"
    state = case_state(d)
    if state not in ("interrupted", "partial") and engine is not None:  # a fresh run: record its engine
        (d / "run").mkdir(parents=True, exist_ok=True)
        (d / "run" / "engine.json").write_text(json.dumps(engine, indent=1) + "\n")
    cmd = [bindir / "archdem-mpi", d / "case.h5", "-o", d / "run", "--checkpoint-every", str(args.checkpoint_every)]
    if state in ("interrupted", "partial"):
        cmd += ["--restart", d / "run" / "checkpoint.h5"]
    if args.np > 1 or args.always_mpirun:
        cmd = shlex.split(args.mpirun) + ["-np", str(args.np)] + cmd
    print(f"{prefix}{'restarting' if '--restart' in cmd else 'running'} on {args.np} rank(s)", flush=True)
    t0 = time.time()
    rc = run_logged(cmd, log, prefix, env=mpi_env())
    state = case_state(d)
    print(f"\n{prefix}{state} (exit {rc}) after {time.time() - t0:.0f} s", flush=True)
    return state


# ---------------------------------------------------------------- gathering

def hinge_text(hs):
    return " ".join(f"{h['joint']}{h['face'][0]}@{h['x_m']:.2f}" for h in hs)


def platen_x(desc):
    try:
        return float(desc["platen"]["position"]) * number_of(desc["arch"]["span"])
    except (KeyError, TypeError):
        return None


def near_platen(hs, xp, tol):
    return xp is not None and any(abs(h["x_m"] - xp) <= tol for h in hs)


# The histories the gather reads of a run besides platen load and travel: the unbalanced-force ratio
# (quasi_static_columns) and the energy budget (energy_to_peak_columns).
ENERGY_HISTORIES = ("energy_contact_strain", "energy_contact_slip", "energy_contact_release", "energy_contact_work",
                    "energy_body_work", "energy_boundary_work")
GATHER_HISTORIES = ("unbalanced_ratio",) + ENERGY_HISTORIES
_READ_THEM = object()  # default of the column functions: read the run's histories yourself


def run_histories(run_dir):
    """The loading-stage histories of a run that the gather's columns use, read once
    (archdem_results.loading_histories); None without h5py or a readable results.h5."""
    try:
        import archdem_results
        return archdem_results.loading_histories(run_dir, GATHER_HISTORIES)
    except (ImportError, OSError, KeyError, ValueError):
        return None


def quasi_static_columns(run_dir, hist=_READ_THEM):
    """Whether a run's loading stage stayed quasi-static, by scripts/load_impulses.py: its load samples
    above 1.15x the mean over the 1 mm of travel around them (none on a quasi-static run; the criterion
    of the Voronoi regression ctest), the largest such ratio, and the events in which the
    unbalanced-force ratio rose through 0.5. A run that leaves the quasi-static regime still has a
    smoothed peak, but it is not a static capacity (docs/validation.md, "Honest notes"). All None
    without h5py, without the ratio history or without a loading stage past 0.1 mm."""
    if hist is _READ_THEM:
        hist = run_histories(run_dir)
    try:
        import load_impulses
        a = load_impulses.analyse(run_dir, hist) if hist is not None else None
    except (ImportError, OSError, KeyError, ValueError):
        a = None
    if a is None:
        return dict(quasi_static=None, quasi_static_to_peak=None, samples_above_1_15x=None,
                    largest_over_1mm_mean=None, ratio_events=None)
    # To the peak: an impulse in the collapse (after the peak) leaves the peak a static capacity.
    return dict(quasi_static="yes" if a["above"] == 0 else "no",
                quasi_static_to_peak="yes" if a["above_to_peak"] == 0 else "no", samples_above_1_15x=a["above"],
                largest_over_1mm_mean=a["largest"], ratio_events=a["events"])


def secant_stiffness(run_dir, a_mm=1.0, b_mm=5.0, half_mm=0.25, hist=_READ_THEM):
    """Secant stiffness (kN/mm) of a run's load-displacement curve between a_mm and b_mm of platen
    travel in its loading stage, loads averaged over +-half_mm (the chatter of a Voronoi fill). The
    paper's "the smaller the Voronoi cells, the less stiff the bridge" (section 4.2.2, Fig 17) is read
    on it. None without h5py or without a curve reaching b_mm."""
    if hist is _READ_THEM:
        hist = run_histories(run_dir)
    if hist is None:
        return None
    import numpy as np
    _, disp, load, _ = hist
    if not disp.size:
        return None
    travel = disp - disp[0]

    def at(x):
        sel = np.abs(travel - x) <= half_mm
        return float(load[sel].mean()) if sel.any() else None

    la, lb = at(a_mm), at(b_mm)
    return None if la is None or lb is None else (lb - la) / (b_mm - a_mm)


def energy_columns(summary):
    """The energy budget of a run (summary.json "energy_J_per_m", docs/theory.md "Energy"): the work
    the platen and supports did, the energy the contact model itself created (contact_generated: a
    conservative model creates none; a contact law that pumped energy once created 471 J/m), and that
    over all the work supplied (gravity, loads, supports). None for runs of engines without the budget."""
    e = summary.get("energy_J_per_m") or {}
    if e.get("from_step", -1) != 0:
        return dict(boundary_work_J_per_m=None, contact_generated_J_per_m=None, contact_generated_share=None)
    supplied = (e.get("body_work") or 0.0) + (e.get("boundary_work") or 0.0)
    gen = e.get("contact_generated")
    return dict(boundary_work_J_per_m=e.get("boundary_work"), contact_generated_J_per_m=gen,
                contact_generated_share=(gen / supplied) if gen is not None and supplied > 0 else None)


def energy_to_peak_columns(run_dir, summary, hist=_READ_THEM):
    """The energy the contact model created up to the peak (J/m) and that over the work supplied up to
    then, from the budget's histories at the last record at or before the peak's travel: the part of
    contact_generated that can have raised the peak (the rest is in the collapse). None without the
    budget's histories or h5py."""
    none = dict(contact_generated_to_peak_J_per_m=None, contact_generated_to_peak_share=None)
    peak_mm = summary.get("displacement_at_peak_mm")
    if peak_mm is None or (summary.get("energy_J_per_m") or {}).get("from_step", -1) != 0:
        return none
    if hist is _READ_THEM:
        hist = run_histories(run_dir)
    if hist is None or any(n not in hist[3] for n in ENERGY_HISTORIES):
        return none
    import numpy as np
    _, disp, _, h = hist
    at = np.flatnonzero(disp <= peak_mm + 1e-9)
    if not at.size:
        return none
    i = at[-1]
    made = h["energy_contact_strain"][i] + h["energy_contact_slip"][i] + h["energy_contact_release"][i] \
        - h["energy_contact_work"][i]
    supplied = h["energy_body_work"][i] + h["energy_boundary_work"][i]
    if not (np.isfinite(made) and np.isfinite(supplied)):
        return none
    return dict(contact_generated_to_peak_J_per_m=float(made),
                contact_generated_to_peak_share=float(made / supplied) if supplied > 0 else None)


def gather(study, cases, sdir, args):
    rows = []
    engine = engine_identity(args.bin)
    for case in cases:
        d = sdir / case.name
        borrow_twin(case, d, sdir.parent, f"  {case.name}: ", engine)
        row = dict(case=case.name, parameter=case.parameter or "", value=case.label if case.label is not None else "",
                   state=case_state(d) if d.exists() else "new",
                   engine=recorded_engine(d) or "", engine_stale="yes" if is_stale(d, engine) else "")
        summ = d / "run" / "summary.json"
        if summ.exists():
            s = json.loads(summ.read_text())
            desc = load_toml_or_json(d / "description.toml")
            xp = platen_x(desc)
            hp = s.get("hinges_at_peak", [])
            peak = s.get("peak_load_kN")
            reg = s.get("contacts_by_region", {})
            hist = run_histories(d / "run")  # one read of results.h5 for the three columns below
            row.update(
                status=s.get("status"), peak_load_kN=peak, displacement_at_peak_mm=s.get("displacement_at_peak_mm"),
                vs_experiment_pct=(100 * (peak / EXPERIMENT_KN - 1)) if peak else None,
                first_damage_load_kN=s.get("first_damage_load_kN"),
                first_fill_damage_load_kN=s.get("first_fill_damage_load_kN"),
                hinges_at_peak=len(hp), hinge_list_at_peak=hinge_text(hp),
                hinge_near_platen=near_platen(hp, xp, args.platen_tolerance),
                hinges_end=len(s.get("hinges", [])), hinge_list_end=hinge_text(s.get("hinges", [])),
                cracked_ring=reg.get("ring", {}).get("cracked"), slipped_ring=reg.get("ring", {}).get("slipped"),
                cracked_fill=reg.get("fill", {}).get("cracked"), slipped_fill=reg.get("fill", {}).get("slipped"),
                rounding_mm=(1e3 * s["rounding_m"]) if s.get("rounding_m") else None,
                max_overlap_over_rounding=s.get("max_overlap_over_rounding"),
                max_overlap_at_peak_over_rounding=s.get("max_overlap_at_peak_over_rounding"),
                remaps=s.get("remaps"),
                **energy_columns(s),
                **energy_to_peak_columns(d / "run", s, hist),
                stiffness_1_5mm_kN_per_mm=secant_stiffness(d / "run", hist=hist),
                **quasi_static_columns(d / "run", hist),
                zones=s.get("zones"), steps=s.get("steps"), ranks=s.get("ranks"), wall_time_s=s.get("wall_time_s"))
        rows.append(row)
    keys = []
    for r in rows:
        keys += [k for k in r if k not in keys]
    table = sdir / f"{study.get('name', sdir.name)}.csv"
    with open(table, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else (f"{r[k]:.6g}" if isinstance(r[k], float) else r[k]))
                        for k in keys})
    print(f"table: {table}")
    for r in rows:
        pk = r.get("peak_load_kN")
        print(f"  {r['case']:<28} {r['state']:<11} peak {pk if pk is None else f'{pk:8.1f} kN'}"
              f"  at {r.get('displacement_at_peak_mm') or float('nan'):6.2f} mm"
              f"  K(1-5 mm) {r.get('stiffness_1_5mm_kN_per_mm') or float('nan'):5.1f} kN/mm"
              f"  hinges@peak {r.get('hinge_list_at_peak', '')}"
              + (f"  NOT quasi-static ({r['samples_above_1_15x']} samples above 1.15x the 1-mm mean, largest "
                 f"{r['largest_over_1mm_mean']:.2f}x; "
                 + ("none" if r.get("quasi_static_to_peak") == "yes" else "some") + " up to the peak)"
                 if r.get("quasi_static") == "no" else ""))
    engines = {r["engine"] for r in rows if r.get("peak_load_kN") and r["engine"]}
    if len(engines) > 1 or any(r["engine_stale"] for r in rows):
        print(f"  note: the runs come from {len(engines)} engine(s)"
              + (f"; stale (not --bin's {engine['engine']}): " + ", ".join(r["case"] for r in rows if r["engine_stale"])
                 if engine and any(r["engine_stale"] for r in rows) else ""))
    # Spread per sweep (a seeds study holds several models; their peaks are not one population).
    for group in dict.fromkeys(c.group for c in cases):
        peaks = [r["peak_load_kN"] for r, c in zip(rows, cases) if c.group == group and r.get("peak_load_kN")]
        if len(peaks) > 1:
            mean = sum(peaks) / len(peaks)
            sd = (sum((p - mean) ** 2 for p in peaks) / (len(peaks) - 1)) ** 0.5
            print(f"  peak loads{' of ' + group if group else ''}: mean {mean:.1f} kN, spread {min(peaks):.1f} .. "
                  f"{max(peaks):.1f} kN ({100 * (max(peaks) - min(peaks)) / mean:.1f} % of the mean), "
                  f"sample standard deviation {sd:.1f} kN ({100 * sd / mean:.1f} %)")
    if not args.no_figures:
        figures(study, cases, rows, sdir)
    return rows


def figures(study, cases, rows, sdir):
    try:
        import plot_load_displacement as pld
    except ImportError as e:  # matplotlib / h5py missing
        print(f"no figures ({e})")
        return
    title = study.get("title", sdir.name)
    runs = [(c.name, sdir / c.name / "run") for c in cases if (sdir / c.name / "run" / "results.h5").exists()]
    if runs:
        out = sdir / "load-displacement.png"
        pld.plot_runs(runs, out, title=title)
        print(f"figure: {out}")
    pts = [(r["value"], r["peak_load_kN"]) for r in rows
           if r.get("peak_load_kN") and isinstance(r.get("value"), float)]
    if len(pts) > 1:
        out = sdir / "peak-vs-parameter.png"
        pld.plot_peak_vs_parameter(pts, rows[0].get("parameter") or "parameter", out, title=title)
        print(f"figure: {out}")


# ---------------------------------------------------------------- SLURM

SBATCH = """#!/bin/bash
# SLURM job array for study {name}: one task per case, each its own mpirun job (docs/cluster.md).
# Submit:  sbatch {script}
# Then:    {python} {study_py} {study} --out {out} --gather
#SBATCH --job-name=archdem-{name}
#SBATCH --array=0-{last}{throttle}
#SBATCH --ntasks={np}
#SBATCH --time={time}
#SBATCH --output={logdir}/%a.out
{extra}
set -euo pipefail
cd {cwd}
{python} {study_py} {study} --out {out} --run-one "$SLURM_ARRAY_TASK_ID" --np {np} \\
    --bin {bindir} --mpirun {mpirun}
"""


def write_slurm(study_path, study, cases, sdir, args, bindir):
    slurm = (sdir / "slurm").resolve()
    slurm.mkdir(parents=True, exist_ok=True)
    (slurm / "logs").mkdir(exist_ok=True)
    script = slurm / f"{study.get('name', sdir.name)}.sbatch"
    extra = "\n".join(f"#SBATCH {x}" for x in args.slurm_option)
    script.write_text(SBATCH.format(
        name=study.get("name", sdir.name), script=script, last=len(cases) - 1,
        throttle=f"%{args.slurm_parallel}" if args.slurm_parallel else "", np=args.np, time=args.slurm_time,
        logdir=slurm / "logs", extra=extra, cwd=pathlib.Path.cwd(), python=sys.executable,
        study_py=pathlib.Path(__file__).resolve(), study=pathlib.Path(study_path).resolve(),
        out=pathlib.Path(args.out).resolve(), bindir=bindir.resolve(), mpirun=shlex.quote(args.mpirun)))
    script.chmod(0o755)
    with open(slurm / "cases.txt", "w") as f:
        for i, c in enumerate(cases):
            f.write(f"{i}\t{c.name}\n")
    print(f"wrote {script} ({len(cases)} array tasks, {args.np} ranks each); cases in {slurm / 'cases.txt'}")
    print(f"submit: sbatch {script}")
    print(f"afterwards: {sys.executable} {pathlib.Path(__file__).resolve()} {study_path} --out {args.out} --gather")


# ---------------------------------------------------------------- main

def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("study", help="study file (TOML or JSON)")
    ap.add_argument("--out", default="studies", help="folder for all studies (default ./studies)")
    ap.add_argument("--np", type=int, help="ranks per case (default: the study's 'ranks', else 1)")
    ap.add_argument("--bin", default=os.environ.get("ARCHDEM_BUILD", str(ROOT / "build")),
                    help="folder with archdem-build and archdem-mpi (default $ARCHDEM_BUILD, else build/ in the tree)")
    ap.add_argument("--mpirun", default="mpirun", help="MPI launcher command (default mpirun)")
    ap.add_argument("--always-mpirun", action="store_true", help="use the launcher also for one rank")
    ap.add_argument("--checkpoint-every", type=int, default=20000, help="steps between checkpoints (default 20000)")
    ap.add_argument("--only", action="append", default=[], help="run only this case (repeatable)")
    ap.add_argument("--run-one", type=int, metavar="K", help="run case number K only (0-based; SLURM task)")
    ap.add_argument("--retry-failed", action="store_true", help="rerun cases whose run failed")
    ap.add_argument("--rerun-stale", action="store_true",
                    help="discard and rerun cases whose run was made by other binaries than --bin's")
    ap.add_argument("--list", action="store_true", help="list the cases and their state, run nothing")
    ap.add_argument("--gather", action="store_true", help="only build the table and figures")
    ap.add_argument("--no-figures", action="store_true")
    ap.add_argument("--platen-tolerance", type=float, default=0.75,
                    help="a hinge within this distance (m) of the platen centre is 'near the platen' (default 0.75)")
    ap.add_argument("--slurm", action="store_true", help="write a SLURM job-array script instead of running")
    ap.add_argument("--slurm-time", default="24:00:00", help="time limit per array task")
    ap.add_argument("--slurm-parallel", type=int, default=0, help="at most this many tasks at once (0 = no limit)")
    ap.add_argument("--slurm-option", action="append", default=[],
                    help='extra #SBATCH line, written --slurm-option=--partition=compute (repeatable)')
    args = ap.parse_args(argv)

    study, cases = expand_study(args.study)
    args.np = args.np or int(study.get("ranks", 1))
    bindir = pathlib.Path(args.bin)
    sdir = pathlib.Path(args.out) / study.get("name", pathlib.Path(args.study).stem)
    sdir.mkdir(parents=True, exist_ok=True)
    if args.only:
        unknown = set(args.only) - {c.name for c in cases}
        if unknown:
            sys.exit(f"unknown case(s): {', '.join(sorted(unknown))}")
        cases_to_run = [c for c in cases if c.name in args.only]
    else:
        cases_to_run = cases

    if args.list:
        for i, c in enumerate(cases):
            d = sdir / c.name
            print(f"{i:3d}  {c.name:<28} {case_state(d) if d.exists() else 'new':<11} {c.base.name} "
                  + " ".join(f"{k}={v}" for k, v in c.overrides.items()))
        return 0
    if args.slurm:
        write_slurm(args.study, study, cases, sdir, args, bindir)
        return 0
    if args.gather:
        gather(study, cases, sdir, args)
        return 0
    for exe in ("archdem-build", "archdem-mpi"):
        if not (bindir / exe).exists():
            sys.exit(f"{bindir / exe} not found: build archdem first or pass --bin")
    if args.run_one is not None:
        if not 0 <= args.run_one < len(cases):
            sys.exit(f"--run-one {args.run_one}: the study has cases 0..{len(cases) - 1}")
        state = run_case(cases[args.run_one], sdir / cases[args.run_one].name, args, bindir, args.run_one, len(cases))
        return 0 if state == "done" else 1
    t0 = time.time()
    states = {}
    try:
        for i, c in enumerate(cases_to_run):
            states[c.name] = run_case(c, sdir / c.name, args, bindir, i, len(cases_to_run))
    except KeyboardInterrupt:
        print("\nstudy interrupted; run the same command again to resume")
        return 130
    print(f"study {sdir.name}: {sum(s == 'done' for s in states.values())}/{len(states)} cases done "
          f"in {time.time() - t0:.0f} s")
    gather(study, cases, sdir, args)
    return 0 if all(s == "done" for s in states.values()) else 1


def on_sigterm(signum, frame):
    raise KeyboardInterrupt


if __name__ == "__main__":
    signal.signal(signal.SIGTERM, on_sigterm)  # SIGTERM (e.g. scancel): stop as on Ctrl-C
    sys.exit(main())
