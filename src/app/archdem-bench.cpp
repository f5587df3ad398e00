// archdem-bench: single-core throughput of the full explicit step (docs/performance.md); the bench
// itself is in src/run/bench.hpp.
//   archdem-bench [STEPS]                 synthetic brick walls of deformable blocks in contact
//   archdem-bench CASE.h5 [STEPS]         the first stage of a case file (e.g. a Prestwood variant)
#include <cstdio>
#include <cstdlib>
#include <string>

#include "archdem/synthetic.hpp"
#include "run/bench.hpp"

int main(int argc, char** argv) {
  if (argc > 1 && std::string(argv[1]).ends_with(".h5"))
    return archdem::bench_case_file(argv[1], argc > 2 ? std::atoi(argv[2]) : 5000);
  const int steps = argc > 1 ? std::atoi(argv[1]) : 2000;
  std::printf("archdem-bench %s: one core, %d steps per model\n", ARCHDEM_VERSION, steps);
  archdem::CaseSpec small = archdem::brick_wall_case(20, 20, 4, 2);
  archdem::bench_case("wall 20x20 bricks (4x2 cells each)", small, steps);
  archdem::CaseSpec large = archdem::brick_wall_case(60, 60, 4, 2);
  archdem::bench_case("wall 60x60 bricks (4x2 cells each)", large, steps / 4);
  return 0;
}
