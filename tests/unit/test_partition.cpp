// METIS partition of the zone graph (src/parallel/partition): coverage, ownership rule, edge cut,
// determinism. No MPI needed.
#include <gtest/gtest.h>

#include <set>

#include "archdem/contact_detection.hpp"
#include "mpi/test_model.hpp"
#include "parallel/partition.hpp"

namespace archdem {
namespace {

Model detected_model() {
  CaseSpec c = testing::stacked_blocks_case();
  detect_contacts(c.model, true);
  return c.model;
}

TEST(Partition, OneRankMakesNoCutAndOwnsEverything) {
  const Model m = detected_model();
  const Partition p = partition_model(m, 1);
  EXPECT_EQ(p.edge_cut, 0);
  EXPECT_DOUBLE_EQ(p.imbalance, 1.0);
  for (int r : p.zone_part) EXPECT_EQ(r, 0);
  for (int r : p.gp_owner) EXPECT_EQ(r, 0);
}

TEST(Partition, EveryEntityHasOneOwnerInRangeAndTheLowestZoneRuleHolds) {
  const Model m = detected_model();
  for (int parts : {2, 3}) {
    const Partition p = partition_model(m, parts);
    ASSERT_EQ(p.zone_part.size(), m.zones.size());
    ASSERT_EQ(p.gp_owner.size(), m.gp.size());
    std::set<int> used;
    for (int r : p.zone_part) {
      EXPECT_GE(r, 0);
      EXPECT_LT(r, parts);
      used.insert(r);
    }
    // 76 zones over 2 or 3 parts within a few percent of balance: no part can be empty.
    EXPECT_EQ(static_cast<int>(used.size()), parts);
    // Owner of a gridpoint = part of its first (lowest-gid) zone.
    std::vector<int> first(m.gp.size(), -1);
    for (std::size_t e = 0; e < m.zones.size(); ++e)
      for (Index g : m.zones.gp[e])
        if (first[g] < 0) first[g] = static_cast<int>(e);
    for (std::size_t i = 0; i < m.gp.size(); ++i) {
      ASSERT_GE(first[i], 0);
      EXPECT_EQ(p.gp_owner[i], p.zone_part[first[i]]);
    }
    // Imbalance >= 1 by definition; METIS' default tolerance is 3% on the vertex weights, and the
    // coarse graph (76 vertices, weights up to 1 + 4 contacts * 4) may need a few percent more.
    EXPECT_GE(p.imbalance, 1.0);
    EXPECT_LT(p.imbalance, 1.3);
    // Balanced parts cannot follow block boundaries alone (the base and the multi-zone block hold
    // most zones), so some zone-graph edge is cut.
    EXPECT_GT(p.edge_cut, 0);
  }
}

TEST(Partition, IsDeterministic) {
  const Model m = detected_model();
  const Partition a = partition_model(m, 3), b = partition_model(m, 3);
  EXPECT_EQ(a.zone_part, b.zone_part);
  EXPECT_EQ(a.edge_cut, b.edge_cut);
}

TEST(Partition, MoreRanksThanZonesIsAnInputError) {
  const Model m = detected_model();
  EXPECT_THROW(partition_model(m, static_cast<int>(m.zones.size()) + 1), InputError);
}

}  // namespace
}  // namespace archdem
