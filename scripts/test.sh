#!/usr/bin/env bash
# Installs what is needed, builds, and runs every test (unit, verification, mpi, regression).
set -euo pipefail
source "$(dirname "$0")/common.sh"
archdem_build
ctest --test-dir "$ARCHDEM_BUILD" --output-on-failure -j2 --timeout 1800
