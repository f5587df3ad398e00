#!/usr/bin/env bash
# Time to collapse (issue 6): runs a Prestwood description (or a case file) through all its stages on
# NP ranks and prints the wall time, the steps, steps/s and the peak load (from summary.json).
# usage: scripts/bench_collapse.sh DESCRIPTION.toml|CASE.h5 [NP] [OUTDIR]     (default np 2)
# Example: scripts/bench_collapse.sh cases/prestwood/prestwood-ep-voronoi-10cm.toml 2
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
input=${1:?usage: bench_collapse.sh DESCRIPTION.toml|CASE.h5 [NP] [OUTDIR]}
np=${2:-2}
bin=${ARCHDEM_BIN:-$here/../build}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
work=$(mktemp -d)
out=${3:-$work/out}
case_file=$input
if [[ $input == *.toml ]]; then
  case_file=$work/case.h5
  "$bin/archdem-build" "$input" -o "$case_file" > /dev/null
fi
t0=$(date +%s.%N)
mpiexec -n "$np" --oversubscribe "$bin/archdem-mpi" "$case_file" -o "$out" > "$work/run.log" 2>&1 ||
  { echo "run failed:"; tail -5 "$work/run.log"; exit 1; }
t1=$(date +%s.%N)
/usr/bin/python3 - "$out/summary.json" "$t0" "$t1" "$np" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); wall = float(sys.argv[3]) - float(sys.argv[2])
print(f"{s['case']} on {sys.argv[4]} rank(s): {wall:.1f} s wall ({wall / 60:.1f} min) incl. start-up and output, "
      f"{s['steps']} steps, {s['steps'] / s['wall_time_s']:.0f} steps/s, peak load {s['peak_load_kN']} kN at "
      f"{s['displacement_at_peak_mm']} mm, status {s['status']}")
for st in s["stages"]:
    print(f"  stage {st['name']}: {st['steps']} steps, {st['stop_reason']}")
PY
rm -rf "$work"
