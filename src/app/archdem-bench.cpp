// archdem-bench: single-core throughput of the full explicit step on synthetic brick walls of
// deformable blocks in contact (docs/performance.md). Prints figures; asserts nothing.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "archdem/solver.hpp"
#include "archdem/synthetic.hpp"

using namespace archdem;

static void run(int nx, int ny, int mx, int my, int steps) {
  CaseSpec c = brick_wall_case(nx, ny, mx, my);
  SerialCommunicator comm;
  Solver solver(c, comm);
  StageSpec s = c.stages[0];
  s.ratio_tolerance = 0;  // run the full budget
  s.max_steps = 200;      // warm-up
  solver.run_stage(s);
  const auto before = solver.phase_seconds();
  s.max_steps = steps;
  const auto t0 = std::chrono::steady_clock::now();
  solver.run_stage(s);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const Model& m = c.model;
  const double ngp = double(m.gp.size()), nz = double(m.zones.size()), nc = double(m.contacts.size());
  const auto& after = solver.phase_seconds();
  std::printf("wall %dx%d bricks (%dx%d cells each): %zu gridpoints, %zu zones, %zu contacts\n", nx, ny, mx, my,
              m.gp.size(), m.zones.size(), m.contacts.size());
  std::printf("  %d steps in %.3f s: %.1f steps/s\n", steps, wall, steps / wall);
  std::printf("  gridpoint-updates/s %.3e  zone-updates/s %.3e  contact-updates/s %.3e\n", ngp * steps / wall,
              nz * steps / wall, nc * steps / wall);
  std::printf("  entity-updates/s/core (gridpoints + zones + contacts) %.3e\n", (ngp + nz + nc) * steps / wall);
  std::printf("  phases:");
  for (int p = 0; p < kPhaseCount; ++p)
    if (after[p] - before[p] > 0) std::printf(" %s %.1f%%", phase_name(p), 100.0 * (after[p] - before[p]) / wall);
  std::printf("\n");
}

int main(int argc, char** argv) {
  const int steps = argc > 1 ? std::atoi(argv[1]) : 2000;
  std::printf("archdem-bench %s: one core, %d steps per model\n", ARCHDEM_VERSION, steps);
  run(20, 20, 4, 2, steps);
  run(60, 60, 4, 2, steps / 4);
  return 0;
}
