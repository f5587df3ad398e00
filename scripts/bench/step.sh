# Throughput (docs/performance.md): fixed Prestwood variants for a fixed number of steps. For each variant:
#   np 1, archdem-bench: per-kernel entity-updates/s, total entity-updates/s/core, steps/s, bytes/zone;
#   np 1 and 2, archdem-mpi: steps/s and entity-updates/s/core from rank 0's phase timers
#   (summary.json "phase_seconds"), communication share (halo + reductions), peak RSS per zone (sum
#   over ranks); results of np 2 h5diff'ed against np 1 (must be identical).
# Then the peer (`bench.sh lammps 1000`) and the ratio of each variant's rate to the peer's.
bench_step_usage="step [STEPS] [VARIANT...]"
bench_step_about="throughput (default 2000 steps; default, mc-block, ep-voronoi-10cm)"

bench_step() (
  local steps=${1:-2000}
  shift $(($# >= 1 ? 1 : 0))
  local variants=("$@")
  [ ${#variants[@]} -eq 0 ] && variants=(default mc-block ep-voronoi-10cm)
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  archdem_machine
  for v in "${variants[@]}"; do
    "$ARCHDEM_BUILD/archdem-build" "$ARCHDEM_ROOT/cases/prestwood/prestwood-$v.toml" -o "$work/$v.h5" > /dev/null
    echo "== prestwood-$v, $steps steps"
    "$ARCHDEM_BUILD/archdem-bench" "$work/$v.h5" "$steps" | sed 1d
    for np in 1 2; do step_mpi_run "$work" "$v" "$np" "$steps"; done
  done
  echo "== peer"
  local lmp_out lmp_rate r
  lmp_out=$(bench_lammps 1000)
  echo "$lmp_out" | grep -v '^lammps_rate'
  lmp_rate=$(echo "$lmp_out" | lammps_rate)
  echo "(compare the np 1 entity-updates/s/core above with the LAMMPS wall rate $lmp_rate; ratio per variant:)"
  for v in "${variants[@]}"; do
    r=$(archdem_bench_rate "$work/$v.h5" "$steps")
    $ARCHDEM_PYTHON -c "print('  prestwood-$v: %.3e / %.3e = %.2f' % ($r, $lmp_rate, $r / $lmp_rate))"
  done
)

# One archdem-mpi run of variant V on NP ranks and its line: step_mpi_run WORK V NP STEPS.
step_mpi_run() {
  local work=$1 v=$2 np=$3 steps=$4
  local out=$work/$v-np$np same=""
  mpiexec -n "$np" --oversubscribe /usr/bin/time -f "rss_kb %M" -o "$out.rss.%q{OMPI_COMM_WORLD_RANK}" \
    "$ARCHDEM_BUILD/archdem-mpi" "$work/$v.h5" -o "$out" --max-steps "$steps" --checkpoint-every 0 > "$out.log" 2>&1 ||
    { echo "archdem-mpi np $np failed:"; tail -5 "$out.log"; exit 1; }
  if [ "$np" != 1 ]; then
    if h5diff -q "$work/$v-np1/results.h5" "$out/results.h5" > /dev/null; then same=", identical to np 1"; else same=", DIFFERENT from np 1"; fi
  fi
  $ARCHDEM_PYTHON - "$out/summary.json" "$np" "$same" "$out".rss.* <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); np = int(sys.argv[2]); same = sys.argv[3]
p = s["phase_seconds"]; t = sum(p.values()); steps = s["steps"]
ent = s["gridpoints"] + s["zones"] + s["contacts"]
comm = (p.get("halo-forward", 0) + p.get("reductions", 0)) / t
rss = sum(int(open(f).read().split()[-1]) for f in sys.argv[4:]) * 1024
print(f"  archdem-mpi np {np}: {steps / t:.1f} steps/s, entity-updates/s/core {ent * steps / t / np:.3e}, "
      f"communication share {100 * comm:.1f}%, peak RSS {rss / s['zones']:.0f} B/zone (all ranks){same}")
PY
}
