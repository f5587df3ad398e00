#!/usr/bin/python3
"""The results tables of docs/validation.md and README.md, generated from the gathered study tables.

    scripts/validation_tables.py                         # print every table (Markdown)
    scripts/validation_tables.py --write docs/validation.md README.md   # replace them in place
    scripts/validation_tables.py --check docs/validation.md README.md   # exit 1 if a file is stale

Inputs: docs/data/reference.toml (the experiment, the paper's values, the runs each table lists, the
acceptance criteria and which gathered tables to read, each with the git commit of the engine that
ran it) and the CSV files that `scripts/study.py STUDY --gather` writes, kept in docs/data/. A run's
row comes from the first source that holds its case finished, so every row says which engine it is
from.

A table sits in a Markdown file between two marker comments, which --write keeps:

    <!-- table:peaks begin -->
    ...
    <!-- table:peaks end -->

Tables: acceptance, peaks, hinges, details, wall-times, run-times.
"""
import argparse
import csv
import pathlib
import re
import sys
import tomllib

ROOT = pathlib.Path(__file__).resolve().parent.parent
DATA = ROOT / "docs" / "data"
MARKER = re.compile(r"(<!-- table:(?P<name>[a-z-]+) begin -->\n)(?P<body>.*?)(<!-- table:(?P=name) end -->)",
                    re.DOTALL)


# ---------------------------------------------------------------- data

class Row:
    """One finished run: its CSV row and the engine (git commit) of the table it came from."""

    def __init__(self, values, engine):
        self.values = values
        self.engine = engine

    def number(self, column):
        text = self.values.get(column, "")
        return float(text) if text not in ("", None) else None

    def text(self, column):
        return self.values.get(column) or ""


def read_sources(reference):
    """[(path pattern, engine)] in search order, and a cache of the CSV files read."""
    return [(s["path"], s["engine"]) for s in reference["sources"]], {}


def read_csv(path, cache):
    if path not in cache:
        cache[path] = {}
        if path.exists():
            with open(path, newline="") as f:
                for r in csv.DictReader(f):
                    cache[path][r["case"]] = r
    return cache[path]


def find_run(study, case, sources, cache, first_only=False):
    """The row of `case` from the first source that has it finished, or None."""
    for pattern, engine in sources[:1] if first_only else sources:
        row = read_csv(DATA / pattern.format(study=study), cache).get(case)
        if row and row.get("status") == "ok":
            return Row(row, engine)
    return None


def runs_by_case(reference, sources, cache):
    """{case: (run description, Row or None)} for the runs of reference.toml, in its order."""
    return {r["case"]: (r, find_run(r["study"], r["case"], sources, cache)) for r in reference["runs"]}


# ---------------------------------------------------------------- formatting

def fixed(value, digits):
    return "–" if value is None else f"{value:.{digits}f}"


def signed_pct(value, digits=1):
    return "–" if value is None else f"{value:+.{digits}f} %".replace("-", "−")


def hinge_list(text):
    """'5e@0.56 18i@2.90' (study.py) or '5e 18i' -> '5 e, 18 i'."""
    items = [re.match(r"(\d+)([ei])", h) for h in text.split()]
    return ", ".join(f"{m.group(1)} {m.group(2)}" for m in items if m) or "–"


def yes_no(text):
    return {"yes": "yes", "no": "no", "True": "yes", "False": "no"}.get(text, "–")


