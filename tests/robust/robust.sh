#!/usr/bin/env bash
# Robustness checks of archdem-mpi and archdem-build, one per ctest (tests/robust/CMakeLists.txt):
#   robust.sh CHECK BUILD_DIR SOURCE_DIR WORK_DIR
# Every check prints what it verifies and exits non-zero with a message when it does not hold.
set -uo pipefail
check=$1 build=$2 src=$3 work=$4
# The scripts' settings (Python, Open MPI as root), for the build under test.
ARCHDEM_BUILD=$build
source "$src/scripts/common.sh"
mpi=$build/archdem-mpi
builder=$build/archdem-build
py=$ARCHDEM_PYTHON
export OMPI_MCA_rmaps_base_oversubscribe=1
mkdir -p "$work"
fail() { echo "FAIL ($check): $*" >&2; exit 1; }
run() { mpirun -n "$1" --oversubscribe "${@:2}"; }
# A fresh default Prestwood case for this check (0.3 s).
case_file=$work/case.h5
"$builder" "$src/cases/prestwood/prestwood-default.toml" -o "$case_file" > /dev/null || fail "archdem-build"
# A snapshot of a folder (names, sizes, contents) to prove it was not touched.
snapshot() { (cd "$1" && find . -type f -o -type l | sort | xargs -r sha256sum) 2>/dev/null; }
# Sets a value of a dataset in an HDF5 file: h5set FILE DATASET INDEX VALUE
h5set() { "$py" - "$@" <<'PY'
import sys, h5py
f, ds, i, v = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
with h5py.File(f, "r+") as h:
    d = h[ds]; a = d[...]; a.flat[i] = v; d[...] = a
PY
}

case $check in
help)
  "$mpi" --help | grep -q "^usage: .*archdem-mpi CASE.h5" || fail "archdem-mpi --help"
  "$mpi" --help | grep -q -- "--restart" || fail "archdem-mpi --help lists --restart"
  "$mpi" --version | grep -Eq "^archdem-mpi [0-9]+\.[0-9]+\.[0-9]+ \(case format [0-9]+\)$" || fail "archdem-mpi --version"
  "$builder" --help | grep -q "^usage: archdem-build DESCRIPTION.toml -o CASE.h5" || fail "archdem-build --help"
  "$builder" --version | grep -Eq "^archdem-build [0-9]+\.[0-9]+\.[0-9]+" || fail "archdem-build --version"
  "$mpi" --no-such-option > /dev/null 2>&1; [[ $? == 2 ]] || fail "unknown option must exit 2"
  "$mpi" 2> "$work/err" > /dev/null; [[ $? == 2 ]] && grep -q "no case file given" "$work/err" || fail "no case file: exit 2"
  echo "help, version and usage errors as documented"
  ;;
bad_case)
  # A rejected case (negative joint stiffness; then overlapping blocks) on 2 ranks: exit 2 on every
  # rank with the dataset named, no hang, and neither a new nor an existing output folder touched.
  for corruption in "/materials/joint/kn 0 -1" "/gridpoints/x0 LAST 0"; do
    bad=$work/bad.h5
    cp "$case_file" "$bad"
    set -- $corruption
    if [[ $2 == LAST ]]; then
        # Move the platen (the last block) 5 cm down, into the fill beneath it.
      "$py" -c "
import h5py
with h5py.File('$bad','r+') as h:
    y=h['/gridpoints/y0'][...]; b=h['/gridpoints/block'][...]
    y[b==b[-1]] -= 0.05
    h['/gridpoints/y0'][...]=y
"
      expect="/blocks: blocks"
    else
      h5set "$bad" "$1" "$2" "$3"
      expect="/materials/joint/kn"
    fi
    rm -rf "$work/new_out"
    mkdir -p "$work/old_out" && echo "earlier results" > "$work/old_out/results.h5"
    before=$(snapshot "$work/old_out")
    for out in "$work/new_out" "$work/old_out"; do
      timeout 120 mpirun -n 2 --oversubscribe "$mpi" "$bad" -o "$out" > "$work/log" 2> "$work/err"
      rc=$?
      [[ $rc == 124 ]] && fail "archdem-mpi hung on a bad case"
      [[ $rc == 2 ]] || { cat "$work/err"; fail "exit code $rc, expected 2"; }
      grep -q -- "$expect" "$work/err" || { cat "$work/err"; fail "message does not name $expect"; }
    done
    [[ -e $work/new_out ]] && fail "a rejected case created its output folder"
    [[ $(snapshot "$work/old_out") == "$before" ]] || fail "a rejected case changed an existing output folder"
    echo "rejected ($expect), exit 2, output folders untouched"
  done
  ;;
