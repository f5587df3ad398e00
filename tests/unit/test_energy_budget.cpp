// The energy budget's exact totals (EnergyBudget): the high/low words, the out-of-range rule, the
// interval sums.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "archdem/energy_budget.hpp"

using namespace archdem;

namespace {
// A budget at the fixed-point scale 2^exponent, counting from step 0 (what start() sets up).
EnergyBudget budget_at(int exponent) {
  EnergyBudget b;
  b.words.assign(EnergyBudget::kStateSize, 0);
  b.words[0] = exponent;
  EXPECT_TRUE(b.resume());
  return b;
}

__int128 total_units(const EnergyBudget& b, int k) {
  const __int128 hi = b.words[2 + k], lo = b.words[2 + kEnergyChannels + k];
  return hi * (__int128{1} << EnergyBudget::kLowBits) + lo;
}
}  // namespace

// Intervals of up to +-2^61 units each (the largest apply() accepts), 200k of them: the two words hold
// the exact integer total far beyond int64 (here up to ~2^70), the low word stays in [0, 2^40), and
// total() is that integer correctly rounded, times the scale.
TEST(EnergyBudget, HighLowCarryGivesTheExactTotalOverManyIntervals) {
  constexpr int kExponent = 30;
  EnergyBudget b = budget_at(kExponent);
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<std::int64_t> term(-(std::int64_t{1} << 61), std::int64_t{1} << 61);
  __int128 exact[kEnergyChannels] = {};
  for (int n = 0; n < 200000; ++n) {
    std::int64_t v[EnergyBudget::kWords] = {};
    for (int k = 0; k < kEnergyChannels; ++k) {
      // Channel 0 only grows (as the body work does), the others wander around zero.
      v[k] = k == 0 ? (term(rng) >> 1) + (std::int64_t{1} << 60) : term(rng);
      exact[k] += v[k];
    }
    b.apply(v);
    for (int k = 0; k < kEnergyChannels; ++k) {
      const std::int64_t lo = b.words[2 + kEnergyChannels + k];
      ASSERT_TRUE(lo >= 0 && lo < (std::int64_t{1} << EnergyBudget::kLowBits)) << n;
    }
  }
  EXPECT_GT(exact[0], __int128{1} << 70);
  for (int k = 0; k < kEnergyChannels; ++k) {
    EXPECT_TRUE(total_units(b, k) == exact[k]) << k;
    EXPECT_EQ(b.total(k), std::ldexp(static_cast<double>(exact[k]), -kExponent)) << k;
  }
  EXPECT_EQ(b.from_step(123), 0);
}

// A term out of range, or an interval beyond +-2^61 units, marks the budget unknown for good.
TEST(EnergyBudget, OutOfRangeMakesTheBudgetUnknown) {
  for (int which = 0; which < 2; ++which) {
    EnergyBudget b = budget_at(10);
    std::int64_t v[EnergyBudget::kWords] = {};
    v[kEnergyDamping] = 5;
    b.apply(v);
    EXPECT_EQ(b.total(kEnergyDamping), 5.0 / 1024);
    if (which == 0) v[kEnergyChannels] = 1;                            // a term out of range
    else v[kEnergyBodyWork] = (std::int64_t{1} << 61) + 1;             // an interval out of range
    b.apply(v);
    EXPECT_TRUE(std::isnan(b.total(kEnergyDamping)));
    EXPECT_EQ(b.from_step(9), -1);
    const std::int64_t fine[EnergyBudget::kWords] = {1, 1, 1, 1, 1, 1, 1, 1, 0};
    b.apply(fine);
    EXPECT_TRUE(std::isnan(b.total(kEnergyBodyWork)));
  }
}

// Without a budget (an older checkpoint): no totals, counting from the current step, resume() refuses.
TEST(EnergyBudget, NoBudgetBeforeStart) {
  EnergyBudget b;
  EXPECT_EQ(b.total(kEnergyBodyWork), 0.0);
  EXPECT_EQ(b.from_step(42), 42);
  EXPECT_FALSE(b.resume());
}

// local() turns the owned gridpoints' and contacts' interval sums into integers and resets them; flush()
// adds them to the totals; a copy of the words (a checkpoint) resumes the same totals.
TEST(EnergyBudget, IntervalSumsOfOwnedEntitiesOnly) {
  EnergyBudget b = budget_at(20);
  b.work.assign(3);
  b.work.w[kEnergyBodyWork] = {1.0, 0.5, 0.25};
  b.work.w[kEnergyDamping] = {0.125, 8.0, 0.0};
  Contacts contacts;
  contacts.corner = {0, 1};
  b.contact_slip = {0.75, 100.0};
  b.contact_release = {0.0, 100.0};
  const std::vector<std::uint8_t> owned = {1, 0, 1};  // gridpoint 1 is a ghost
  SerialCommunicator comm;
  b.flush(contacts, owned, comm);
  EXPECT_EQ(b.total(kEnergyBodyWork), 1.25);
  EXPECT_EQ(b.total(kEnergyDamping), 0.125);
  EXPECT_EQ(b.total(kEnergyContactSlip), 0.75);
  EXPECT_EQ(b.total(kEnergyContactRelease), 0.0);
  EXPECT_EQ(b.work.w[kEnergyBodyWork][0], 0.0);  // reset
  EXPECT_EQ(b.contact_slip[1], 0.0);
  b.work.w[kEnergyBodyWork][2] = 0.25;
  b.flush(contacts, owned, comm);
  EXPECT_EQ(b.total(kEnergyBodyWork), 1.5);
  EnergyBudget restarted;
  restarted.words = b.words;
  ASSERT_TRUE(restarted.resume());
  for (int k = 0; k < kEnergyChannels; ++k) EXPECT_EQ(restarted.total(k), b.total(k));
}

// The derived entries of the budget by name close the balance of a lossless exchange.
TEST(EnergyBudget, SummaryBalance) {
  double ch[kEnergyChannels] = {}, st[kEnergyStores] = {};
  ch[kEnergyBodyWork] = 10.0;   // gravity did 10 J/m of work
  ch[kEnergyZoneWork] = 6.0;    // of which the zones absorbed 6, 1 of it plastic
  ch[kEnergyDamping] = 1.0;
  st[kEnergyZoneStrain] = 5.0;
  st[kEnergyKinetic] = 3.0;
  const auto out = energy_budget_summary(ch, st);
  auto get = [&](const std::string& name) {
    for (const auto& [n, v] : out)
      if (n == name) return v;
    ADD_FAILURE() << name;
    return std::nan("");
  };
  EXPECT_EQ(get("body_work"), 10.0);
  EXPECT_EQ(get("kinetic"), 3.0);
  EXPECT_EQ(get("zone_dissipated"), 1.0);
  EXPECT_EQ(get("contact_generated"), 0.0);
  EXPECT_EQ(get("balance_error"), 0.0);
}
