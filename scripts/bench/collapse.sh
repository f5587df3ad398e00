# Time to collapse: runs a Prestwood description (or a case file) through all its stages on NP ranks
# (default 2) and prints the wall time, the steps, steps/s and the peak load (from summary.json), then
# each stage's steps and stop reason. OUTDIR keeps the run's output (default: a temporary folder).
# Example: scripts/bench.sh collapse cases/prestwood/prestwood-ep-voronoi-10cm.toml 2
bench_collapse_usage="collapse DESCRIPTION.toml|CASE.h5 [NP] [OUTDIR]"
bench_collapse_about="time to collapse (default np 2)"

bench_collapse() (
  local input=${1:?usage: bench.sh $bench_collapse_usage}
  local np=${2:-2}
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  local out=${3:-$work/out}
  local case_file=$input
  if [[ $input == *.toml ]]; then
    case_file=$work/case.h5
    "$ARCHDEM_BUILD/archdem-build" "$input" -o "$case_file" > /dev/null
  fi
  local t0 t1
  t0=$(date +%s.%N)
  mpiexec -n "$np" --oversubscribe "$ARCHDEM_BUILD/archdem-mpi" "$case_file" -o "$out" > "$work/run.log" 2>&1 ||
    { echo "run failed:"; tail -5 "$work/run.log"; exit 1; }
  t1=$(date +%s.%N)
  $ARCHDEM_PYTHON - "$out/summary.json" "$t0" "$t1" "$np" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); wall = float(sys.argv[3]) - float(sys.argv[2])
print(f"{s['case']} on {sys.argv[4]} rank(s): {wall:.1f} s wall ({wall / 60:.1f} min) incl. start-up and output, "
      f"{s['steps']} steps, {s['steps'] / s['wall_time_s']:.0f} steps/s, peak load {s['peak_load_kN']} kN at "
      f"{s['displacement_at_peak_mm']} mm, status {s['status']}")
for st in s["stages"]:
    print(f"  stage {st['name']}: {st['steps']} steps, {st['stop_reason']}")
PY
)