unwritable)
  # Output folders that cannot be created: under /proc, and /dev/full (a file, not a folder).
  for out in /proc/archdem_out /dev/full; do
    timeout 120 mpirun -n 2 --oversubscribe "$mpi" "$case_file" -o "$out" --max-steps 10 > /dev/null 2> "$work/err"
    rc=$?
    [[ $rc != 0 && $rc != 124 ]] || fail "exit code $rc for output $out"
    grep -q "cannot create output folder '$out'" "$work/err" || { cat "$work/err"; fail "no clear message for $out"; }
  done
  echo "unwritable output folders: clear error, non-zero exit"
  ;;
disk_full)
  # Results written to a device that is always full (/dev/full, writes fail with ENOSPC): clear
  # error, and the results of an earlier run in the same folder stay as they were.
  out=$work/out
  rm -rf "$out"
  run 1 "$mpi" "$case_file" -o "$out" --max-steps 100 > /dev/null || fail "first run"
  for np in 1 2; do
    ln -sf /dev/full "$out/.results.h5.partial"
    before=$(cd "$out" && sha256sum results.h5 results.xdmf)
    timeout 300 mpirun -n $np --oversubscribe "$mpi" "$case_file" -o "$out" --max-steps 100 > /dev/null 2> "$work/err"
    rc=$?
    [[ $rc == 4 ]] || { cat "$work/err"; fail "np $np: exit code $rc, expected 4"; }
    grep -Eq "cannot (create|write|finish writing)" "$work/err" || { cat "$work/err"; fail "np $np: no clear message"; }
    [[ $(cd "$out" && sha256sum results.h5 results.xdmf) == "$before" ]] || fail "np $np: earlier results changed"
    [[ -e $out/.results.h5.partial ]] && fail "np $np: partial results left behind"
  done
  echo "disk full: exit 4 with a message, earlier results.h5 and results.xdmf untouched"
  ;;
step_budget)
  # The gravity stage gets 200 steps: it cannot reach equilibrium. Exit 3, a clear message, and the
  # histories and summary are still written.
  sed 's/^max_steps = 1000000$/max_steps = 200/' "$src/cases/prestwood/prestwood-default.toml" > "$work/budget.toml"
  grep -q "^max_steps = 200$" "$work/budget.toml" || fail "could not set the step budget"
  "$builder" "$work/budget.toml" -o "$work/budget.h5" > /dev/null || fail "archdem-build"
  rm -rf "$work/out"
  run 2 "$mpi" "$work/budget.h5" -o "$work/out" --max-steps 400 > "$work/log" 2> "$work/err"
  rc=$?
  [[ $rc == 3 ]] || { cat "$work/err"; fail "exit code $rc, expected 3"; }
  grep -q "stage 'gravity' used its whole step budget (200 steps) without reaching equilibrium" "$work/err" ||
    { cat "$work/err"; fail "no clear message"; }
  "$py" -c "
import h5py, json, sys
h = h5py.File('$work/out/results.h5', 'r')
s = json.load(open('$work/out/summary.json'))
assert 'step budget' in s['status'], s['status']
assert s['stages'][0]['steps'] == 200 and not s['stages'][0]['equilibrium_reached'], s['stages']
assert h['/histories/step'][-1] == s['steps'] > 200, (h['/histories/step'][...], s['steps'])
" || fail "histories or summary missing"
  echo "step budget exhausted: exit 3, message, histories and summary written"
  ;;
