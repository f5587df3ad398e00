// Verification 9: density (mass) scaling does not change a quasi-static collapse load. A bare voussoir
// ring (the ring of a masonry arch bridge without fill, coarsened: 16 voussoirs, t/R = 0.2) is brought
// to equilibrium under self-weight and then pushed down at quarter span by a prescribed velocity until
// the load has dropped past its peak (four-hinge mechanism). The run with real masses and the run with
// the inertial masses scaled so that the time step doubles (every gridpoint is scaled: the strongest
// use) must give the same peak load within 2% (docs/theory.md, "Density scaling").
#include <gtest/gtest.h>

#include <cmath>

#include "support.hpp"

using namespace archdem;
using namespace archdem::testing;

namespace {

struct PeakRun {
  double dt = 0, peak = 0;
  std::int64_t steps = 0;
};

PeakRun ring_peak(double density_scaling_factor) {
  CaseSpec c;
  Model& m = c.model;
  m.rounding = 0.004;
  m.zone_materials.push_back({ZoneLaw::Elastic, 2000.0, 4.14e9, 0.3});
  // Weak mortar (paper Table 1 order of magnitude): the peak is set by hinge formation, not by crushing.
  add_joint(m, 35e9, 7e9, 30.0, 0.05e6, 0.05e6, 30.0, InterfaceKind::Mortar);
  const double R = 2.0, t = 0.4, ri = R - t / 2, re = R + t / 2;
  const int n = 16;
  Index loaded = -1;
  for (int k = 0; k < n; ++k) {
    const double a0 = kPi * k / n, a1 = kPi * (k + 1) / n;
    const Index b = add_quad_block(m, {{{ri * std::cos(a0), ri * std::sin(a0)}, {re * std::cos(a0), re * std::sin(a0)},
                                        {re * std::cos(a1), re * std::sin(a1)}, {ri * std::cos(a1), ri * std::sin(a1)}}},
                                   2, 2, BlockKind::Voussoir, 0);
    if (k == 11) loaded = b;  // 123.75 - 135 degrees: quarter span on the left
  }
  for (double sgn : {1.0, -1.0}) {
    const double x0 = sgn > 0 ? ri - 0.2 : -re - 0.2, x1 = sgn > 0 ? re + 0.2 : -ri + 0.2;
    const Index b = add_rect_block(m, x0, -0.4, x1, 0.0, 4, 2, BlockKind::Abutment, 0);
    for (Index g : block_gridpoints(m, b, [](double, double) { return true; })) m.gp.fix[g] = kFixXY;
  }
  // The platen: the extrados gridpoints of the loaded voussoir.
  c.groups.push_back(group_of("load", block_gridpoints(m, loaded, [&](double x, double y) {
                                return std::hypot(x, y) > re - 1e-9;
                              })));
  StageSpec eq;
  eq.name = "gravity";
  eq.ratio_tolerance = 1e-5;
  eq.max_steps = 500000;
  StageSpec load;
  load.name = "load";
  load.kind = StageKind::Loading;
  load.load_group = "load";
  load.velocity_y = -0.02;  // m/s: the peak comes after a few mm, ~1e5 steps: quasi-static for the ring
  load.prescribe_x = false;
  load.load_drop = 0.3;
  load.max_displacement = 0.05;
  load.max_steps = 2000000;
  c.stages = {eq, load};
  SerialCommunicator comm;
  PeakRun out;
  {
    // Real masses first, to know the step that density scaling doubles.
    CaseSpec probe = c;
    Solver s(probe, comm);
    out.dt = s.dt();
  }
  c.params.density_scaling = density_scaling_factor * out.dt;
  Solver solver(c, comm);
  out.dt = solver.dt();
  const StageResult r0 = solver.run_stage(c.stages[0]);
  EXPECT_TRUE(r0.reached) << "gravity: ratio " << r0.final_ratio;
  const StageResult r1 = solver.run_stage(c.stages[1]);
  EXPECT_TRUE(r1.reached && r1.stop_reason == "load drop") << r1.stop_reason;
  out.peak = solver.peak_load();
  out.steps = r0.steps + r1.steps;
  return out;
}

}  // namespace

TEST(Verification, DensityScalingKeepsQuasiStaticPeakLoad) {
  const PeakRun real = ring_peak(0.0);
  const PeakRun scaled = ring_peak(2.0);
  // The scaled run takes the doubled step (every gridpoint is scaled to it).
  EXPECT_NEAR(scaled.dt, 2.0 * real.dt, 1e-9 * real.dt);
  ASSERT_GT(real.peak, 0.0);
  // 2%: the tolerance of the issue; a quasi-static peak must not depend on the inertia used to reach it.
  EXPECT_NEAR(scaled.peak, real.peak, 0.02 * real.peak)
      << "real " << real.peak << " N (" << real.steps << " steps), scaled " << scaled.peak << " N ("
      << scaled.steps << " steps)";
  std::printf("peak load: real masses %.6g N in %lld steps (dt %.3e s), scaled %.6g N in %lld steps (dt %.3e s)\n",
              real.peak, static_cast<long long>(real.steps), real.dt, scaled.peak,
              static_cast<long long>(scaled.steps), scaled.dt);
}
