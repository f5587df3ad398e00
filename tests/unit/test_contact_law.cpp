// Coulomb-slip contact law (paper eqs 3-5): elastic slopes, direct shear peak and residual, tension
// failure, reclosure, dilation. Each check is against the closed-form value of the law.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "archdem/contact_law.hpp"
#include "archdem/model.hpp"

using namespace archdem;

namespace {

JointMaterial joint() {
  JointMaterial j;
  j.kn = 2.0e9;   // Pa/m
  j.ks = 8.0e8;   // Pa/m
  j.friction_deg = 35.0;
  j.cohesion = 1.5e5;  // Pa
  j.tension = 1.0e5;   // Pa
  j.friction_res_deg = 25.0;
  j.cohesion_res = 0.0;
  j.tension_res = 0.0;
  return j;
}

// The law is evaluated in closed form (no iteration), so results match the formulas to round-off:
// a few ulps of the largest term. 1e-12 relative leaves a margin of ~1e3 ulps.
constexpr double kRel = 1e-12;

}  // namespace

TEST(ContactLaw, ElasticNormalSlopeIsKnTimesLength) {
  const JointMaterial j = joint();
  const double L = 0.037;
  for (double overlap : {1e-7, 3e-6, 2e-5}) {
    ContactLawState s;
    coulomb_slip(j, L, overlap, 0.0, s);
    EXPECT_NEAR(s.fn, j.kn * overlap * L, kRel * j.kn * overlap * L);
    EXPECT_EQ(s.fs, 0.0);
    EXPECT_EQ(s.state, kContactIntact);
    EXPECT_EQ(s.failed, 0);
  }
  // Total form: the same overlap gives the same force whatever the path.
  ContactLawState s;
  coulomb_slip(j, L, 5e-6, 0.0, s);
  coulomb_slip(j, L, 1e-6, 0.0, s);
  EXPECT_NEAR(s.fn, j.kn * 1e-6 * L, kRel * j.kn * 1e-6 * L);
}

TEST(ContactLaw, ElasticShearSlopeIsKsTimesLength) {
  const JointMaterial j = joint();
  const double L = 0.05, overlap = 1e-4;  // sn = 2e5 Pa: limit c + sn tan 35 = 2.9e5 Pa, far away
  ContactLawState s;
  double u = 0;
  for (int i = 0; i < 10; ++i) {
    coulomb_slip(j, L, overlap, 1e-7, s);
    u += 1e-7;
    EXPECT_NEAR(s.fs, -j.ks * u * L, kRel * j.ks * u * L);
  }
  EXPECT_NEAR(s.us, u, 1e-15);
  EXPECT_EQ(s.state & kContactSlipPast, 0);
  // Unloading is elastic with the same slope.
  coulomb_slip(j, L, overlap, -4e-7, s);
  EXPECT_NEAR(s.fs, -j.ks * 6e-7 * L, kRel * j.ks * 1e-6 * L);
}