nan_guard)
  # A NaN velocity injected at step 300 of a 2-rank run: the motion guard stops the run at the next
  # step naming step, gridpoint and block; the checkpoint of step 200 is kept; histories written.
  rm -rf "$work/out"
  run 2 "$mpi" "$case_file" -o "$work/out" --max-steps 600 --checkpoint-every 200 --test-inject-nan 300 \
    > "$work/log" 2> "$work/err"
  rc=$?
  [[ $rc == 4 ]] || { cat "$work/err"; fail "exit code $rc, expected 4"; }
  grep -Eq "numerical instability at step 30[0-9]: gridpoint [0-9]+ of block [0-9]+ moved" "$work/err" ||
    { cat "$work/err"; fail "message does not name step, gridpoint and block"; }
  grep -q "last good checkpoint: .*checkpoint.h5 (step 200)" "$work/err" || { cat "$work/err"; fail "no checkpoint named"; }
  "$py" -c "
import h5py
h = h5py.File('$work/out/results.h5', 'r')
assert h['/histories/step'][-1] == 300, h['/histories/step'][...]
c = h5py.File('$work/out/checkpoint.h5', 'r')
" || fail "histories or checkpoint missing"
  # A failure before the first history record (step 100): the (empty) histories are still written
  # and the message is the instability's, not a write error.
  rm -rf "$work/early"
  run 2 "$mpi" "$case_file" -o "$work/early" --max-steps 600 --test-inject-nan 0 > /dev/null 2> "$work/err"
  rc=$?
  [[ $rc == 4 ]] || { cat "$work/err"; fail "early failure: exit code $rc, expected 4"; }
  grep -q "numerical instability at step 1[0-9]:" "$work/err" || { cat "$work/err"; fail "early failure: message"; }
  grep -q "cannot write" "$work/err" && { cat "$work/err"; fail "early failure: empty histories not written"; }
  "$py" -c "
import h5py
h = h5py.File('$work/early/results.h5', 'r')
assert h['/histories/step'].shape == (0,), h['/histories/step'].shape
" || fail "early failure: histories"
  echo "NaN stopped at the next step with step, gridpoint and block named; checkpoint of step 200 kept;"
  echo "a failure before the first history record still writes the (empty) histories"
  ;;
interrupt)
  # The reference: 1200 uninterrupted steps on one rank.
  rm -rf "$work/ref" "$work/int" "$work/sig"
  run 1 "$mpi" "$case_file" -o "$work/ref" --max-steps 1200 > /dev/null || fail "reference run"
  # (a) Reproducible interruption: --stop-after-steps 500 on 2 ranks (as SIGTERM at that check),
  # then --restart on 2 ranks.
  run 2 "$mpi" "$case_file" -o "$work/int" --max-steps 1200 --stop-after-steps 500 > "$work/log" 2> "$work/err"
  rc=$?
  [[ $rc == 5 ]] || { cat "$work/err"; fail "simulated interruption: exit $rc, expected 5"; }
  grep -q "checkpoint at step 500:" "$work/log" || fail "no checkpoint at step 500"
  run 2 "$mpi" "$case_file" -o "$work/int" --max-steps 1200 --restart "$work/int/checkpoint.h5" > "$work/log" ||
    fail "restart after the simulated interruption"
  grep -q "restart from .* at step 500 " "$work/log" || fail "did not continue from step 500"
  h5diff "$work/ref/results.h5" "$work/int/results.h5" /histories /histories || fail "(a) histories differ"
  h5diff "$work/ref/results.h5" "$work/int/results.h5" /fields/0_gravity /fields/0_gravity || fail "(a) fields differ"
  # (b) A real SIGTERM to the ranks of a 2-rank run mid-stage, after its first periodic checkpoint.
  mpirun -n 2 --oversubscribe "$mpi" "$case_file" -o "$work/sig" --max-steps 1200 --checkpoint-every 300 \
    > "$work/log" 2> "$work/err" &
  launcher=$!
  for _ in $(seq 600); do grep -q "checkpoint at step 300:" "$work/log" 2>/dev/null && break; sleep 0.1; done
  ranks=$(pgrep -P "$launcher")
  [[ -n $ranks ]] || fail "run ended before it could be interrupted"
  kill -TERM $ranks
  wait "$launcher"
  rc=$?
  if [[ $rc == 0 ]] && ! grep -q "interrupted by signal" "$work/err"; then
    # The run won the race against the signal: it is an uninterrupted run, so it must equal the
    # reference as it is (a restart from its last checkpoint would rewrite results.h5 without the
    # fields of stages finished before that checkpoint, docs/parallel.md).
    echo "note: the run finished before the signal arrived; comparing it with the reference as it is"
  else
    [[ $rc == 5 ]] || { cat "$work/err"; fail "SIGTERM: exit $rc, expected 5"; }
    grep -q "interrupted by signal 15" "$work/err" || fail "SIGTERM not reported"
    "$py" -c "import h5py; h5py.File('$work/sig/checkpoint.h5','r')" || fail "checkpoint after SIGTERM unreadable"
    run 2 "$mpi" "$case_file" -o "$work/sig" --max-steps 1200 --restart "$work/sig/checkpoint.h5" > "$work/log" ||
      fail "restart after SIGTERM"
  fi
  h5diff "$work/ref/results.h5" "$work/sig/results.h5" /histories /histories || fail "(b) histories differ"
  h5diff "$work/ref/results.h5" "$work/sig/results.h5" /fields/0_gravity /fields/0_gravity || fail "(b) fields differ"
  # (c) Interrupted in the loading stage (gravity ends at step 4890): the summary's peak (the smoothed
  # load's filter state and the raw maximum are in the checkpoint) equals the uninterrupted run's.
  # A restart that reset the filter would make its first raw sample the "peak" (21.7 against 13.5 kN
  # here).
  rm -rf "$work/refl" "$work/intl"
  run 1 "$mpi" "$case_file" -o "$work/refl" --max-steps 12000 --checkpoint-every 0 > /dev/null || fail "loading reference"
  run 2 "$mpi" "$case_file" -o "$work/intl" --max-steps 12000 --stop-after-steps 9000 > /dev/null 2>&1
  [[ $? == 5 ]] || fail "loading-stage interruption: expected exit 5"
  # The interrupted run reports the peak reached so far (as a failed run does), which can only be
  # below or at the uninterrupted run's.
  "$py" - "$work/refl/summary.json" "$work/intl/summary.json" <<'PY' || fail "(c) interrupted run's summary lacks the peak so far"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
