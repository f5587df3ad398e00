// Verification 7: the computed time step (eq 12 with the Gershgorin nodal stiffness) lies below the
// central-difference limit 2 / omega_max of the assembled stiffness and lumped masses; runs just below
// that limit stay bounded and runs just above it diverge, reported as an error naming step and
// gridpoint. Undamped, so nothing but the time step decides.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "archdem/kernels.hpp"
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


double max_speed(const Model& m) {
  double vmax = 0;
  for (std::size_t i = 0; i < m.gp.size(); ++i) vmax = std::max(vmax, std::hypot(m.gp.vx[i], m.gp.vy[i]));
  return vmax;
}

// Largest eigenvalue of a symmetric matrix (row-major, n x n) by cyclic Jacobi rotations: exact to
// rounding, unlike a power iteration, which the clustered top of a mesh's spectrum would slow down.
double largest_eigenvalue(std::vector<double> a, std::size_t n) {
  for (int sweep = 0; sweep < 100; ++sweep) {
    double off = 0, diag = 0;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) (i == j ? diag : off) += a[i * n + j] * a[i * n + j];
    if (off <= 1e-30 * diag) break;
    for (std::size_t p = 0; p + 1 < n; ++p)
      for (std::size_t q = p + 1; q < n; ++q) {
        const double apq = a[p * n + q];
        if (apq == 0) continue;
        const double theta = (a[q * n + q] - a[p * n + p]) / (2 * apq);
        const double t = std::copysign(1.0, theta) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double c = 1 / std::sqrt(t * t + 1), s = t * c;
        for (std::size_t k = 0; k < n; ++k) {  // columns p, q
          const double akp = a[k * n + p], akq = a[k * n + q];
          a[k * n + p] = c * akp - s * akq;
          a[k * n + q] = s * akp + c * akq;
        }
        for (std::size_t k = 0; k < n; ++k) {  // rows p, q
          const double apk = a[p * n + k], aqk = a[q * n + k];
          a[p * n + k] = c * apk - s * aqk;
          a[q * n + k] = s * apk + c * aqk;
        }
      }
  }
  double top = 0;
  for (std::size_t i = 0; i < n; ++i) top = std::max(top, a[i * n + i]);
  return top;
}

// omega_max of the bar as the solver integrates it with constant-strain zones: the assembled plane
// strain stiffness K = sum A B^T D B and the lumped masses M (a third of each zone's mass per corner),
// on the free degrees of freedom; omega_max^2 is the largest eigenvalue of M^-1/2 K M^-1/2.
double omega_max_constant_strain(const Model& m) {
  std::vector<long> dof(2 * m.gp.size(), -1);
  std::size_t n = 0;
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    if (!(m.gp.fix[i] & kFixX)) dof[2 * i] = static_cast<long>(n++);
    if (!(m.gp.fix[i] & kFixY)) dof[2 * i + 1] = static_cast<long>(n++);
  }
  std::vector<double> k(n * n, 0.0), mass(m.gp.size(), 0.0);
  lumped_masses(m, mass);
  for (std::size_t e = 0; e < m.zones.size(); ++e) {
    const auto& g = m.zones.gp[e];
    const ZoneMaterial& mat = m.zone_materials[m.zones.material[e]];
    const double lam = mat.lame(), shear = mat.shear();
    const double x[3] = {m.gp.x[g[0]], m.gp.x[g[1]], m.gp.x[g[2]]}, y[3] = {m.gp.y[g[0]], m.gp.y[g[1]], m.gp.y[g[2]]};
    const double two_a = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    const double bx[3] = {(y[1] - y[2]) / two_a, (y[2] - y[0]) / two_a, (y[0] - y[1]) / two_a};
    const double by[3] = {(x[2] - x[1]) / two_a, (x[0] - x[2]) / two_a, (x[1] - x[0]) / two_a};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        // The 2 x 2 block of A B_i^T D B_j.
        const double kij[2][2] = {{(lam + 2 * shear) * bx[i] * bx[j] + shear * by[i] * by[j],
                                   lam * bx[i] * by[j] + shear * by[i] * bx[j]},
                                  {lam * by[i] * bx[j] + shear * bx[i] * by[j],
                                   (lam + 2 * shear) * by[i] * by[j] + shear * bx[i] * bx[j]}};
        for (int r = 0; r < 2; ++r)
          for (int s = 0; s < 2; ++s) {
            const long a = dof[2 * g[i] + r], b = dof[2 * g[j] + s];
            if (a < 0 || b < 0) continue;
            k[a * n + b] += 0.5 * two_a * kij[r][s] / std::sqrt(mass[g[i]] * mass[g[j]]);
          }
      }
  }
  return std::sqrt(largest_eigenvalue(std::move(k), n));
}

