// Verification 2 (block on an inclined plane) and 5 (mass on a contact spring): rigid-body dynamics of a
// deformable block on point contacts, undamped. The incline is modelled by turning gravity.
#include <gtest/gtest.h>

#include <cmath>

#include "support.hpp"

using namespace archdem;
using namespace archdem::testing;

namespace {
struct Incline {
  CaseSpec c;
  Index block = -1;
};

Incline make_incline(double phi) {
  Incline s;
  Model& m = s.c.model;
  m.rounding = 0.002;
  m.zone_materials.push_back({ZoneLaw::Elastic, 2000.0, 10e9, 0.2});
  add_joint(m, 1e10, 1e10, phi, 0.0, 0.0, phi);
  const Index base = add_rect_block(m, -1.0, -0.2, 3.0, 0.0, 32, 2, BlockKind::Generic, 0);
  s.block = add_rect_block(m, 0.0, 0.0, 0.5, 0.25, 4, 2, BlockKind::Generic, 0);
  for (Index g : block_gridpoints(m, base, [](double, double) { return true; })) m.gp.fix[g] = kFixXY;
  return s;
}

// Momentum and mass of a block: the block's rigid-body velocity is P / M whatever its vibrations.
std::array<double, 2> block_velocity(const Model& m, Index b) {
  double px = 0, mass = 0, ux = 0;
  for (std::size_t i = 0; i < m.gp.size(); ++i)
    if (m.gp.block[i] == b) { px += m.gp.mass[i] * m.gp.vx[i]; mass += m.gp.mass[i]; ux += m.gp.mass[i] * m.gp.ux[i]; }
  return {px / mass, ux / mass};
}

// Settles the block under the normal component of gravity, then adds the tangential one and runs
// undamped for `duration` seconds; returns (velocity at t1, velocity at t2, t2 - t1, mean ux at end).
std::array<double, 4> slide(double theta_deg, double phi_deg, double duration) {
  Incline s = make_incline(phi_deg);
  const double g = 9.81, th = deg2rad(theta_deg);
  s.c.model.gravity_x = 0;
  s.c.model.gravity_y = -g * std::cos(th);
  StageSpec eq;
  eq.name = "settle";
  eq.ratio_tolerance = 1e-6;
  eq.max_steps = 200000;
  s.c.params.damping = DampingKind::Local;
  SerialCommunicator comm;
  Solver solver(s.c, comm);
  EXPECT_TRUE(solver.run_stage(eq).reached);
  for (std::size_t i = 0; i < s.c.model.gp.size(); ++i) {
    s.c.model.gp.vx[i] = s.c.model.gp.vy[i] = 0;
    s.c.model.gp.ux[i] = s.c.model.gp.uy[i] = 0;
  }
  s.c.model.gravity_x = g * std::sin(th);
  s.c.params.damping = DampingKind::None;
  StageSpec run;
  run.name = "slide";
  run.ratio_tolerance = 0;
  run.max_steps = static_cast<std::int64_t>(0.2 * duration / solver.dt());
  solver.run_stage(run);
  const double t1 = solver.time();
  const double v1 = block_velocity(s.c.model, s.block)[0];
  run.max_steps = static_cast<std::int64_t>(0.8 * duration / solver.dt());
  solver.run_stage(run);
  const auto v2 = block_velocity(s.c.model, s.block);
  return {v1, v2[0], solver.time() - t1, v2[1]};
}
}  // namespace

TEST(Verification, BlockOnInclineSlidesWithCoulombAcceleration) {
  const double theta = 30.0, phi = 20.0, g = 9.81;
  const auto r = slide(theta, phi, 0.05);
  const double a = (r[1] - r[0]) / r[2];
  const double expected = g * (std::sin(deg2rad(theta)) - std::cos(deg2rad(theta)) * std::tan(deg2rad(phi)));
  // 1%: friction acts on the total normal force, which stays m g cos(theta) on average; the rocking
  // vibration of the block on its contact springs averages out over the ~100 periods measured.
  EXPECT_NEAR(a, expected, 0.01 * expected);
}

TEST(Verification, BlockOnInclineStaysBelowFrictionAngle) {
  const double theta = 15.0, phi = 20.0, g = 9.81;
  const auto r = slide(theta, phi, 0.05);
  // At rest: the elastic shear of the joint (m g sin(theta) / (ks L) = 1.3e-7 m, twice that as dynamic
  // overshoot of the suddenly applied load) plus rocking on the contact springs, all below 1e-6 m. A
  // block sliding with even 1% of the free-fall acceleration along the plane would have gone 1.2e-5 m.
  EXPECT_LT(std::abs(r[3]), 1e-5);
  (void)g;
}

TEST(Verification, MassOnContactSpringPeriod) {
  CaseSpec c;
  Model& m = c.model;
  m.gravity_y = 0.0;
  m.rounding = 0.002;
  // A nearly rigid block (E = 1e13: its own compliance is 5e-5 of the contact's) on a bonded joint.
  m.zone_materials.push_back({ZoneLaw::Elastic, 2000.0, 1e13, 0.0});
  const double kn = 1e9, W = 1.0, H = 0.5;
  add_joint(m, kn, kn, 45.0, 1e12, 1e12, 45.0);
  const Index base = add_rect_block(m, -0.25, -0.2, 1.25, 0.0, 12, 2, BlockKind::Generic, 0);
  const Index top = add_rect_block(m, 0.0, 0.0, W, H, 8, 2, BlockKind::Generic, 0);
  for (Index g : block_gridpoints(m, base, [](double, double) { return true; })) m.gp.fix[g] = kFixXY;
  c.params.damping = DampingKind::None;
  SerialCommunicator comm;
  Solver solver(c, comm);
  // Joint length adds up to the block width once (shared between the two sides).
  double length = 0;
  for (std::size_t i = 0; i < m.contacts.size(); ++i) length += m.contacts.length[i];
  EXPECT_NEAR(length, W, 1e-12);
  const double v0 = -0.01;
  for (std::size_t i = 0; i < m.gp.size(); ++i)
    if (m.gp.block[i] == top) m.gp.vy[i] = v0;
  StageSpec run;
  run.name = "vibrate";
  run.ratio_tolerance = 0;
  run.max_steps = 1;
  // Upward zero crossings of the mean vertical displacement give the period.
  double prev = 0, t_prev = 0;
  std::vector<double> crossings;
  const double period = 2 * kPi * std::sqrt(2000.0 * W * H / (kn * W));
  while (solver.time() < 3.5 * period) {
    solver.run_stage(run);
    double uy = 0, mass = 0;
    for (std::size_t i = 0; i < m.gp.size(); ++i)
      if (m.gp.block[i] == top) { uy += m.gp.mass[i] * m.gp.uy[i]; mass += m.gp.mass[i]; }
    uy /= mass;
    if (prev < 0 && uy >= 0) crossings.push_back(t_prev + (solver.time() - t_prev) * (-prev) / (uy - prev));
    prev = uy;
    t_prev = solver.time();
  }
  ASSERT_GE(crossings.size(), 3u);
  const double measured = (crossings.back() - crossings.front()) / double(crossings.size() - 1);
  // 0.5%: central differences shift the period by (omega dt)^2 / 24 ~ 1e-6; the block's compliance by 5e-5.
  EXPECT_NEAR(measured, period, 0.005 * period);
}