TEST(ContactLaw, DirectShearPeakThenResidual) {
  // Direct shear at constant normal force: sn = kn * overlap. The brief asked for 0.5 %; the law caps
  // the force exactly at the strength (no overshoot by a step increment), so peak and residual are
  // checked to round-off (kRel).
  const JointMaterial j = joint();
  const double L = 0.04, overlap = 2.5e-4;
  const double sn = j.kn * overlap;  // 5e5 Pa
  const double peak = (j.cohesion + sn * std::tan(deg2rad(j.friction_deg))) * L;
  const double residual = (j.cohesion_res + sn * std::tan(deg2rad(j.friction_res_deg))) * L;
  ContactLawState s;
  double fs_max_seen = 0;
  int slip_step = -1;
  const double dus = 5e-5;  // elastic peak displacement peak/(ks L) = 6.25e-4 m: 12.5 steps
  for (int i = 0; i < 100; ++i) {
    coulomb_slip(j, L, overlap, dus, s);
    EXPECT_NEAR(s.fn, sn * L, kRel * sn * L);  // constant normal force throughout
    fs_max_seen = std::max(fs_max_seen, std::abs(s.fs));
    if (slip_step < 0 && (s.state & kContactSlipNow)) slip_step = i;
  }
  ASSERT_GE(slip_step, 0);
  EXPECT_EQ(slip_step, static_cast<int>(std::floor(peak / (j.ks * L * dus))));  // elastic until the peak
  EXPECT_NEAR(fs_max_seen, peak, kRel * peak);
  EXPECT_NEAR(std::abs(s.fs), residual, kRel * residual);
  EXPECT_LT(s.fs, 0.0);  // resists the imposed motion
  EXPECT_EQ(s.failed, 1);
  EXPECT_TRUE(s.state & kContactSlipNow);
  EXPECT_TRUE(s.state & kContactSlipPast);
  EXPECT_FALSE(s.state & kContactTension);
  // Stop shearing and reverse a little: elastic again, slip-now cleared, slip-past kept.
  coulomb_slip(j, L, overlap, -1e-7, s);
  EXPECT_FALSE(s.state & kContactSlipNow);
  EXPECT_TRUE(s.state & kContactSlipPast);
  EXPECT_NEAR(s.fs, -residual + j.ks * L * 1e-7, kRel * residual);
}

TEST(ContactLaw, TensionOpensAtStrengthAndCarriesNothingAfter) {
  const JointMaterial j = joint();
  const double L = 0.03;
  const double u_t = j.tension / j.kn;  // opening at which the bond breaks, 5e-5 m
  ContactLawState s;
  coulomb_slip(j, L, -0.9 * u_t, 0.0, s);  // below the strength: carries tension
  EXPECT_NEAR(s.fn, -0.9 * j.tension * L, kRel * j.tension * L);
  EXPECT_EQ(s.failed, 0);
  EXPECT_FALSE(s.state & kContactOpen);
  coulomb_slip(j, L, -1.01 * u_t, 0.0, s);  // beyond: breaks
  EXPECT_EQ(s.fn, 0.0);
  EXPECT_EQ(s.fs, 0.0);
  EXPECT_EQ(s.failed, 1);
  EXPECT_TRUE(s.state & kContactTension);
  EXPECT_TRUE(s.state & kContactOpen);
  // Back to an opening that the intact bond carried: nothing now (f_t,res = 0).
  coulomb_slip(j, L, -0.5 * u_t, 1e-6, s);
  EXPECT_EQ(s.fn, 0.0);
  EXPECT_EQ(s.fs, 0.0);
  EXPECT_TRUE(s.state & kContactOpen);
}

TEST(ContactLaw, ReclosureAfterTensionFailureCarriesCompressionOnly) {
  const JointMaterial j = joint();
  const double L = 0.03;
  ContactLawState s;
  coulomb_slip(j, L, -2.0 * j.tension / j.kn, 0.0, s);
  ASSERT_EQ(s.failed, 1);
  // Reclose: compression as before (total form), open flag cleared, residual shear strength.
  const double overlap = 1e-4;
  coulomb_slip(j, L, overlap, 0.0, s);
  EXPECT_NEAR(s.fn, j.kn * overlap * L, kRel * j.kn * overlap * L);
  EXPECT_FALSE(s.state & kContactOpen);
  EXPECT_TRUE(s.state & kContactTension);  // history kept
  coulomb_slip(j, L, overlap, 1e-3, s);  // large shear: limit is the residual one, no cohesion
  const double res = j.kn * overlap * std::tan(deg2rad(j.friction_res_deg)) * L;
  EXPECT_NEAR(std::abs(s.fs), res, kRel * res);
  // Open again by a hair: no tension at all.
  coulomb_slip(j, L, -1e-9, 0.0, s);
  EXPECT_EQ(s.fn, 0.0);
  EXPECT_EQ(s.fs, 0.0);
  EXPECT_TRUE(s.state & kContactOpen);
}

