// Verification 9: density (mass) scaling does not change a quasi-static answer. A bare voussoir ring
// (the ring of a masonry arch bridge without fill, coarsened: 16 voussoirs, t/R = 0.2, dry joints)
// under self-weight and a point load at quarter span is brought to equilibrium with real masses and
// with the inertial masses scaled so that the time step doubles (every gridpoint is scaled: the
// strongest use). The load-point displacement must agree within 2% (docs/theory.md, "Density scaling").
// Not covered here: the peak load of a displacement-controlled collapse (docs/theory.md, "Density scaling").
#include <gtest/gtest.h>

#include <cmath>

#include "support.hpp"

using namespace archdem;
using namespace archdem::testing;

namespace {

struct RingRun {
  double dt = 0, uy = 0;
  std::int64_t steps = 0;
};

RingRun ring_equilibrium(double density_scaling_factor) {
  CaseSpec c;
  Model& m = c.model;
  m.rounding = 0.004;
  m.zone_materials.push_back({ZoneLaw::Elastic, 2000.0, 4.14e9, 0.3});
  // Dry joints (no cohesion, no tension): the joints under the load open partly, so the answer involves
  // contact opening and friction, not just the elastic blocks.
  add_joint(m, 35e9, 7e9, 30.0, 0.0, 0.0, 30.0, InterfaceKind::Mortar);
  const double R = 2.0, t = 0.4, ri = R - t / 2, re = R + t / 2;
  const int n = 16;
  Index loaded = -1, loaded_gp = -1;
  add_semicircular_arch(m, ri, re, n, 0, /*fix_springings=*/true);
  loaded = 11;  // voussoir 11, 123.75 - 135 degrees: quarter span on the left
  // A point load at quarter span on the extrados of the loaded voussoir, a third of the ring's weight
  // (below the mechanism load: the ring stands, with the joints under the load partly open).
  const double weight = 2000.0 * 9.81 * (n / 2.0 * (re * re - ri * ri) * std::sin(kPi / n));
  const auto top = block_gridpoints(m, loaded, [&](double x, double y) { return std::hypot(x, y) > re - 1e-9; });
  for (Index g : top) m.gp.fy_load[g] = -weight / 3.0 / static_cast<double>(top.size());
  loaded_gp = top[top.size() / 2];
  StageSpec eq;
  eq.name = "gravity and load";
  eq.ratio_tolerance = 1e-7;
  eq.max_steps = 2000000;
  c.stages = {eq};
  SerialCommunicator comm;
  RingRun out;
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
  EXPECT_TRUE(r0.reached) << "ratio " << r0.final_ratio << " after " << r0.steps << " steps";
  out.uy = m.gp.uy[loaded_gp];
  out.steps = r0.steps;
  return out;
}

}  // namespace

TEST(Verification, DensityScalingKeepsQuasiStaticEquilibrium) {
  const RingRun real = ring_equilibrium(0.0);
  const RingRun scaled = ring_equilibrium(2.0);
  // The scaled run takes the doubled step (every gridpoint is scaled to it).
  EXPECT_NEAR(scaled.dt, 2.0 * real.dt, 1e-9 * real.dt);
  ASSERT_LT(real.uy, 0.0);
  // A static equilibrium does not depend on the masses used to reach it; both runs stop at a ratio of
  // 1e-7, which bounds the residual error of the displacement far below the 2% allowed (the accuracy
  // required of density scaling: docs/theory.md, "Density scaling").
  EXPECT_NEAR(scaled.uy, real.uy, 0.02 * std::abs(real.uy))
      << "real " << real.uy << " m (" << real.steps << " steps), scaled " << scaled.uy << " m (" << scaled.steps
      << " steps)";
  std::printf("load-point uy: real masses %.6e m in %lld steps (dt %.3e s), scaled %.6e m in %lld steps (dt %.3e s)\n",
              real.uy, static_cast<long long>(real.steps), real.dt, scaled.uy,
              static_cast<long long>(scaled.steps), scaled.dt);
}