p = b.get("peak_load_kN")
print(f"interrupted at 9000: peak so far {p!r}, uninterrupted {a['peak_load_kN']!r}")
sys.exit(0 if p is not None and 0 < p <= a["peak_load_kN"] else 1)
PY
  run 1 "$mpi" "$case_file" -o "$work/intl" --max-steps 12000 --restart "$work/intl/checkpoint.h5" > /dev/null ||
    fail "restart in the loading stage"
  "$py" - "$work/refl/summary.json" "$work/intl/summary.json" <<'PY' || fail "(c) summary peak differs after a restart in the loading stage"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:3])
keys = ("peak_load_kN", "peak_load_raw_kN", "displacement_at_peak_mm")
diff = [(k, a[k], b[k]) for k in keys if a[k] != b[k]]
print("\n".join(f"{k}: uninterrupted {x!r}, restarted {y!r}" for k, x, y in diff))
sys.exit(1 if diff else 0)
PY
  echo "interrupted 2-rank runs (simulated and real SIGTERM) restart to the uninterrupted histories, bitwise; a restart in the loading stage keeps the summary's peak"
  ;;
xdmf)
  rm -rf "$work/out"
  run 2 "$mpi" "$case_file" -o "$work/out" --max-steps 300 > /dev/null || fail "run"
  "$py" "$src/tests/robust/check_xdmf.py" "$work/out/results.xdmf" || fail "results.xdmf"
  ;;
report)
  rm -rf "$work/out"
  run 2 "$mpi" "$case_file" -o "$work/out" --max-steps 300 > /dev/null || fail "run"
  "$py" "$src/scripts/archdem-report" "$work/out/results.h5" -o "$work/report" || fail "archdem-report"
  for f in load_displacement.png mechanism.png stress.png plastic.png energy.png report.md; do
    [[ -s $work/report/$f ]] || fail "archdem-report did not write $f"
  done
  grep -q "created by the contact model" "$work/report/report.md" || fail "archdem-report: no energy table"
  echo "archdem-report wrote the plots and report.md"
  ;;
impulses)
  # A synthetic run: gravity stage of 1000 steps, then a loading curve rising 10 kN/mm with one
  # single-sample impulse of 3x at 5 mm and one unbalanced-force event; load_impulses.py must count
  # exactly that one sample and that one event (and nothing on the smooth rest).
  mkdir -p "$work/imp"
  "$py" - "$work/imp" <<'PY' || fail "writing the synthetic run"