TEST(ContactLaw, NoTensionJointOpensAtZero) {
  JointMaterial j = joint();
  j.tension = 0.0;
  ContactLawState s;
  coulomb_slip(j, 0.02, 0.0, 0.0, s);  // touching, no force: open
  EXPECT_EQ(s.fn, 0.0);
  EXPECT_TRUE(s.state & kContactOpen);
  coulomb_slip(j, 0.02, 1e-5, 0.0, s);
  EXPECT_GT(s.fn, 0.0);
  EXPECT_FALSE(s.state & kContactOpen);
}

TEST(ContactLaw, DilationRaisesNormalForceByPlasticSlipTanPsi) {
  JointMaterial j = joint();
  j.dilation_deg = 10.0;
  // Residual = peak here, so that the step after the slip is elastic and the dilation stays put.
  j.cohesion_res = j.cohesion;
  j.friction_res_deg = j.friction_deg;
  const double L = 0.04, overlap = 1e-4, dus = 1e-3;  // one large step far beyond the peak
  ContactLawState s;
  coulomb_slip(j, L, overlap, dus, s);
  const double fn0 = j.kn * overlap * L;
  const double peak = j.cohesion * L + fn0 * std::tan(deg2rad(j.friction_deg));
  const double plastic = (j.ks * L * dus - peak) / (j.ks * L);
  const double dil = plastic * std::tan(deg2rad(j.dilation_deg));
  EXPECT_NEAR(s.dilation, dil, kRel * dil);
  EXPECT_NEAR(s.fn, j.kn * (overlap + dil) * L, kRel * j.kn * (overlap + dil) * L);
  // The dilation stays in the state: the next step's total normal force includes it.
  coulomb_slip(j, L, overlap, 0.0, s);
  EXPECT_NEAR(s.fn, j.kn * (overlap + dil) * L, kRel * j.kn * (overlap + dil) * L);
  // psi = 0 (the paper): no dilation at all.
  j.dilation_deg = 0.0;
  ContactLawState z;
  coulomb_slip(j, L, overlap, dus, z);
  EXPECT_EQ(z.dilation, 0.0);
  EXPECT_NEAR(z.fn, fn0, kRel * fn0);
}

// open_margin is the twin of the law's no-force branches (update_contact_geometry lets a contact with
// a positive margin sleep, so the two must agree): over random joints (with and without bond and
// residual tension), failed or not, and random overlaps and dilations, a positive margin means the law
// gives no force, sets the open bit and changes nothing else but `failed` of a never-bonded contact,
// and gives no force again on the next step at the same overlap (with the residual tension it now
// holds); a margin below zero (beyond round-off) means the law does not take a no-force branch from
// that next step on (so the margin is also no smaller than it need be). An
// intact bond with tension (-inf) is exercised too.
TEST(ContactLaw, OpenMarginAgreesWithTheLaw) {
  std::uint64_t x = 12345;
  auto u = [&x]() {  // xorshift in [0, 1): deterministic, no <random> state to share
    x ^= x << 13; x ^= x >> 7; x ^= x << 17;
    return static_cast<double>(x >> 11) * (1.0 / 9007199254740992.0);
  };
  const double L = 0.05;
  long open = 0, closed = 0, bonded = 0;
  for (int n = 0; n < 20000; ++n) {
    JointMaterial j = joint();
    j.tension = u() < 0.5 ? 0.0 : 1.0e5 * u();
    j.tension_res = u() < 0.5 ? 0.0 : 2.0e4 * u();
    const bool failed = u() < 0.7;
    const double overlap = (u() - 0.5) * 2e-4, dilation = u() < 0.5 ? 0.0 : 2e-5 * u();
    const double margin = open_margin(j, failed, overlap, dilation);
    ContactLawState s;
    s.fs = 1e3 * (u() - 0.5);
    s.failed = failed ? 1 : 0;
    s.dilation = dilation;
    coulomb_slip(j, L, overlap, 1e-7, s);
    if (margin == -std::numeric_limits<double>::infinity()) {
      ++bonded;
      EXPECT_TRUE(!failed && j.tension != 0.0);
    } else if (margin > 0) {
      ++open;
      EXPECT_EQ(s.fn, 0.0) << "margin " << margin;
      EXPECT_EQ(s.fs, 0.0) << "margin " << margin;
      EXPECT_TRUE(s.failed == (failed ? 1 : 0) || (!failed && j.tension == 0.0));
      EXPECT_NE(s.state & kContactOpen, 0);
      coulomb_slip(j, L, overlap, 1e-7, s);
      EXPECT_EQ(s.fn, 0.0) << "next step, margin " << margin << ", tension_res " << j.tension_res;
      EXPECT_EQ(s.fs, 0.0) << "next step, margin " << margin;
    } else if (margin < -1e-12 * (std::abs(overlap) + dilation + 1e-9)) {
      ++closed;
      // The margin is exact once a never-bonded contact carries its residual tension: from the next step.
      coulomb_slip(j, L, overlap, 1e-7, s);
      EXPECT_EQ(s.state & kContactOpen, 0) << "margin " << margin;
    }
  }
  EXPECT_GT(open, 3000);
  EXPECT_GT(closed, 3000);
  EXPECT_GT(bonded, 1000);
}

