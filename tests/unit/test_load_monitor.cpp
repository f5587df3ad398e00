// The loading stage's load policies: the smoothed load and its peak (LoadMonitor), the load-drop stop
// (LoadDropStop).
#include <gtest/gtest.h>

#include <cmath>

#include "archdem/load_monitor.hpp"

using namespace archdem;

namespace {
constexpr double kLimit = 0.04;                          // displacement limit of the stage, m
constexpr double kWindow = kLoadSmoothFraction * kLimit;  // smoothing travel, m

StageSpec loading_stage(double load_drop) {
  StageSpec s;
  s.kind = StageKind::Loading;
  s.max_displacement = kLimit;
  s.load_drop = load_drop;
  return s;
}
}  // namespace

// A step change of the load from 0 to F, sampled every travel delta, gives the exponential mean over
// travel: F (1 - (1 - delta / window)^k) after k samples, ~ F (1 - exp(-travel / window)).
TEST(LoadMonitor, SmoothedLoadFollowsAStepAsTheExponentialMeanOverTravel) {
  LoadMonitor lm;
  lm.sample(0.0, 0.0, kLimit);
  const double f = 1000.0, delta = kWindow / 1000.0;
  for (int k = 1; k <= 3000; ++k) {
    lm.sample(f, k * delta, kLimit);
    const double expected = f * (1.0 - std::pow(1.0 - delta / kWindow, k));
    ASSERT_NEAR(lm.smooth, expected, 1e-9 * f) << k;
  }
  // Three windows of travel: within 0.1 % of the continuous exponential.
  EXPECT_NEAR(lm.smooth, f * (1.0 - std::exp(-3.0)), 1e-3 * f);
  EXPECT_EQ(lm.raw, f);
}

// The mean moves with travel, not with the number of samples: samples at the same travel (the
// chatter of a platen at rest) leave it where it is; a sample beyond a whole window takes the raw load.
TEST(LoadMonitor, SmoothedLoadMovesWithTravelNotSamples) {
  LoadMonitor lm;
  lm.sample(100.0, 0.001, kLimit);
  EXPECT_EQ(lm.smooth, 100.0);  // the first sample of a stage is taken as it is
  for (int k = 0; k < 50; ++k) lm.sample(500.0, 0.001, kLimit);
  EXPECT_EQ(lm.smooth, 100.0);
  EXPECT_EQ(lm.peak_raw, 500.0);
  lm.sample(300.0, 0.001 + 2 * kWindow, kLimit);
  EXPECT_EQ(lm.smooth, 300.0);
}

// A one-sample spike of +25 % over a hundredth of the window raises the smoothed peak by 0.25 %; the raw
// maximum keeps the spike. sample() reports the new peaks and where they were set.
TEST(LoadMonitor, ShortSpikesDoNotSetThePeak) {
  LoadMonitor lm;
  const double f = 1000.0, delta = kWindow / 100.0;
  EXPECT_TRUE(lm.sample(f, 0.0, kLimit));
  EXPECT_FALSE(lm.sample(f, delta, kLimit));  // equal is not a new peak
  EXPECT_TRUE(lm.sample(1.25 * f, 2 * delta, kLimit));
  EXPECT_NEAR(lm.peak, 1.0025 * f, 1e-9 * f);
  EXPECT_EQ(lm.travel_at_peak, 2 * delta);
  EXPECT_EQ(lm.peak_raw, 1.25 * f);
  EXPECT_FALSE(lm.sample(f, 3 * delta, kLimit));
  EXPECT_NEAR(lm.peak, 1.0025 * f, 1e-9 * f);
}

// Without a displacement limit there is no window: the smoothed load is the raw one.
TEST(LoadMonitor, NoLimitNoSmoothing) {
  LoadMonitor lm;
  lm.sample(1.0, 0.0, 0.0);
  lm.sample(7.0, 1e-9, 0.0);
  EXPECT_EQ(lm.smooth, 7.0);
  EXPECT_EQ(lm.peak, 7.0);
}

