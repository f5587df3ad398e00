// The adaptive damping's servo and its cap (DampingServo), on a few free gridpoints.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "archdem/damping_servo.hpp"

using namespace archdem;

namespace {
constexpr double kDt = 1e-4;

// n free gridpoints of unit inertial mass moving at vx = 1.
Gridpoints moving_gridpoints(std::size_t n) {
  Gridpoints p;
  p.resize(n);
  for (std::size_t i = 0; i < n; ++i) p.vx[i] = 1.0;
  return p;
}
}  // namespace

// Steady motion: the force on every gridpoint is the damping force (v . F = alpha m v^2, the kinetic
// energy does not change), so the damping power exceeds any share of |dE/dt| = 0 and alpha falls by
// kGain per step, down to the floor kFloor / dt.
TEST(DampingServo, SteadyMotionLowersAlphaToTheFloor) {
  Gridpoints p = moving_gridpoints(4);
  const std::vector<double> mass(4, 1.0);
  SerialCommunicator comm;
  DampingServo servo;
  servo.start(kDt);
  EXPECT_EQ(servo.alpha, DampingServo::kStart / kDt);
  double expected = servo.alpha;
  for (int k = 0; k < 2000; ++k) {
    for (std::size_t i = 0; i < 4; ++i) p.fx[i] = servo.alpha * mass[i] * p.vx[i];
    servo.update(p, mass, {}, kDt, comm);
    expected = std::max(expected / DampingServo::kGain, DampingServo::kFloor / kDt);
    ASSERT_NEAR(servo.alpha, expected, 1e-12 * expected) << k;
  }
  EXPECT_EQ(servo.alpha, DampingServo::kFloor / kDt);
  EXPECT_EQ(servo.resums, 1);  // one rank: the local maxima left in `bound` are the global ones
}

// Fast change of kinetic energy (large unbalanced forces): alpha rises by kGain per step up to the cap
// 2 omega_1 when one is known, else to 1.9 / dt.
TEST(DampingServo, ChangingKineticEnergyRaisesAlphaToTheCap) {
  Gridpoints p = moving_gridpoints(3);
  for (std::size_t i = 0; i < 3; ++i) p.fx[i] = 1e9;
  const std::vector<double> mass(3, 1.0);
  SerialCommunicator comm;
  DampingServo servo;
  servo.alpha = 10.0;
  servo.cap = 50.0;
  servo.update(p, mass, {}, kDt, comm);
  EXPECT_NEAR(servo.alpha, 10.0 * DampingServo::kGain, 1e-12);
  for (int k = 0; k < 200; ++k) servo.update(p, mass, {}, kDt, comm);
  EXPECT_EQ(servo.alpha, 50.0);
  servo.cap = 0;
  for (int k = 0; k < 2000; ++k) servo.update(p, mass, {}, kDt, comm);
  EXPECT_EQ(servo.alpha, 1.9 / kDt);
}

// Ghosts and fixed dofs take no part: with the moving gridpoints fixed or not owned, the sums are those
// of the steady ones alone. The first step has no bound and sums twice; with the last step's maxima as
// the bound it sums once.
TEST(DampingServo, GhostsAndFixedDofsDoNotCount) {
  Gridpoints p = moving_gridpoints(3);
  const std::vector<double> mass(3, 1.0);
  SerialCommunicator comm;
  DampingServo servo;
  servo.alpha = 100.0;
  p.fx[0] = servo.alpha;  // steady: alpha falls
  p.fx[1] = 1e9;          // ghost
  p.fx[2] = 1e9;          // fixed in x
  p.fix[2] = kFixX;
  const std::vector<std::uint8_t> owned = {1, 0, 1};
  servo.update(p, mass, owned, kDt, comm);
  EXPECT_NEAR(servo.alpha, 100.0 / DampingServo::kGain, 1e-12);
  EXPECT_EQ(servo.resums, 1);
  EXPECT_EQ(servo.bound[0], 100.0);  // damping power of gridpoint 0 only
  p.fx[0] = servo.alpha;
  servo.update(p, mass, owned, kDt, comm);
  EXPECT_EQ(servo.resums, 1);
  EXPECT_NEAR(servo.alpha, 100.0 / (DampingServo::kGain * DampingServo::kGain), 1e-12);
}

// A mass m on a spring k, deflected statically by its weight (u = m g / k): Rayleigh's quotient is exact
// for one dof, the cap 2 sqrt(k / m). Density scaling (inertial mass above the real one) lowers it.
TEST(DampingServo, CapIsTwiceTheFundamentalFrequencyOfTheStaticDeflection) {
  Model m;
  m.gp.resize(2);
  m.gravity_x = 0;
  m.gravity_y = -9.81;
  const double mass = 3.0, k = 1.2e6;
  m.gp.uy[0] = -mass * 9.81 / k;
  m.gp.uy[1] = 0.5;
  m.gp.fix[1] = kFixXY;  // a support: no part in the quotient
  const std::vector<double> gravity_mass = {mass, 7.0};
  SerialCommunicator comm;
  DampingServo servo;
  servo.set_cap(m, gravity_mass, gravity_mass, {}, comm);
  EXPECT_NEAR(servo.cap, 2.0 * std::sqrt(k / mass), 1e-9 * std::sqrt(k / mass));
  const std::vector<double> scaled = {4 * mass, 7.0};
  servo.set_cap(m, gravity_mass, scaled, {}, comm);
  EXPECT_NEAR(servo.cap, std::sqrt(k / mass), 1e-9 * std::sqrt(k / mass));
  // No deflection: the quotient is undefined and the cap stays.
  m.gp.uy[0] = 0;
  servo.set_cap(m, gravity_mass, gravity_mass, {}, comm);
  EXPECT_NEAR(servo.cap, std::sqrt(k / mass), 1e-9 * std::sqrt(k / mass));
}