import json, sys, h5py, numpy as np
d = sys.argv[1]
n = 2000
step = 1000 + 10.0 * np.arange(1, n + 1)
uy = -np.linspace(0.0, 10e-3, n)               # 10 mm of travel
load = 10e3 * (-uy * 1e3) + 1e3                 # N: 1 kN + 10 kN/mm
ratio = np.full(n, 5e-3)
k = int(np.argmin(np.abs(-uy - 5e-3)))
load[k] *= 3.0
ratio[k:k + 5] = 2.0
with h5py.File(d + "/results.h5", "w") as f:
    h = f.create_group("histories")
    for name, v in (("step", step), ("platen_uy", uy), ("platen_reaction", load), ("unbalanced_ratio", ratio)):
        h[name] = v
json.dump({"stages": [{"name": "gravity", "steps": 1000}, {"name": "platen", "steps": n * 10}]},
          open(d + "/summary.json", "w"))
PY
  out=$("$py" "$src/scripts/load_impulses.py" "$work/imp") || fail "load_impulses.py failed"
  echo "$out"
  grep -q " 1 above 1.15x the 1-mm mean (largest 2.9" <<< "$out" || fail "load_impulses.py must find the one impulse"
  grep -q ", 1 events of ratio > 0.5 (first at \[5.0" <<< "$out" || fail "load_impulses.py must find the one event"
  echo "load_impulses.py counts the impulse and the event of a synthetic run"
  ;;
study)
  # The study driver on a short study of the default case (0.3 mm of platen travel): "a" runs; "b"
  # is the same model under another name and borrows a's run (a link, not a second run); "c" differs
  # (half the platen rate) and runs. A second invocation runs nothing; the table lists all three
  # with b's peak equal to a's; the SLURM script has one task per case. Then b gets its own model:
  # its link is dropped, it runs, and a's results are untouched.
  st=$work/st
  rm -rf "$st" "$work/out"
  mkdir -p "$st"
  cat > "$st/short.toml" <<TOML
name = "short"
base = "$src/cases/prestwood/prestwood-default.toml"
[overrides]
"stages.1.max_displacement" = "0.3 mm"
"histories.field_loads" = []
[[cases]]
name = "a"
[[cases]]
name = "b"
[[cases]]
name = "c"
overrides = {"stages.1.velocity_y" = "-0.0005 m/s"}
TOML
  drive() { "$py" "$src/scripts/study.py" "$st/short.toml" --out "$work/out" --bin "$build" --np 1 --no-figures "$@"; }
  drive > "$work/log" 2>&1 || { cat "$work/log"; fail "study run"; }
  s=$work/out/short
  [[ -L $s/b/run && $(readlink "$s/b/run") == ../a/run ]] || fail "b must borrow a's run (a link to ../a/run)"
  [[ -e $s/b/case.h5 || -e $s/b/run.log ]] && fail "b was built or run although a is the same model"
  grep -q "b: same model as short/a: its run is used" "$work/log" || fail "no message for the borrowed run"
  [[ -f $s/c/run/summary.json && ! -L $s/c/run ]] || fail "c (another model) must run on its own"
  a_sum=$(sha256sum < "$s/a/run/summary.json")
  drive > "$work/log2" 2>&1 || fail "second study run"
  [[ $(grep -c "done, skipped" "$work/log2") == 3 ]] || { cat "$work/log2"; fail "a second invocation must skip all three"; }
  "$py" - "$s/short.csv" <<'PY' || fail "table"
