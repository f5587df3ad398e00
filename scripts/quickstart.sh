#!/usr/bin/env bash
# Installs what is needed, builds, and runs the default Prestwood case on 2 ranks end to end.
set -euo pipefail
source "$(dirname "$0")/common.sh"
archdem_build
out=$ARCHDEM_ROOT/out
mkdir -p "$out"
"$ARCHDEM_BUILD/archdem-build" "$ARCHDEM_ROOT/cases/prestwood/prestwood-default.toml" -o "$out/prestwood-default.h5"
mpirun -np 2 "$ARCHDEM_BUILD/archdem-mpi" "$out/prestwood-default.h5" -o "$out/prestwood-default"
if [[ -x $ARCHDEM_ROOT/scripts/archdem-report ]]; then
  "$ARCHDEM_ROOT/scripts/archdem-report" "$out/prestwood-default/results.h5" || true
fi
echo "results in $out/prestwood-default"
