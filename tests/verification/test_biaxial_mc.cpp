// Verification 6: plane-strain biaxial compression of a Mohr–Coulomb zone patch on the full engine
// (zone kernel, Jaumann rotation, dynamic relaxation): confining pressure s3 as side loads, a smooth
// platen pushing the top down slowly. Peak major stress s1 = s3 N_phi + 2 c sqrt(N_phi).
#include <gtest/gtest.h>

#include <cmath>

#include "support.hpp"

using namespace archdem;
using namespace archdem::testing;

TEST(Verification, BiaxialCompressionMohrCoulombPeak) {
  CaseSpec c;
  Model& m = c.model;
  m.gravity_y = 0.0;
  m.rounding = 0.005;
  ZoneMaterial mc{ZoneLaw::MohrCoulomb, 2000.0, 30e6, 0.3, 30.0, 10e3, 1e6, 0.0};
  m.zone_materials.push_back(mc);
  const double s3 = 50e3, W = 1.0, H = 1.0, h = 0.25;
  const Index b = add_rect_block(m, 0, 0, W, H, 4, 4, BlockKind::Generic, 0);
  std::vector<Index> top;
  for (Index g : block_gridpoints(m, b, [](double, double) { return true; })) {
    const double x = m.gp.x0[g], y = m.gp.y0[g];
    const bool corner_y = y < 1e-9 || y > H - 1e-9, corner_x = x < 1e-9 || x > W - 1e-9;
    if (y < 1e-9) m.gp.fix[g] |= kFixY;                    // smooth base
    if (y < 1e-9 && x < 1e-9) m.gp.fix[g] |= kFixX;        // one point against rigid motion
    if (corner_x) m.gp.fx_load[g] = (x < 1e-9 ? 1 : -1) * s3 * (corner_y ? 0.5 * h : h);
    if (y > H - 1e-9) {
      m.gp.fy_load[g] = -s3 * (corner_x ? 0.5 * h : h);
      top.push_back(g);
    }
  }
  c.groups.push_back(group_of("platen", top));
  c.params.damping = DampingKind::Local;
  StageSpec eq;
  eq.name = "confine";
  eq.ratio_tolerance = 1e-7;
  eq.max_steps = 200000;
  StageSpec load;
  load.name = "compress";
  load.kind = StageKind::Loading;
  load.load_group = "platen";
  load.velocity_y = -2e-3;
  load.prescribe_x = false;
  load.max_displacement = 0.008;  // axial strain 0.8%: yield at ~0.41%, then the plastic plateau
  load.max_steps = 10000000;
  SerialCommunicator comm;
  Solver solver(c, comm);
  ASSERT_TRUE(solver.run_stage(eq).reached);
  const StageResult r = solver.run_stage(load);
  ASSERT_TRUE(r.reached) << r.stop_reason;
  const double nphi = (1 + std::sin(deg2rad(30.0))) / (1 - std::sin(deg2rad(30.0)));
  const double s1 = s3 * nphi + 2 * 10e3 * std::sqrt(nphi);
  // Platen load = (|syy| - s3) W: the applied top load s3 W stays on the prescribed gridpoints.
  const double s1_measured = s3 + solver.peak_load() / W;
  // 1%: the side loads are fixed nodal forces, so the confining stress grows as the sides shorten
  // (by the axial strain, <= 0.8%: s1 up to 3 x 0.8% x s3 / s1 = 0.65% high); the loading rate (strain
  // rate 2e-3 /s against a patch period ~ 0.02 s) adds inertial stresses of order rho H a, negligible.
  EXPECT_NEAR(s1_measured, s1, 0.01 * s1);
  // At the end no zone is outside the yield surface for the confinement it actually has,
  // s1 <= s3' N_phi + 2 c sqrt(N_phi) with s1, s3' the zone's in-plane principal stresses (szz is
  // intermediate), to 0.1%; all zones have yielded, and on average they sit on the surface within 1%
  // (zones oscillate slightly off it while the platen keeps moving).
  std::size_t yielding = 0;
  double sum_major = 0, sum_surface = 0;
  for (std::size_t e = 0; e < m.zones.size(); ++e) {
    const double cen = 0.5 * (m.zones.sxx[e] + m.zones.syy[e]);
    const double rad = std::hypot(0.5 * (m.zones.sxx[e] - m.zones.syy[e]), m.zones.sxy[e]);
    const double major = -(cen - rad), minor = -(cen + rad);  // compression positive
    EXPECT_LT(-m.zones.szz[e], major);
    EXPECT_GT(-m.zones.szz[e], minor);
    const double s1_zone = minor * nphi + 2 * 10e3 * std::sqrt(nphi);
    EXPECT_LT(major, 1.001 * s1_zone);
    sum_major += major;
    sum_surface += s1_zone;
    yielding += (m.zones.state[e] & kZoneShearPast) ? 1 : 0;
  }
  EXPECT_EQ(yielding, m.zones.size());
  EXPECT_NEAR(sum_major, sum_surface, 0.01 * sum_surface);
}
