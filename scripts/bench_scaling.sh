#!/usr/bin/env bash
# Strong scaling of archdem-mpi on one case: steps/s at np = 1 and 2 (or the rank counts given), the
# parallel efficiency, and the communication share (halo + reductions phase time over the total).
# usage: scripts/bench_scaling.sh CASE.h5 [STEPS] [NP...]     (default 5000 steps, np 1 2)
# Results must be identical across rank counts: the script also h5diffs them against np = 1.
set -euo pipefail
case_file=${1:?usage: bench_scaling.sh CASE.h5 [STEPS] [NP...]}
steps=${2:-5000}
shift $(( $# >= 2 ? 2 : 1 ))
nps=("$@")
[ ${#nps[@]} -eq 0 ] && nps=(1 2)
bin=${ARCHDEM_BIN:-$(dirname "$0")/../build}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
printf "%4s %10s %10s %10s %10s %s\n" np wall_s steps/s efficiency comm_share identical
base=""
for np in "${nps[@]}"; do
  out=$work/np$np
  mpiexec -n "$np" --oversubscribe "$bin/archdem-mpi" "$case_file" -o "$out" --max-steps "$steps" > "$out.log" 2>&1 ||
    { echo "run at np=$np failed, see:"; tail -5 "$out.log"; exit 1; }
  read -r wall comm < <($py - "$out/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
p = s["phase_seconds"]
total = sum(p.values())
comm = (p.get("halo-forward", 0) + p.get("reductions", 0)) / total if total > 0 else 0
print(s["wall_time_s"], comm)
PY
)
  [ -z "$base" ] && base=$wall
  same=yes
  if [ "$np" != "${nps[0]}" ]; then h5diff -q "$work/np${nps[0]}/results.h5" "$out/results.h5" > /dev/null || same=NO; fi
  $py -c "w=$wall; b=$base; n=$np; n0=${nps[0]}; print('%4d %10.3f %10.1f %10.2f %10.2f %s' % (n, w, $steps / w, b * n0 / (w * n), $comm, '$same'))"
done