def markdown(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


# ---------------------------------------------------------------- tables

def table_peaks(reference, runs):
    experiment = reference["experiment_kN"]
    out = []
    for run, row in runs.values():
        if row is None:
            continue
        peak = row.number("peak_load_kN")
        share = row.number("contact_generated_to_peak_share")
        out.append([run["label"], row.engine, f"**{peak:.1f}**", fixed(row.number("displacement_at_peak_mm"), 2),
                    signed_pct(100.0 * (peak / experiment - 1.0)), fixed(row.number("stiffness_1_5mm_kN_per_mm"), 1),
                    yes_no(row.text("quasi_static_to_peak")), signed_pct(None if share is None else 100.0 * share),
                    run["paper"]])
    header = ["run", "engine", "peak (kN)", "at (mm)", f"vs experiment ({experiment:.0f} kN)", "K 1–5 mm (kN/mm)",
              "quasi-static to the peak", "contacts' own energy to the peak (% of work)", "paper"]
    return markdown(header, out)


def table_hinges(reference, runs):
    out = []
    for run, row in runs.values():
        if row is None or not row.text("hinge_list_at_peak"):
            continue
        end = row.text("hinge_list_end")
        out.append([run["label"], row.engine, hinge_list(row.text("hinge_list_at_peak")),
                    hinge_list(end) if end else "–", yes_no(row.text("hinge_near_platen"))])
    return markdown(["run", "engine", "hinges at the peak (joint, face)", "at the end", "hinge near the platen"], out)


def table_details(reference, runs):
    out = []
    for run, row in runs.values():
        if row is None or row.number("first_damage_load_kN") is None:
            continue
        share = row.number("contact_generated_share")
        out.append([run["label"], row.engine, fixed(row.number("first_damage_load_kN"), 1),
                    fixed(row.number("first_fill_damage_load_kN"), 1), fixed(row.number("max_overlap_over_rounding"), 2),
                    fixed(row.number("largest_over_1mm_mean"), 2), signed_pct(None if share is None else 100.0 * share),
                    row.text("remaps") or "–"])
    header = ["run", "engine", f"first ring-joint crack or slip (kN; experiment's first damage "
              f"{reference['experiment_first_damage_kN']:.0f})", "first fill damage (kN)", "deepest overlap / d",
              "largest sample / its 1-mm mean", "contacts' own energy, whole run (% of work)", "re-detections"]
    return markdown(header, out)


def criterion_value(criterion, runs, experiment):
    """(measured text, met?) of one acceptance criterion."""
    rows = [runs[c][1] for c in criterion["runs"]]
    if any(r is None for r in rows):
        return "not run", False
    peaks = [r.number("peak_load_kN") for r in rows]
    if criterion["kind"] == "vs_experiment":
        mean = sum(peaks) / len(peaks)
        pct = 100.0 * (mean / experiment - 1.0)
        what = "" if len(peaks) == 1 else f"mean of {', '.join(f'{p:.1f}' for p in peaks)} = "
        return f"{what}{mean:.1f} kN: {signed_pct(pct)}", abs(pct) <= criterion["within_pct"]
    if criterion["kind"] == "pair":
        pct = 100.0 * (peaks[0] / peaks[1] - 1.0)
        return f"{peaks[0]:.1f} against {peaks[1]:.1f} kN: {signed_pct(pct)}", abs(pct) <= criterion["within_pct"]
    if criterion["kind"] == "softer_when_smaller":
        stiffness = [r.number("stiffness_1_5mm_kN_per_mm") for r in rows]
        met = all(a <= b for a, b in zip(stiffness, stiffness[1:]))
        return "K " + ", ".join(f"{k:.1f}" for k in stiffness) + " kN/mm", met
    raise ValueError(f"unknown criterion kind {criterion['kind']!r}")


def table_acceptance(reference, runs):
    experiment = reference["experiment_kN"]
    out = []
    for c in reference["criteria"]:
        measured, met = criterion_value(c, runs, experiment)
        engines = sorted({runs[k][1].engine for k in c["runs"] if runs[k][1] is not None})
        required = f"within {c['within_pct']:g} %" if "within_pct" in c else "monotone"
        out.append([c["label"], measured, required, "**met**" if met else "**not met**", ", ".join(engines)])
    return markdown(["criterion", "archdem", "required", "verdict", "engine"], out)


def table_wall_times(reference, sources, cache):
    out = []
    engine = sources[0][1]
    for w in reference["wall_times"]:
        row = find_run(w["study"], w["case"], sources, cache, first_only=True)
        if row is None:
            continue
        minutes = row.number("wall_time_s") / 60.0
        note = f" ({w['note']})" if "note" in w else ""
        out.append([w["label"], row.text("zones"), f"{int(row.number('steps')):,}".replace(",", " "),
                    f"{minutes:.1f}{note}", f"{row.number('peak_load_kN'):.1f}"])
    header = ["case", "zones", "steps", f"wall time on 2 ranks (min), engine {engine}", "peak (kN)"]
    return markdown(header, out)


def table_run_times(reference, sources, cache):
    out = []
    for w in reference["wall_times"]:
        row = find_run(w["study"], w["case"], sources, cache, first_only=True)
        if row is None or not w.get("readme"):
            continue
        note = f" ({w['note']})" if "note" in w else ""
        out.append([w["label"], row.text("zones"), f"{row.number('wall_time_s') / 60.0:.1f}{note}"])
    return markdown(["case", "zones", f"wall time on 2 cores (min), engine {sources[0][1]}"], out)


def all_tables():
    reference = tomllib.loads((DATA / "reference.toml").read_text())
    sources, cache = read_sources(reference)
    runs = runs_by_case(reference, sources, cache)
    return {"peaks": table_peaks(reference, runs),
            "hinges": table_hinges(reference, runs),
            "details": table_details(reference, runs),
            "acceptance": table_acceptance(reference, runs),
            "wall-times": table_wall_times(reference, sources, cache),
            "run-times": table_run_times(reference, sources, cache)}


# ---------------------------------------------------------------- files

def regenerate(text, tables, path):
    """`text` with every marked table replaced by its generated body."""
    def body(m):
        name = m.group("name")
        if name not in tables:
            sys.exit(f"validation_tables: {path}: unknown table '{name}' (known: {', '.join(tables)})")
        return m.group(1) + tables[name] + m.group(4)
    return MARKER.sub(body, text)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument("--write", nargs="+", metavar="FILE", help="replace the marked tables of FILE in place")
    mode.add_argument("--check", nargs="+", metavar="FILE", help="exit 1 when a marked table of FILE is stale")
    a = ap.parse_args()
    tables = all_tables()
    if not a.write and not a.check:
        for name, body in tables.items():
            print(f"<!-- table:{name} begin -->\n{body}<!-- table:{name} end -->\n")
        return 0
    stale = []
    for path in a.write or a.check:
        path = pathlib.Path(path)
        text = path.read_text()
        if not MARKER.search(text):
            sys.exit(f"validation_tables: {path}: no marked table")
        new = regenerate(text, tables, path)
        if new == text:
            continue
        if a.write:
            path.write_text(new)
            print(f"validation_tables: {path}: tables rewritten")
        else:
            stale.append(str(path))
    if stale:
        print(f"validation_tables: stale tables in {', '.join(stale)}: "
              f"run scripts/validation_tables.py --write {' '.join(stale)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
