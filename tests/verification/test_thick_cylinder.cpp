// Verification 11: limit pressure of a thick-walled cylinder of Tresca material (Mohr–Coulomb with
// phi = 0, psi = 0), plane strain, expanded from inside at a prescribed radial velocity. Fully plastic
// state: sigma_theta - sigma_r = 2c everywhere, equilibrium d sigma_r / dr = (sigma_theta - sigma_r) / r
// gives the exact limit pressure p = 2 c ln(b / a) (Hill 1950, ch. V). Plastic flow is isochoric, the
// case where constant-strain triangles lock (Nagtegaal, Parks & Rice 1974): the nodal mixed
// discretization must reach the limit, the plain triangles overshoot it and keep hardening.
// Quarter cylinder a = 1 m, b = 2 m on the unstructured constrained-Delaunay mesh the case builder
// uses for the Prestwood backfill (h = a / 16).
#include <gtest/gtest.h>

#include <cmath>

#include "archdem/geometry.hpp"
#include "support.hpp"

using namespace archdem;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kA = 1.0, kB = 2.0, kCohesion = 1e5, kVelocity = 0.02;

struct Cylinder {
  CaseSpec c;
  std::vector<Index> inner;
};

Cylinder cylinder(ZoneFormulation f) {
  Cylinder cy;
  CaseSpec& c = cy.c;
  c.params.zone_formulation = f;
  Model& m = c.model;
  m.gravity_y = 0.0;
  m.rounding = 0.005;
  m.zone_materials.push_back({ZoneLaw::MohrCoulomb, 2000.0, 1e8, 0.3, 0.0, kCohesion, 1e7, 0.0});
  Polygon quarter;
  const int arcs = 48;  // inner chords subtend 1.9 deg: sagitta 5e-4 a
  for (int k = 0; k <= arcs; ++k) quarter.push_back({kB * std::cos(0.5 * kPi * k / arcs), kB * std::sin(0.5 * kPi * k / arcs)});
  for (int k = arcs; k >= 0; --k) quarter.push_back({kA * std::cos(0.5 * kPi * k / arcs), kA * std::sin(0.5 * kPi * k / arcs)});
  MeshParams mp;
  mp.zone_size = kA / 16;
  mesh_blocks({BlockOutline{quarter, BlockKind::Generic, 0}}, mp, m);
  for (std::size_t g = 0; g < m.gp.size(); ++g) {
    const double x = m.gp.x0[g], y = m.gp.y0[g], r = std::hypot(x, y);
    if (y < 1e-9) m.gp.fix[g] |= kFixY;  // symmetry planes
    if (x < 1e-9) m.gp.fix[g] |= kFixX;
    if (r < kA + 1e-3) {  // inner face: radial velocity
      m.gp.fix[g] = kFixXY;
      m.gp.vx_fix[g] = kVelocity * x / r;
      m.gp.vy_fix[g] = kVelocity * y / r;
      cy.inner.push_back(static_cast<Index>(g));
    }
  }
  return cy;
}

// Internal pressure over c from the radial reactions of the inner face (arc length a pi / 2).
double pressure_over_c(const Cylinder& cy) {
  const Gridpoints& p = cy.c.model.gp;
  double f = 0;
  for (Index g : cy.inner) f += (p.rx[g] * p.x[g] + p.ry[g] * p.y[g]) / std::hypot(p.x[g], p.y[g]);
  return f / (kA * 0.5 * kPi) / kCohesion;
}

// Pressures at inner-face displacements u1 < u2 (m).
std::array<double, 2> expand(ZoneFormulation f, double u1, double u2) {
  Cylinder cy = cylinder(f);
  SerialCommunicator comm;
  Solver solver(cy.c, comm);
  StageSpec s;
  s.name = "expand";
  s.ratio_tolerance = 0;  // run the step budget
  std::array<double, 2> out{};
  double done = 0;
  for (int k = 0; k < 2; ++k) {
    const double u = k == 0 ? u1 : u2;
    s.max_steps = static_cast<std::int64_t>((u - done) / kVelocity / solver.dt());
    solver.run_stage(s);
    done += s.max_steps * kVelocity * solver.dt();
    out[k] = pressure_over_c(cy);
  }
  return out;
}

}  // namespace

TEST(Verification, ThickCylinderTrescaLimitPressure) {
  const double limit = 2.0 * std::log(kB / kA);  // 1.386
  // u = 0.008 a: the whole wall is plastic (first yield at the bore at p = c (1 - a^2/b^2), u ~ 1e-3 a)
  // and geometry has changed by < 1%. 3%: the measured mesh error of this h at the elastic-plastic
  // limit (h = a/8 gives +4.6%, h = a/16 -1.6%); inertia (v / c_p ~ 1e-4) is negligible.
  const auto nmd = expand(ZoneFormulation::NodalMixed, 0.008, 0.02);
  EXPECT_NEAR(nmd[0], limit, 0.03 * limit);
  // Past the limit the plain triangles keep hardening: at u = 0.02 a they carry more than the nodal
  // mixed zones (measured: 1.458 against 1.425, both above the limit, which falls with the expansion).
  const auto cst = expand(ZoneFormulation::ConstantStrain, 0.008, 0.02);
  EXPECT_GT(cst[1], nmd[1] + 0.01 * limit);
  EXPECT_GT(cst[1], limit);
}
