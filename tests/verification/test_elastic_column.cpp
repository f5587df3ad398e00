// Verification 1: elastic column under self-weight, laterally confined (plane strain).
// Analytical: syy = -rho g (H - y), sxx = nu/(1-nu) syy. Constant-strain triangles reproduce a linear
// stress field only in the mean, so each zone is compared at its centroid; the structured 4 x 40 mesh
// gives errors of order (h/H)^2 / 10, well below the 1% of rho g H allowed.
#include <gtest/gtest.h>

#include <cmath>

#include "archdem/solver.hpp"
#include "archdem/synthetic.hpp"

using namespace archdem;

namespace {

// The confined column: H x W, 4 x 40 zones, rollers on the sides, fixed base, one gravity stage.
constexpr double H = 10.0, W = 1.0, rho = 2000.0, g = 9.81, E = 1e8, nu = 0.3;
CaseSpec column_case() {
  CaseSpec c;
  Model& m = c.model;
  m.zone_materials.push_back({ZoneLaw::Elastic, rho, E, nu});
  m.rounding = 0.01;
  const Index b = add_rect_block(m, 0, 0, W, H, 4, 40, BlockKind::Generic, 0);
  for (Index i : block_gridpoints(m, b, [&](double x, double y) { return x < 1e-9 || x > W - 1e-9 || y < 1e-9; }))
    m.gp.fix[i] = m.gp.y0[i] < 1e-9 ? kFixXY : kFixX;  // rollers on the sides, fixed base
  StageSpec s;
  s.name = "gravity";
  s.ratio_tolerance = 1e-7;
  s.max_steps = 400000;
  c.stages.push_back(s);
  return c;
}

}  // namespace

TEST(Verification, ElasticColumnSelfWeight) {
  CaseSpec c = column_case();
  Model& m = c.model;
  SerialCommunicator comm;
  Solver solver(c, comm);
  const StageResult r = solver.run_stage(c.stages[0]);
  ASSERT_TRUE(r.reached) << "ratio " << r.final_ratio << " after " << r.steps << " steps";
  const double scale = rho * g * H;
  double worst_yy = 0, worst_xx = 0;
  for (std::size_t e = 0; e < m.zones.size(); ++e) {
    const auto& t = m.zones.gp[e];
    const double yc = (m.gp.y[t[0]] + m.gp.y[t[1]] + m.gp.y[t[2]]) / 3.0;
    const double syy = -rho * g * (H - yc);
    worst_yy = std::max(worst_yy, std::abs(m.zones.syy[e] - syy) / scale);
    worst_xx = std::max(worst_xx, std::abs(m.zones.sxx[e] - nu / (1 - nu) * syy) / scale);
  }
  EXPECT_LT(worst_yy, 0.01);
  EXPECT_LT(worst_xx, 0.01);
  // Base reaction equals the weight (global equilibrium), to the convergence tolerance.
  double ry = 0;
  for (std::size_t i = 0; i < m.gp.size(); ++i) ry += m.gp.ry[i];
  EXPECT_NEAR(ry, rho * g * H * W, 1e-4 * rho * g * H * W);
}

// The bound of the adaptive damping set at the end of the first equilibrium (Solver::alpha_cap, 2 omega_1
// from Rayleigh's quotient of the self-weight deflection): for this confined column (a fixed-free bar in
// one-dimensional strain, constrained modulus M = E (1 - nu) / ((1 + nu)(1 - 2 nu))) the static deflection
// u(y) = rho g (H y - y^2 / 2) / M gives omega_R = sqrt(2.5) sqrt(M / rho) / H, 0.65 % above the exact
// first mode (pi / 2) sqrt(M / rho) / H. Tolerance 1 %: the lumped-mass sums of the 40-zone mesh
// approximate the integrals to O((h / H)^2) = 6e-4, the deflection carries the 1e-7 equilibrium
// tolerance.
TEST(Verification, ElasticColumnDampingBoundIsTwiceTheRayleighFrequency) {
  CaseSpec c = column_case();
  SerialCommunicator comm;
  Solver solver(c, comm);
  EXPECT_EQ(solver.alpha_cap(), 0.0);  // unknown before the first equilibrium
  ASSERT_TRUE(solver.run_stage(c.stages[0]).reached);
  const double M = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
  const double omega_rayleigh = std::sqrt(2.5) * std::sqrt(M / rho) / H;
  EXPECT_NEAR(0.5 * solver.alpha_cap(), omega_rayleigh, 0.01 * omega_rayleigh);
}

// The energy budget (docs/theory.md, "Energy") on the same column, loaded by gravity from rest and
// brought to rest by the damping. At rest, gravity has done W = rho^2 g^2 H^3 W / (3 M) (the work
// rho g u over the static deflection u(y) = rho g (H y - y^2 / 2) / M), the zones store half of it
// (Clapeyron's theorem for a linear elastic body under dead load) and the damping has taken the other
// half. Tolerances: 1 % for W, as for the stresses above (lumped masses and constant-strain zones err
// by O((h / H)^2)); 0.5 % for the halves, which the discrete system obeys up to the 1e-7 equilibrium
// tolerance and the zones' small-strain energy; and the budget closes (body work = stored + dissipated
// + kinetic) to round-off, 1e-9 of W, since the central-difference step conserves it exactly.
TEST(Verification, ElasticColumnStoresHalfTheWorkOfGravity) {
  CaseSpec c = column_case();
  SerialCommunicator comm;
  Solver solver(c, comm);
  ASSERT_TRUE(solver.run_stage(c.stages[0]).reached);
  solver.flush_energy();
  const double M = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu));
  const double work = rho * rho * g * g * H * H * H * W / (3.0 * M);
  auto last = [&](const char* name) {
    for (const History& h : solver.histories())
      if (h.name == name) return h.values.back();
    ADD_FAILURE() << "no history " << name;
    return 0.0;
  };
  const double body = solver.energy_total(kEnergyBodyWork);
  const double zone_work = solver.energy_total(kEnergyZoneWork);
  const double damping = solver.energy_total(kEnergyDamping);
  const double strain = last("energy_zone_strain"), kinetic = last("energy_kinetic");
  EXPECT_NEAR(body, work, 0.01 * work);
  EXPECT_NEAR(strain, 0.5 * body, 0.005 * body);
  EXPECT_NEAR(zone_work, strain, 0.005 * body);
  EXPECT_NEAR(damping, 0.5 * body, 0.005 * body);
  EXPECT_LT(kinetic, 1e-6 * body);
  EXPECT_EQ(solver.energy_total(kEnergyContactWork), 0.0);  // one block, no contacts
  EXPECT_NEAR(solver.energy_total(kEnergyBoundaryWork), 0.0, 1e-12 * body);  // fixed supports do no work
  const double closure = body + solver.energy_total(kEnergyBoundaryWork) + solver.energy_total(kEnergyMassScaling) -
                         (kinetic + zone_work + solver.energy_total(kEnergyContactWork) + damping);
  EXPECT_NEAR(closure, 0.0, 1e-9 * body);
  std::printf("W analytic %.9g body %.9g strain %.9g zone work %.9g damping %.9g kinetic %.3g closure %.3g\n", work,
              body, strain, zone_work, damping, kinetic, closure);
}
