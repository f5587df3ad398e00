#include "run/bench.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

#include "archdem/case_file.hpp"
#include "archdem/kernels.hpp"
#include "archdem/solver.hpp"

namespace archdem {

namespace {

template <class T>
double bytes(const std::vector<T>& v) {
  return double(v.capacity() * sizeof(T));
}

// Bytes held by the model's arrays (capacity, not size: what is really allocated).
double model_bytes(const Model& m) {
  const Gridpoints& p = m.gp;
  double b = bytes(p.gid) + bytes(p.x) + bytes(p.y) + bytes(p.x0) + bytes(p.y0) + bytes(p.ux) + bytes(p.uy) +
             bytes(p.vx) + bytes(p.vy) + bytes(p.mass) + bytes(p.fx) + bytes(p.fy) + bytes(p.fx_load) +
             bytes(p.fy_load) + bytes(p.fix) + bytes(p.vx_fix) + bytes(p.vy_fix) + bytes(p.rx) + bytes(p.ry) +
             bytes(p.block);
  const Zones& z = m.zones;
  b += bytes(z.gid) + bytes(z.gp) + bytes(z.material) + bytes(z.block) + bytes(z.sxx) + bytes(z.syy) +
       bytes(z.sxy) + bytes(z.szz) + bytes(z.state) + bytes(z.area0);
  const Blocks& k = m.blocks;
  b += bytes(k.gid) + bytes(k.kind) + bytes(k.material) + bytes(k.ring_offset) + bytes(k.ring_gp) +
       bytes(k.zone_offset) + bytes(k.zone_list) + bytes(k.ring_pos);
  // Contacts through THE field list (model.hpp), so a new per-contact field is counted without an edit here.
  for_each_contact_field(m.contacts, [&](const char*, const auto& v, FieldRole) { b += bytes(v); });
  // The solver's per-gridpoint work arrays (masses, stiffness, previous forces, ...): 12 doubles + mask.
  b += double(p.size()) * (12 * sizeof(double) + 1);
  return b;
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec) + double(u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_stime.tv_usec);
}

double max_rss_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) * 1024.0;  // Linux: kilobytes
}

// The timed part of a bench: wall and CPU time and each phase's share.
struct BenchTiming {
  double wall = 0, cpu = 0;
  std::array<double, kPhaseCount> phases{};
};

// A warm-up of up to 200 steps, then `steps` timed steps of the first stage with its criteria off.
BenchTiming time_first_stage(Solver& solver, const CaseSpec& c, int steps) {
  StageSpec s = c.stages[0];
  s.ratio_tolerance = 0;  // run the full budget
  s.load_drop = 0;
  s.max_displacement = 0;
  s.max_steps = std::min(200, steps);
  solver.run_stage(s);
  const auto before = solver.phase_seconds();
  s.max_steps = steps;
  BenchTiming t;
  const double cpu0 = cpu_seconds();
  const auto t0 = std::chrono::steady_clock::now();
  solver.run_stage(s);
  t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  t.cpu = cpu_seconds() - cpu0;
  for (int p = 0; p < kPhaseCount; ++p) t.phases[p] = solver.phase_seconds()[p] - before[p];
  return t;
}

// What a target step costs in inertia: m_i' = m_i max(1, (T / dt_i)^2). The added share of the total
// mass is what moves the structure's periods (by about sqrt(m'/m) where the mass is added).
void print_density_scaling(const std::vector<double>& mass, const std::vector<double>& k, double timestep_factor) {
  std::printf("  density scaling to T: added inertial mass (share of the total), gridpoints scaled:");
  for (double target : {9e-6, 1.35e-5, 1.8e-5, 2.7e-5, 3.6e-5}) {
    double total = 0, added = 0;
    std::size_t scaled = 0;
    for (std::size_t i = 0; i < mass.size(); ++i) {
      total += mass[i];
      if (!(k[i] > 0 && mass[i] > 0)) continue;
      const double dti = 2.0 * timestep_factor * std::sqrt(mass[i] / k[i]);
      if (dti < target) {
        added += mass[i] * ((target / dti) * (target / dti) - 1.0);
        ++scaled;
      }
    }
    std::printf("  %.2g s: %.2f%%, %.1f%%", target, 100.0 * added / total, 100.0 * double(scaled) / double(mass.size()));
  }
  std::printf("\n");
}

