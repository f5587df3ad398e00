// Verification 7: the computed time step (eq 12 with the Gershgorin nodal stiffness) is stable; the
// same model forced to 2.5 times that step diverges and is reported as an error naming step and
// gridpoint. Undamped, so nothing but the time step decides.
#include <gtest/gtest.h>

#include <cmath>

#include "archdem/solver.hpp"
#include "archdem/synthetic.hpp"

using namespace archdem;

namespace {
CaseSpec bar_case(double factor, ZoneFormulation f = SolverParams{}.zone_formulation) {
  CaseSpec c;
  c.params.damping = DampingKind::None;
  c.params.zone_formulation = f;
  c.params.timestep_factor = factor;
  Model& m = c.model;
  m.zone_materials.push_back({ZoneLaw::Elastic, 2000.0, 1e9, 0.25});
  m.rounding = 0.01;
  const Index b = add_rect_block(m, 0, 0, 4.0, 1.0, 16, 4, BlockKind::Generic, 0);
  for (Index i : block_gridpoints(m, b, [](double x, double) { return x < 1e-9; })) m.gp.fix[i] = kFixXY;
  StageSpec s;
  s.name = "free vibration";
  s.ratio_tolerance = 0;  // never "converges": run the full budget
  s.max_steps = 20000;
  c.stages.push_back(s);
  return c;
}
}  // namespace

TEST(Verification, ComputedTimeStepIsStable) {
  CaseSpec c = bar_case(SolverParams{}.timestep_factor);
  SerialCommunicator comm;
  Solver solver(c, comm);
  EXPECT_NO_THROW(solver.run_stage(c.stages[0]));
  // Undamped elastic vibration under gravity: energy bounded by the work of gravity, so the tip
  // velocity stays of the order of g * (period); far below anything an instability produces.
  double vmax = 0;
  for (std::size_t i = 0; i < c.model.gp.size(); ++i) vmax = std::max(vmax, std::hypot(c.model.gp.vx[i], c.model.gp.vy[i]));
  EXPECT_LT(vmax, 1.0);
}

// The Gershgorin bound is exact in kind for constant-strain triangles (2.5x diverges). The nodal mixed
// discretization softens the volumetric modes, the highest frequencies of the mesh, so the same bound is
// more conservative there; it must still be within 3x of the true limit, or the bound is useless.
static void expect_divergence(double factor, ZoneFormulation f) {
  CaseSpec c = bar_case(factor * SolverParams{}.timestep_factor, f);
  SerialCommunicator comm;
  Solver solver(c, comm);
  try {
    solver.run_stage(c.stages[0]);
    FAIL() << "a run at " << factor << "x the stable step did not diverge";
  } catch (const RunError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("instability at step"), std::string::npos) << msg;
    EXPECT_NE(msg.find("gridpoint"), std::string::npos) << msg;
  }
}

TEST(Verification, TwoAndAHalfTimesTheStepDivergesWithAnError) {
  expect_divergence(2.5, ZoneFormulation::ConstantStrain);
}

TEST(Verification, ThreeTimesTheStepDivergesWithNodalMixedZones) {
  expect_divergence(3.0, ZoneFormulation::NodalMixed);
}
