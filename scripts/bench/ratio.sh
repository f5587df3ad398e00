# The LAMMPS ratio measured so that the host's drifts cancel (docs/performance.md, "How to rerun").
# On a shared host the speed of one core drifts by up to 2x over minutes, which a single LAMMPS run
# followed by a single archdem run turns into a ratio anywhere in 0.8-1.2. Here the two alternate in
# rounds of peer, archdem, archdem, peer (each round's mean is then first-order free of a linear
# drift), and it prints:
#   per round: both rates and their ratio;
#   the median of the round ratios (robust to one disturbed round);
#   the ratio of the best rates (each code's least-disturbed minute: an idle-machine estimate).
# Rates: LAMMPS atom + contact updates per wall second of its timed run (`bench.sh lammps`, 1000
# steps); archdem entity-updates (gridpoints + zones + active contacts) per wall second (archdem-bench).
bench_ratio_usage="ratio [ROUNDS] [STEPS] [VARIANT]"
bench_ratio_about="the LAMMPS ratio in drift-cancelling rounds (default 5, 2000, ep-voronoi-10cm)"

bench_ratio() (
  local rounds=${1:-5} steps=${2:-2000} variant=${3:-ep-voronoi-10cm}
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  "$ARCHDEM_BUILD/archdem-build" "$ARCHDEM_ROOT/cases/prestwood/prestwood-$variant.toml" -o "$work/case.h5" > /dev/null
  archdem_machine
  echo "prestwood-$variant: archdem-bench $steps steps against LAMMPS 1000 steps, $rounds rounds (peer, archdem, archdem, peer)"
  local l1 a1 a2 l2
  : > "$work/rates"
  for r in $(seq "$rounds"); do
    l1=$(bench_lammps 1000 | lammps_rate)
    a1=$(archdem_bench_rate "$work/case.h5" "$steps")
    a2=$(archdem_bench_rate "$work/case.h5" "$steps")
    l2=$(bench_lammps 1000 | lammps_rate)
    echo "$r $l1 $a1 $a2 $l2" >> "$work/rates"
    $ARCHDEM_PYTHON -c "l=($l1+$l2)/2; a=($a1+$a2)/2; print('  round $r: LAMMPS %.3e  archdem %.3e  ratio %.3f' % (l, a, a / l))"
  done
  $ARCHDEM_PYTHON - "$work/rates" <<'PY'
import statistics, sys
rows = [list(map(float, line.split()[1:])) for line in open(sys.argv[1])]
ratios = [((r[1] + r[2]) / 2) / ((r[0] + r[3]) / 2) for r in rows]
best_l = max(max(r[0], r[3]) for r in rows)
best_a = max(max(r[1], r[2]) for r in rows)
print(f"median round ratio {statistics.median(ratios):.3f} (min {min(ratios):.3f}, max {max(ratios):.3f})")
print(f"best rates: LAMMPS {best_l:.3e}, archdem {best_a:.3e}: ratio {best_a / best_l:.3f}")
PY
)
