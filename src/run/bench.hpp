#pragma once
// archdem-bench: single-core throughput of the full explicit step (docs/performance.md). Prints
// figures; asserts nothing. Per kernel: entity-updates/s of that kernel alone (zones / zone time,
// contacts / contact time, gridpoints / integration time); total: (gridpoints + zones + contacts) x
// steps / step time. Memory: peak resident set (getrusage) and the bytes held by the model's
// containers, both per zone.
#include <string>

#include "archdem/case.hpp"

namespace archdem {

// Runs `steps` steps of the first stage of `c` (its stop criteria off, after a warm-up) on one core
// and prints the figures under `label`.
void bench_case(const std::string& label, CaseSpec& c, int steps);

// The first stage of a case file: the header line, then bench_case. Returns the exit status (1 with
// the error on stderr when the case cannot be read).
int bench_case_file(const std::string& path, int steps);

}  // namespace archdem
