// The deepest contact overlap seen at re-detections (OverlapStats).
#include <gtest/gtest.h>

#include <algorithm>

#include "archdem/overlap_stats.hpp"

using namespace archdem;

namespace {
// A second rank as seen through the max-reduction: its deepest overlap joins this rank's.
class TwoRankMax final : public Communicator {
 public:
  double other = 0;  // the other rank's value of the reduced quantity
  int rank() const override { return 0; }
  int size() const override { return 2; }
  void max(std::span<double> v) override {
    for (double& x : v) x = std::max(x, other);
  }
  void min(std::span<double>) override {}
  void sum(std::span<std::int64_t>) override {}
  void barrier() override {}
  bool any(bool flag) override { return flag; }
};

Contacts with_gaps(std::vector<double> gaps) {
  Contacts c;
  c.gap = std::move(gaps);
  return c;
}
}  // namespace

// The overlap is -gap of the deepest contact; open contacts (gap > 0) are no overlap, so the statistic
// never goes below 0. It only grows, and keeps the step at which it was first reached.
TEST(OverlapStats, KeepsTheDeepestOverlapAndTheStepItWasFirstSeen) {
  SerialCommunicator comm;
  OverlapStats st;
  st.observe(with_gaps({1e-3, 2e-4}), 10, comm);  // all open
  EXPECT_EQ(st.max, 0.0);
  EXPECT_EQ(st.step, -1);
  st.observe(with_gaps({1e-3, -2e-5, -7e-5, 0.0}), 20, comm);
  EXPECT_EQ(st.max, 7e-5);
  EXPECT_EQ(st.step, 20);
  st.observe(with_gaps({-3e-5}), 30, comm);  // shallower: unchanged
  EXPECT_EQ(st.max, 7e-5);
  EXPECT_EQ(st.step, 20);
  st.observe(with_gaps({-7e-5}), 40, comm);  // as deep: the first step stays
  EXPECT_EQ(st.step, 20);
  st.observe(with_gaps({-9e-5, 1.0}), 50, comm);
  EXPECT_EQ(st.max, 9e-5);
  EXPECT_EQ(st.step, 50);
}

// The maximum is over ranks: a rank without contacts, or with shallower ones, reports the other rank's.
TEST(OverlapStats, TheMaximumIsOverRanks) {
  TwoRankMax comm;
  OverlapStats st;
  comm.other = 4e-4;
  st.observe(with_gaps({}), 7, comm);
  EXPECT_EQ(st.max, 4e-4);
  EXPECT_EQ(st.step, 7);
  comm.other = 1e-4;
  st.observe(with_gaps({-6e-4}), 8, comm);
  EXPECT_EQ(st.max, 6e-4);
  EXPECT_EQ(st.step, 8);
}

// mark_peak snapshots the statistic when the peak load is set; later overlaps do not move the snapshot.
TEST(OverlapStats, SnapshotAtThePeak) {
  SerialCommunicator comm;
  OverlapStats st;
  st.observe(with_gaps({-2e-5}), 1, comm);
  st.mark_peak();
  st.observe(with_gaps({-5e-5}), 2, comm);
  EXPECT_EQ(st.at_peak, 2e-5);
  EXPECT_EQ(st.max, 5e-5);
}
