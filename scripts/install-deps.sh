#!/usr/bin/env bash
# Installs, from Debian 12's packages, exactly what archdem's build, tests and plotting scripts need.
# Idempotent: packages already present are not reinstalled and apt is not touched at all.
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config           # compiler and build system
  openmpi-bin libopenmpi-dev                 # MPI runtime and headers
  libhdf5-openmpi-dev hdf5-tools             # parallel HDF5 (Open MPI flavour), h5dump/h5diff
  libmetis-dev                               # graph partitioning
  libeigen3-dev                              # small dense linear algebra (principal stresses)
  libcgal-dev libgmp-dev libmpfr-dev         # Voronoi, polygon Booleans, constrained Delaunay meshing
  libtomlplusplus-dev                        # TOML parser for case descriptions (with line numbers)
  libgtest-dev googletest                    # unit tests
  python3-h5py python3-numpy python3-matplotlib   # plotting and report scripts (/usr/bin/python3)
  clang libclang-rt-14-dev                   # sanitizer + libFuzzer build (scripts/test-sanitize.sh)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#PACKAGES[@]} packages already installed"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[[ $(id -u) -ne 0 ]] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