// The law's energy output (ContactLawState::dissipated; docs/theory.md, "Energy"): nothing in an
// elastic step; in steady sliding (the force already at its limit fs_max) exactly fs_max |dus|, the
// work of friction; when a bond breaks in tension, the energy the spring held plus the work it absorbed
// while its force fell from fn_old to 0 over the step (trapezoidal rule): fn_old overlap_new / 2.
TEST(ContactLaw, DissipationIsZeroElasticFrictionWorkInSlidingAndReleasedEnergyAtBreak) {
  const JointMaterial j = joint();
  const double L = 0.05, overlap = 1e-5;
  ContactLawState s;
  coulomb_slip(j, L, overlap, 0.0, s);
  coulomb_slip(j, L, overlap, 1e-7, s);  // elastic: |fs| = ks L 1e-7 = 4 N/m, far below the limit
  EXPECT_EQ(s.dissipated, 0.0);
  ASSERT_EQ(s.state & kContactSlipNow, 0);
  for (int k = 0; k < 400 && !(s.state & kContactSlipNow); ++k) coulomb_slip(j, L, overlap, 1e-6, s);
  ASSERT_TRUE(s.state & kContactSlipNow);
  coulomb_slip(j, L, overlap, 1e-6, s);  // now residual strength, at its limit from the step before
  coulomb_slip(j, L, overlap, 1e-6, s);
  const double fs_max = j.kn * overlap * L * std::tan(deg2rad(j.friction_res_deg));  // c_res = 0
  EXPECT_NEAR(std::abs(s.fs), fs_max, kRel * fs_max);
  EXPECT_NEAR(s.dissipated, fs_max * 1e-6, kRel * fs_max * 1e-6);
  EXPECT_EQ(s.released, 0.0);
  // Bond break: a fresh bonded contact pulled past its tensile strength in one step.
  ContactLawState t;
  const double pull = -0.9 * j.tension / j.kn;  // 90 % of the strength: holds
  coulomb_slip(j, L, pull, 0.0, t);
  ASSERT_FALSE(t.failed);
  const double released = 0.5 * t.fn * (2.0 * pull);  // twice the held fn^2 / 2 kn L: the pull doubled
  ASSERT_GT(released, 0.0);
  coulomb_slip(j, L, 2.0 * pull, 0.0, t);
  ASSERT_TRUE(t.failed);
  EXPECT_NEAR(t.released, released, kRel * released);
  EXPECT_EQ(t.dissipated, 0.0);  // no slip
  coulomb_slip(j, L, 2.0 * pull, 0.0, t);  // open and empty: nothing more to release
  EXPECT_EQ(t.released, 0.0);
}
