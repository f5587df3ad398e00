#!/usr/bin/env bash
# Throughput benchmark of issue 6 (docs/performance.md): fixed Prestwood variants for a fixed number of
# steps. For each variant:
#   np 1, archdem-bench: per-kernel entity-updates/s, total entity-updates/s/core, steps/s, bytes/zone;
#   np 1 and 2, archdem-mpi: steps/s and entity-updates/s/core from rank 0's phase timers
#   (summary.json "phase_seconds"), communication share (halo + reductions), peak RSS per zone (sum
#   over ranks); results of np 2 h5diff'ed against np 1 (must be identical).
# Then the peer (scripts/bench_lammps.sh) and the ratio. Wall figures on a shared machine are noisy.
# usage: scripts/bench.sh [STEPS] [VARIANT...]   (default 2000 steps; default, mc-block, ep-voronoi-10cm)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
source "$here/common.sh"
steps=${1:-2000}
shift $(( $# >= 1 ? 1 : 0 ))
variants=("$@")
[ ${#variants[@]} -eq 0 ] && variants=(default mc-block ep-voronoi-10cm)
bin=${ARCHDEM_BIN:-$here/../build}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
py=$ARCHDEM_PYTHON
archdem_machine
best=0
for v in "${variants[@]}"; do
  toml=$here/../cases/prestwood/prestwood-$v.toml
  h5=$work/$v.h5
  "$bin/archdem-build" "$toml" -o "$h5" > /dev/null
  echo "== prestwood-$v, $steps steps"
  "$bin/archdem-bench" "$h5" "$steps" | sed 1d
  for np in 1 2; do
    out=$work/$v-np$np
    mpiexec -n "$np" --oversubscribe /usr/bin/time -f "rss_kb %M" -o "$out.rss.%q{OMPI_COMM_WORLD_RANK}" \
      "$bin/archdem-mpi" "$h5" -o "$out" --max-steps "$steps" --checkpoint-every 0 > "$out.log" 2>&1 ||
      { echo "archdem-mpi np $np failed:"; tail -5 "$out.log"; exit 1; }
    same=""
    if [ "$np" != 1 ]; then
      if h5diff -q "$work/$v-np1/results.h5" "$out/results.h5" > /dev/null; then same=", identical to np 1"; else same=", DIFFERENT from np 1"; fi
    fi
    $py - "$out/summary.json" "$np" "$same" "$out".rss.* <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); np = int(sys.argv[2]); same = sys.argv[3]
p = s["phase_seconds"]; t = sum(p.values()); steps = s["steps"]
ent = s["gridpoints"] + s["zones"] + s["contacts"]
comm = (p.get("halo-forward", 0) + p.get("reductions", 0)) / t
rss = sum(int(open(f).read().split()[-1]) for f in sys.argv[4:]) * 1024
print(f"  archdem-mpi np {np}: {steps / t:.1f} steps/s, entity-updates/s/core {ent * steps / t / np:.3e}, "
      f"communication share {100 * comm:.1f}%, peak RSS {rss / s['zones']:.0f} B/zone (all ranks){same}")
PY
  done
done
echo "== peer"
lmp_out=$("$here/bench_lammps.sh" 1000)
echo "$lmp_out" | grep -v '^lammps_rate'
lmp_rate=$(echo "$lmp_out" | lammps_rate)
echo "(compare the np 1 entity-updates/s/core above with the LAMMPS wall rate $lmp_rate; ratio per variant:)"
for v in "${variants[@]}"; do
  r=$(archdem_bench_rate "$bin" "$work/$v.h5" "$steps")
  $py -c "print('  prestwood-$v: %.3e / %.3e = %.2f' % ($r, $lmp_rate, $r / $lmp_rate))"
done
