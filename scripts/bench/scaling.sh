# Strong scaling of archdem-mpi on one case: steps/s at np = 1 and 2 (or the rank counts given), the
# parallel efficiency, and the communication share (halo exchanges both ways + reductions phase time
# over the total, as in `step`).
# Results must be identical across rank counts: each run is h5diff'ed against the first.
bench_scaling_usage="scaling CASE.h5 [STEPS] [NP...]"
bench_scaling_about="strong scaling (default 5000 steps, np 1 2)"

bench_scaling() (
  local case_file=${1:?usage: bench.sh $bench_scaling_usage}
  local steps=${2:-5000}
  shift $(($# >= 2 ? 2 : 1))
  local nps=("$@")
  [ ${#nps[@]} -eq 0 ] && nps=(1 2)
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  printf "%4s %10s %10s %10s %10s %s\n" np wall_s steps/s efficiency comm_share identical
  local base="" out wall comm same
  for np in "${nps[@]}"; do
    out=$work/np$np
    mpiexec -n "$np" --oversubscribe "$ARCHDEM_BUILD/archdem-mpi" "$case_file" -o "$out" --max-steps "$steps" > "$out.log" 2>&1 ||
      { echo "run at np=$np failed, see:"; tail -5 "$out.log"; exit 1; }
    read -r wall comm < <($ARCHDEM_PYTHON - "$out/summary.json" <<'PY'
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
    $ARCHDEM_PYTHON -c "w=$wall; b=$base; n=$np; n0=${nps[0]}; print('%4d %10.3f %10.1f %10.2f %10.2f %s' % (n, w, $steps / w, b * n0 / (w * n), $comm, '$same'))"
  done
)