import csv, sys
rows = {r["case"]: r for r in csv.DictReader(open(sys.argv[1]))}
assert set(rows) == {"a", "b", "c"}, rows.keys()
assert all(rows[k]["state"] == "done" for k in rows), [rows[k]["state"] for k in rows]
assert rows["a"]["peak_load_kN"] == rows["b"]["peak_load_kN"] != "", (rows["a"]["peak_load_kN"], rows["b"]["peak_load_kN"])
assert rows["c"]["peak_load_kN"] not in ("", rows["a"]["peak_load_kN"]), rows["c"]["peak_load_kN"]
# The energy columns (summary.json "energy_J_per_m"): the platen did work, and the contact model
# created under 1 % of all the work supplied (the default case: about 1e-4 of it; a contact law that
# pumps energy, as one did in the elastic Voronoi fills, makes contacts the largest source).
assert float(rows["a"]["boundary_work_J_per_m"]) > 0, rows["a"]["boundary_work_J_per_m"]
assert abs(float(rows["a"]["contact_generated_share"])) < 0.01, rows["a"]["contact_generated_share"]
PY
  drive --slurm > "$work/log3" 2>&1 || fail "--slurm"
  grep -q "^#SBATCH --array=0-2" "$s/slurm/short.sbatch" || fail "SLURM array of 3 tasks"
  sed -i 's/^name = "b"$/name = "b"\noverrides = {"stages.1.velocity_y" = "-0.002 m\/s"}/' "$st/short.toml"
  drive --only b > "$work/log4" 2>&1 || { cat "$work/log4"; fail "b with its own model"; }
  [[ ! -L $s/b/run && -f $s/b/run/summary.json ]] || fail "b must now run on its own"
  [[ $(sha256sum < "$s/a/run/summary.json") == "$a_sum" && -f $s/a/run/results.h5 ]] || fail "a's results changed"
  # Another engine (a copy of the binaries with one byte appended: other SHA-256, same behaviour):
  # finished runs are stale, skipped with a note, flagged in the table and not restarted; with
  # --rerun-stale they run again and record the new engine.
  [[ -f $s/a/run/engine.json ]] || fail "a's run must record its engine (run/engine.json)"
  eng=$work/engine2
  rm -rf "$eng"; mkdir -p "$eng"
  cp "$build/archdem-build" "$build/archdem-mpi" "$eng/"
  printf '\0' >> "$eng/archdem-mpi"
  drive --bin "$eng" --only a > "$work/log5" 2>&1 || { cat "$work/log5"; fail "study with other binaries"; }
  grep -q "a: done, skipped (made by another engine" "$work/log5" || { cat "$work/log5"; fail "a stale run must be named"; }
  [[ $(sha256sum < "$s/a/run/summary.json") == "$a_sum" ]] || fail "a stale run must be kept without --rerun-stale"
  drive --bin "$eng" --gather > "$work/log6" 2>&1 || fail "gather with other binaries"
  "$py" - "$s/short.csv" <<'PY' || fail "stale runs must be flagged in the table"