// Per-gridpoint stable steps 2 f sqrt(m_i / k_i) with real masses: how many gridpoints set the step
// (what density scaling to a target step would change, docs/theory.md "Density scaling").
void print_stable_steps(const CaseSpec& c) {
  const Model& m = c.model;
  std::vector<double> mass(m.gp.size()), k(m.gp.size(), 0.0);
  lumped_masses(m, mass);
  nodal_stiffness_zones(m, k);
  nodal_stiffness_contacts(m, k);
  std::vector<double> dts;
  for (std::size_t i = 0; i < mass.size(); ++i)
    if (k[i] > 0 && mass[i] > 0) dts.push_back(2.0 * c.params.timestep_factor * std::sqrt(mass[i] / k[i]));
  std::sort(dts.begin(), dts.end());
  auto q = [&](double f) { return dts[std::min(dts.size() - 1, std::size_t(f * double(dts.size())))]; };
  std::printf("  per-gridpoint stable step (real masses): min %.3e  1%% %.3e  5%% %.3e  10%% %.3e  median %.3e s;"
              " density_scaling = %g\n", dts.front(), q(0.01), q(0.05), q(0.10), q(0.5), c.params.density_scaling);
  print_density_scaling(mass, k, c.params.timestep_factor);
}

void print_throughput(const std::string& label, const Model& m, double dt, const BenchTiming& t, int steps) {
  const double ngp = double(m.gp.size()), nz = double(m.zones.size()), nc = double(m.contacts.size());
  const auto& ph = t.phases;
  std::printf("%s: %zu gridpoints, %zu zones, %zu contacts, %zu block-boundary vertices, time step %.3e s\n",
              label.c_str(), m.gp.size(), m.zones.size(), m.contacts.size(), m.blocks.ring_gp.size(), dt);
  std::printf("  %d steps in %.3f s: %.1f steps/s\n", steps, t.wall, steps / t.wall);
  std::printf("  per kernel (entity-updates/s of the kernel's own time): zones %.3e  contacts %.3e  "
              "gridpoints (integrate + body forces) %.3e\n",
              nz * steps / ph[kPhaseZones], nc * steps / ph[kPhaseContacts], ngp * steps / ph[kPhaseIntegrate]);
  std::printf("  entity-updates/s/core (gridpoints + zones + contacts) %.3e\n", (ngp + nz + nc) * steps / t.wall);
  // On a shared machine the process does not get a whole core: CPU time is the steadier measure.
  std::printf("  entity-updates per cpu-second %.3e (%.3f s cpu of %.3f s wall)\n", (ngp + nz + nc) * steps / t.cpu,
              t.cpu, t.wall);
  std::printf("  phases:");
  for (int p = 0; p < kPhaseCount; ++p)
    if (ph[p] > 0) std::printf(" %s %.1f%%", phase_name(p), 100.0 * ph[p] / t.wall);
  std::printf("\n  memory: containers %.0f B/zone, peak RSS %.0f B/zone (RSS includes the program and libraries)\n",
              model_bytes(m) / nz, max_rss_bytes() / nz);
}

}  // namespace

void bench_case(const std::string& label, CaseSpec& c, int steps) {
  SerialCommunicator comm;
  Solver solver(c, comm);
  const BenchTiming t = time_first_stage(solver, c, steps);
  print_stable_steps(c);
  print_throughput(label, c.model, solver.dt(), t, steps);
}

int bench_case_file(const std::string& path, int steps) {
  std::printf("archdem-bench %s: one core, %d steps\n", ARCHDEM_VERSION, steps);
  try {
    CaseSpec c = read_case(path);
    bench_case(c.model.name.empty() ? path : c.model.name, c, steps);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "archdem-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace archdem
