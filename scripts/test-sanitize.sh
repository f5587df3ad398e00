#!/usr/bin/env bash
# Second build with clang, AddressSanitizer + UndefinedBehaviorSanitizer and libFuzzer
# (ARCHDEM_SANITIZE=ON, ARCHDEM_FUZZ=ON): runs the unit tests under the sanitizers and each fuzz
# target for ARCHDEM_FUZZ_SECONDS (default 30) from its corpus. docs/robustness.md.
set -euo pipefail
source "$(dirname "$0")/common.sh"
bash "$ARCHDEM_ROOT/scripts/install-deps.sh"
B=${ARCHDEM_SANITIZE_BUILD:-$ARCHDEM_ROOT/build-sanitize}
# -O1: sanitizer builds of the CGAL sources take most of the time at -O2, and -O1 keeps stack
# traces exact while running the tests and the fuzzers fast enough.
cmake -S "$ARCHDEM_ROOT" -B "$B" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" \
  -DARCHDEM_SANITIZE=ON -DARCHDEM_FUZZ=ON -DARCHDEM_FUZZ_SECONDS="${ARCHDEM_FUZZ_SECONDS:-30}"
cmake --build "$B" -j"$(nproc)" --target archdem_unit_tests fuzz_case_file fuzz_description
# Leak checking stays on for the unit tests; UBSan findings abort (-fno-sanitize-recover).
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# FieldLoads.ArchdemMpiWritesAGroupAtEachLoadReached runs the archdem-mpi executable, which this build
# does not make (under ASan, Open MPI's plugins report leaks at MPI_Finalize); it runs in the main suite.
ctest --test-dir "$B" -L unit --output-on-failure -j2 --timeout 600 -E 'FieldLoads\.ArchdemMpiWritesAGroupAtEachLoadReached'
ctest --test-dir "$B" -L fuzz --output-on-failure --timeout 900