import csv, sys
rows = {r["case"]: r for r in csv.DictReader(open(sys.argv[1]))}
assert all(rows[k]["engine_stale"] == "yes" for k in "abc"), [rows[k]["engine_stale"] for k in "abc"]
PY
  old_engine=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["engine"])' "$s/a/run/engine.json")
  drive --bin "$eng" --only a --rerun-stale > "$work/log7" 2>&1 || { cat "$work/log7"; fail "--rerun-stale"; }
  grep -q "a: made by another engine .*discarded (--rerun-stale)" "$work/log7" || { cat "$work/log7"; fail "no discard message"; }
  new_engine=$("$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))["engine"])' "$s/a/run/engine.json")
  [[ -n $new_engine && $new_engine != "$old_engine" && -f $s/a/run/summary.json ]] || fail "a must rerun and record the new engine"
  # An interrupted run of the old engine (c, marked so by hand) is not continued by the new one.
  "$py" - "$s/c/run/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); s["status"] = "interrupted (SIGTERM)"; json.dump(s, open(sys.argv[1], "w"))
PY
  touch "$s/c/run/checkpoint.h5"
  drive --bin "$eng" --only c > "$work/log8" 2>&1 && fail "an interrupted stale run must not count as done"
  grep -q "c: interrupted run of another engine .*not restarted" "$work/log8" || { cat "$work/log8"; fail "no refusal message"; }
  # The table's secant stiffness on a synthetic run: gravity (50 records at rest), then a load of
  # 10 kN/mm + 0.5 kN/mm2 u^2 with a +-3 kN zigzag of chatter: (L(5) - L(1)) / 4 = 10 + 0.5 * 6 = 13 kN/mm.
  "$py" - "$src/scripts" "$work/synthetic" <<'PY' || fail "secant stiffness"
import json, pathlib, sys
import h5py, numpy as np
sys.path.insert(0, sys.argv[1])
import study
d = pathlib.Path(sys.argv[2]); d.mkdir(parents=True, exist_ok=True)
n_g, n = 50, 2000
step = np.arange(1, n_g + n + 1) * 100
u = np.concatenate([np.zeros(n_g), np.linspace(0, 8e-3, n)])  # m, downward travel
kn = 10 * (u * 1e3) + 0.5 * (u * 1e3) ** 2 + 3 * (-1) ** np.arange(n_g + n)
with h5py.File(d / "results.h5", "w") as f:
    h = f.create_group("histories")
    h["step"] = step; h["platen_uy"] = -u - 1e-3; h["platen_reaction"] = kn * 1e3
(d / "summary.json").write_text(json.dumps({"steps": int(step[-1]), "stages": [
    {"name": "gravity", "steps": n_g * 100}, {"name": "platen", "steps": n * 100}]}))
k = study.secant_stiffness(d)
assert k is not None and abs(k - 13.0) < 0.05, k
# The quasi-static columns on a smooth 20 kN/mm curve with one sample at twice the curve at 4 mm and the
# unbalanced-force ratio rising through 0.5 there once: one sample above 1.15x, largest 2x, one event.
q = d.parent / "impulse"; q.mkdir(parents=True, exist_ok=True)
load = 20 * (u * 1e3); ratio = np.full(u.size, 0.01)
i = n_g + int(np.argmin(np.abs(u[n_g:] - 4e-3))); load[i] *= 2; ratio[i - 1:i + 2] = 0.9
with h5py.File(q / "results.h5", "w") as f:
    h = f.create_group("histories")
    h["step"] = step; h["platen_uy"] = -u - 1e-3; h["platen_reaction"] = load * 1e3; h["unbalanced_ratio"] = ratio
(q / "summary.json").write_text((d / "summary.json").read_text())
c = study.quasi_static_columns(q)
assert c["quasi_static"] == "no" and c["samples_above_1_15x"] == 1 and c["ratio_events"] == 1, c
assert abs(c["largest_over_1mm_mean"] - 2.0) < 0.05, c
assert study.quasi_static_columns(d)["quasi_static"] is None  # no ratio history: unknown
# Up to the peak (the loading stage's travel starts at 1 mm here, so the impulse sits at 5 mm): in the
# collapse of a run that peaked at 4 mm, before the peak of one that peaked at 6 mm.
s = json.loads((q / "summary.json").read_text())
for peak_mm, want in ((4.0, "yes"), (6.0, "no")):
    s["displacement_at_peak_mm"] = peak_mm
    (q / "summary.json").write_text(json.dumps(s))
    got = study.quasi_static_columns(q)
    assert got["quasi_static"] == "no" and got["quasi_static_to_peak"] == want, (peak_mm, got)
# The contacts' own energy up to the peak: they make 2 J/m per mm of travel past 3 mm while gravity and
# the platen supply 10 J/m per mm; at a 4 mm peak that is 2 of 40 J/m, whatever comes after it.
travel = u * 1e3 + 1.0
made = 2.0 * np.maximum(0.0, travel - 3.0)
with h5py.File(q / "results.h5", "a") as f:
    h = f["histories"]
    h["energy_contact_strain"] = 0.5 * made; h["energy_contact_slip"] = 0.75 * made
    h["energy_contact_release"] = np.zeros_like(made); h["energy_contact_work"] = 0.25 * made
    h["energy_body_work"] = 2.0 * travel; h["energy_boundary_work"] = 8.0 * travel
s.update(displacement_at_peak_mm=4.0, energy_J_per_m={"from_step": 0})
e = study.energy_to_peak_columns(q, s)
assert abs(e["contact_generated_to_peak_J_per_m"] - 2.0) < 0.02, e
assert abs(e["contact_generated_to_peak_share"] - 0.05) < 0.001, e
assert study.energy_to_peak_columns(q, dict(s, energy_J_per_m={"from_step": 500}))["contact_generated_to_peak_J_per_m"] is None
PY
  echo "study driver: a twin borrows the run, reruns skip, table and SLURM script complete, a changed case runs alone, runs of other binaries are stale, the secant stiffness, the quasi-static columns and the energy up to the peak are right"
  ;;
*) fail "unknown check" ;;
esac