// The factor that gives the bar the time step dt (the step scales with timestep_factor).
double factor_for_step(double dt) {
  CaseSpec c = bar_case(1.0, ZoneFormulation::ConstantStrain);
  SerialCommunicator comm;
  return dt / Solver(c, comm).dt();
}
}  // namespace

TEST(Verification, ComputedTimeStepIsStable) {
  // Gershgorin's theorem: the nodal row-sum bound is at least omega_max^2, so the computed step is at
  // most f times the critical step. The 1e-12 allows for rounding in the assembly and eigenvalue.
  const double f = SolverParams{}.timestep_factor;
  CaseSpec cst = bar_case(f, ZoneFormulation::ConstantStrain);
  SerialCommunicator comm;
  const double dt = Solver(cst, comm).dt();
  const double critical = 2.0 / omega_max_constant_strain(cst.model);
  EXPECT_LE(dt, f * critical * (1 + 1e-12));
  // ... and not uselessly small: on this regular mesh the row sums overestimate omega_max^2 by 3.9
  // (the step is 1.97x below the limit, measured); 2x allows rounding, and a bound that grows looser
  // (a larger row sum, a smaller mass) fails here.
  EXPECT_GE(dt, f * critical / 2.0);
  // The default formulation at its computed step: undamped elastic vibration under gravity, energy
  // bounded by the work of gravity, so the tip velocity stays of the order of g * (period); far below
  // anything an instability produces.
  CaseSpec c = bar_case(f);
  Solver solver(c, comm);
  EXPECT_NO_THROW(solver.run_stage(c.stages[0]));
  EXPECT_LT(max_speed(c.model), 1.0);
}

// The bracket of the linear stability limit omega_max dt = 2 of the central-difference scheme, so the
// solver's masses, forces and update are those the assembled K and M describe. 2 % either side: at
// 1.02 the highest mode grows by a factor 1.5 per step (from rounding to divergence in about 100 of
// the 20000 steps), at 0.98 it stays bounded; the geometric nonlinearity (strains about 1e-4 under
// self-weight) moves omega_max far less than 2 %.
TEST(Verification, StepJustBelowTheCriticalStepIsStableAndJustAboveDiverges) {
  CaseSpec probe = bar_case(1.0, ZoneFormulation::ConstantStrain);
  const double critical = 2.0 / omega_max_constant_strain(probe.model);
  {
    CaseSpec c = bar_case(factor_for_step(0.98 * critical), ZoneFormulation::ConstantStrain);
    SerialCommunicator comm;
    Solver solver(c, comm);
    EXPECT_NO_THROW(solver.run_stage(c.stages[0]));
    EXPECT_LT(max_speed(c.model), 1.0);
  }
  CaseSpec c = bar_case(factor_for_step(1.02 * critical), ZoneFormulation::ConstantStrain);
  SerialCommunicator comm;
  Solver solver(c, comm);
  try {
    solver.run_stage(c.stages[0]);
    FAIL() << "a run at 1.02x the critical step did not diverge";
  } catch (const RunError& e) {
    EXPECT_NE(std::string(e.what()).find("instability at step"), std::string::npos) << e.what();
  }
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