// A new stage forgets the samples and the peak; the raw load stays the last one until a sample.
TEST(LoadMonitor, ResetStartsAFreshStage) {
  LoadMonitor lm;
  lm.sample(10.0, 0.0, kLimit);
  lm.sample(20.0, 1.0, kLimit);
  lm.reset();
  EXPECT_EQ(lm.peak, 0.0);
  EXPECT_EQ(lm.peak_raw, 0.0);
  EXPECT_EQ(lm.smooth_at, -1.0);
  EXPECT_EQ(lm.raw, 20.0);
  lm.sample(5.0, 2.0, kLimit);
  EXPECT_EQ(lm.smooth, 5.0);  // first sample of the stage, not a mean with the last stage's
}

// Travel from 0 in steps of `delta` with the load held at `load` below a peak of 100: the first travel at
// which the stop fires (-1: none up to `until`).
double first_firing(LoadDropStop& stop, const StageSpec& s, double load, double delta, double until) {
  for (int k = 0; k * delta <= until; ++k)
    if (stop.fires(s, load, 100.0, k * delta)) return k * delta;
  return -1;
}

// The drop must hold over kLoadDropPersistTravel of the limit, and counts only from kLoadDropMinTravel
// of the limit on: a held drop from the start of loading fires at (min + persist) x limit, not before.
TEST(LoadDropStop, FiresOnlyAfterTheDropHeldOverThePersistTravel) {
  const StageSpec s = loading_stage(0.2);
  const double delta = 1e-6;
  LoadDropStop stop;
  const double at = first_firing(stop, s, 70.0, delta, kLimit);
  const double expected = (kLoadDropMinTravel + kLoadDropPersistTravel) * kLimit;
  EXPECT_GE(at, expected - 1e-12);
  EXPECT_LT(at, expected + 2 * delta);
  EXPECT_GE(stop.since, kLoadDropMinTravel * kLimit - 1e-12);  // armed at the minimum travel
  EXPECT_LT(stop.since, kLoadDropMinTravel * kLimit + 2 * delta);
}

TEST(LoadDropStop, NotArmedBeforeTheMinimumTravel) {
  const StageSpec s = loading_stage(0.2);
  LoadDropStop stop;
  for (int k = 0; k < 1000; ++k) {
    const double d = k * (0.999 * kLoadDropMinTravel * kLimit / 1000);
    EXPECT_FALSE(stop.fires(s, 10.0, 100.0, d));
    EXPECT_EQ(stop.since, -1.0);
  }
}

// One check above the threshold (a recovery, or a spike up) disarms the stop: the persistence travel
// counts again from the next check below.
TEST(LoadDropStop, ARecoveryRestartsThePersistence) {
  const StageSpec s = loading_stage(0.2);
  const double persist = kLoadDropPersistTravel * kLimit, d0 = 0.01;
  LoadDropStop stop;
  EXPECT_FALSE(stop.fires(s, 70.0, 100.0, d0));
  EXPECT_FALSE(stop.fires(s, 70.0, 100.0, d0 + 0.9 * persist));
  EXPECT_FALSE(stop.fires(s, 85.0, 100.0, d0 + 0.95 * persist));  // above 80: no drop
  EXPECT_EQ(stop.since, -1.0);
  EXPECT_FALSE(stop.fires(s, 70.0, 100.0, d0 + persist));
  EXPECT_FALSE(stop.fires(s, 70.0, 100.0, d0 + 1.9 * persist));
  EXPECT_TRUE(stop.fires(s, 70.0, 100.0, d0 + 2.1 * persist));
}

TEST(LoadDropStop, NeverWithoutADropFractionOrAPeak) {
  LoadDropStop stop;
  EXPECT_EQ(first_firing(stop, loading_stage(0.0), 0.0, 1e-5, kLimit), -1.0);
  const StageSpec s = loading_stage(0.2);
  for (int k = 0; k < 4000; ++k) EXPECT_FALSE(stop.fires(s, -1.0, 0.0, k * 1e-5));  // peak 0: nothing to drop from
}
