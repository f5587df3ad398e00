#!/usr/bin/env bash
# Installs what is needed, builds, and runs every test (unit, verification, mpi, regression, robust),
# then the sanitizer + fuzz build (scripts/test-sanitize.sh; skip with ARCHDEM_SKIP_SANITIZE=1).
set -euo pipefail
source "$(dirname "$0")/common.sh"
archdem_build
ctest --test-dir "$ARCHDEM_BUILD" --output-on-failure -j2 --timeout 1800
if [[ ${ARCHDEM_SKIP_SANITIZE:-0} != 1 ]]; then
  bash "$ARCHDEM_ROOT/scripts/test-sanitize.sh"
fi
