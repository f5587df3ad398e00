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
