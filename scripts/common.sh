# Shared by the scripts: where things are, and Open MPI settings for running as root in containers.
ARCHDEM_ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
# The build folder, with archdem-build, archdem-mpi and archdem-bench: the one setting for every script.
ARCHDEM_BUILD=${ARCHDEM_BUILD:-$ARCHDEM_ROOT/build}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# Containers often forbid the cross-memory-attach single copy of Open MPI's shared-memory transport.
export OMPI_MCA_btl_vader_single_copy_mechanism=none
# Debian's python3 has h5py/numpy/matplotlib; another python3 may be first on PATH.
ARCHDEM_PYTHON=/usr/bin/python3
archdem_build() {
  bash "$ARCHDEM_ROOT/scripts/install-deps.sh"
  cmake -S "$ARCHDEM_ROOT" -B "$ARCHDEM_BUILD" -DCMAKE_BUILD_TYPE=Release
  cmake --build "$ARCHDEM_BUILD" -j"$(nproc)"
}
# The benchmarks' figures, read off the tools' output (scripts/bench.sh):
# the first line, what ran them;
archdem_machine() {
  echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), load $(cut -d' ' -f1-3 /proc/loadavg)"
}
# archdem-bench's total entity-updates/s/core: archdem_bench_rate CASE.h5 STEPS;
archdem_bench_rate() { "$ARCHDEM_BUILD/archdem-bench" "$1" "$2" | awk '/entity-updates\/s\/core/ {print $NF}'; }
# the LAMMPS wall rate in `bench.sh lammps`'s output, read on stdin.
lammps_rate() { awk '/^lammps_rate/ {print $2}'; }
