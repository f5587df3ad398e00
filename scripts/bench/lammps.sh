# The peer: Debian's LAMMPS (GRANULAR package) on a granular packing under gravity with
# Hooke-with-history contacts, 17,600 spheres, one core. Prints atom + contact updates per second:
# STEPS timed steps (default 1000) after 2000 settling steps.
# Installs the `lammps` Debian package when `lmp` is missing (needs root, as on the project machines).
# Last line (machine-readable): "lammps_rate <updates/s wall> <updates/s cpu> <steps/s wall>".
bench_lammps_usage="lammps [STEPS]"
bench_lammps_about="the LAMMPS peer alone (default 1000 timed steps)"

bench_lammps() (
  local steps=${1:-1000}
  if ! command -v lmp > /dev/null; then
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends lammps > /dev/null
  fi
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
  lammps_input > "$work/in.gran"
  cd "$work"
  /usr/bin/time -f "cpu_seconds %U" -o time.txt lmp -in in.gran -var nsteps "$steps" -log log.lammps -screen none
  $ARCHDEM_PYTHON - "$steps" <<'PY'
import re, sys
steps = int(sys.argv[1])
log = open("log.lammps").read()
loops = re.findall(r"Loop time of ([0-9.eE+-]+) on 1 procs for (\d+) steps with (\d+) atoms", log)
wall, n, atoms = float(loops[-1][0]), int(loops[-1][1]), int(loops[-1][2])
# Per-atom contact counts summed (each pair counted at both atoms, the count the ratio of
# docs/performance.md uses), averaged over the thermo lines of the timed run.
runs = log.split("Loop time")
rows = re.findall(r"^\s+(\d+)\s+(\d+)\s+([0-9.eE+-]+)\s*$", runs[-2], re.M)
contacts = sum(float(r[2]) for r in rows) / len(rows)
cpu_total = float(open("time.txt").read().split()[-1])
settle_wall = float(loops[0][0])
cpu = cpu_total * wall / (wall + settle_wall)  # the timed run's share of the CPU time
rate = (atoms + contacts) * n / wall
print(f"LAMMPS gran/hooke/history: {atoms} atoms, {contacts:.0f} contacts (per-atom counts summed; pairs = half)")
print(f"  {n} steps in {wall:.3f} s wall: {n / wall:.1f} steps/s; atom+contact updates/s {rate:.3e} wall, "
      f"{(atoms + contacts) * n / cpu:.3e} per cpu-second")
print(f"lammps_rate {rate:.6e} {(atoms + contacts) * n / cpu:.6e} {n / wall:.3f}")
PY
)

# The granular packing, in LAMMPS input.
lammps_input() {
  cat <<'LMP'
# 40 x 40 x 11 monodisperse spheres (d = 1, m = 1) on a simple-cubic lattice of spacing 1.05 in a
# periodic box, dropped under gravity onto a frictional granular wall; Hooke with shear history.
units        lj
atom_style   sphere
boundary     p p fm
newton       off
comm_modify  vel yes
region       box block 0 42 0 42 0 40 units box
create_box   1 box
lattice      sc 0.8638376
region       fill block 0 42 0 42 1.0 12.5 units box
create_atoms 1 region fill
set          type 1 diameter 1.0 density 1.9099
velocity     all create 0.1 4928459 loop geom
pair_style   gran/hooke/history 2000.0 NULL 50.0 NULL 0.5 0
pair_coeff   * *
neighbor     0.2 bin
neigh_modify delay 0
timestep     0.001
fix          1 all nve/sphere
fix          2 all gravity 1.0 vector 0 0 -1
fix          zlower all wall/gran hooke/history 2000.0 NULL 50.0 NULL 0.5 0 zplane 0.0 2000.0
compute      nc all contact/atom
compute      ncsum all reduce sum c_nc
thermo_style custom step atoms c_ncsum
thermo_modify norm no
thermo       500
run          2000
run          ${nsteps}
LMP
}
