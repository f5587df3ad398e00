// The stages of contact detection one by one (src/contact/detection_stages.hpp): the candidate search
// against brute force, the query-radius deepening from the previous list, the pieces of the contact
// lengths, twin merging and the history carried over to the new contact list.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <set>
#include <tuple>
#include <utility>
#include <vector>

#include "archdem/contact_detection.hpp"
#include "archdem/model.hpp"
#include "ring_blocks.hpp"
#include "contact/contact_lengths.hpp"
#include "contact/detection_stages.hpp"

using namespace archdem;
using namespace archdem::contact;

namespace {

using archdem::testing::Pt;

using archdem::testing::add_block;
using archdem::testing::empty_model;

// Rectangle x0..x1 x y0..y1 (CCW from the lower left) with extra gridpoints on side i at parameters ts[i].
std::vector<Pt> rect(double x0, double y0, double x1, double y1, const std::vector<std::vector<double>>& ts = {}) {
  const std::vector<Pt> corners = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  std::vector<Pt> out;
  for (std::size_t i = 0; i < 4; ++i) {
    const Pt a = corners[i], b = corners[(i + 1) % 4];
    out.push_back(a);
    if (i < ts.size())
      for (double t : ts[i]) out.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
  }
  return out;
}

void translate(Model& m, Index b, double dx, double dy) {
  for (Index p = m.blocks.ring_offset[b]; p < m.blocks.ring_offset[b + 1]; ++p) {
    m.gp.x[m.blocks.ring_gp[p]] += dx;
    m.gp.y[m.blocks.ring_gp[p]] += dy;
  }
}

// Distance of point p from segment a -> b, by the foot of the perpendicular (clamped), with hypot.
double segment_distance(Pt p, Pt a, Pt b) {
  const double ex = b[0] - a[0], ey = b[1] - a[1], l = std::hypot(ex, ey);
  if (!(l > 0)) return std::hypot(p[0] - a[0], p[1] - a[1]);
  const double s = std::clamp(((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / l, 0.0, l);
  return std::hypot(p[0] - a[0] - s * ex / l, p[1] - a[1] - s * ey / l);
}

// A field of small random quadrilaterals (convex, CCW) with gaps of order d between them, some
// overlapping.
Model random_field(double d, unsigned seed) {
  Model m = empty_model(d);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.6 * d, 0.6 * d);
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const double x = 0.1 * i, y = 0.1 * j, s = 0.1 - d;
      std::vector<Pt> q = {{x, y}, {x + s, y}, {x + s, y + s}, {x, y + s}};
      for (Pt& p : q) {
        p[0] += jitter(rng);
        p[1] += jitter(rng);
      }
      add_block(m, q);
    }
  return m;
}

}  // namespace

// The candidate search's edges are exactly those within the reach of the corner: every edge of another
// block nearer than the reach (less a relative 1e-6, far above the round-off of either distance
// formula) is found, none farther (plus 1e-6) is, the corner's own block never, for a deepened reach
// too, and the set is the same for any grid cell size.
TEST(ContactStages, EdgesWithinReachAreExactlyTheEdgesWithinTheRadiusAgainstBruteForce) {
  const double d = 0.01;
  Model m = random_field(d, 7);
  const Ring ring = index_rings(m);
  const DetectionScales s = detection_scales(d);
  const EdgeGrid fine = build_edge_grid(m, ring, 0.5 * d), coarse = build_edge_grid(m, ring, 1e6);
  std::vector<std::pair<Index, Index>> scratch, got, got_coarse;
  int near_total = 0;
  for (double extra : {0.0, 2.5 * d}) {
    const Reach reach = corner_reach(s, extra);
    const double radius = std::sqrt(reach.dist2);
    EXPECT_NEAR(radius, 3 * d + extra, 1e-9 * (3 * d + extra));  // the squared reach carries 1e-9
    for (Index p = 0; p < static_cast<Index>(m.blocks.ring_gp.size()); ++p) {
      const Index corner = m.blocks.ring_gp[p], a = ring.owner[p];
      const Pt pt = {m.gp.x[corner], m.gp.y[corner]};
      edges_within_reach(m, fine, ring, pt[0], pt[1], a, reach, scratch, got);
      edges_within_reach(m, coarse, ring, pt[0], pt[1], a, reach, scratch, got_coarse);
      EXPECT_EQ(got, got_coarse);
      EXPECT_TRUE(std::is_sorted(got.begin(), got.end()));
      const std::set<std::pair<Index, Index>> set(got.begin(), got.end());
      EXPECT_EQ(set.size(), got.size());
      for (Index b = 0; b < static_cast<Index>(m.blocks.size()); ++b)
        for (Index k = 0; k < m.blocks.ring_size(b); ++k) {
          const Index q = m.blocks.ring_offset[b] + k;
          const Index g0 = m.blocks.ring_gp[q], g1 = m.blocks.ring_gp[ring.next(m, q)];
          const double dist = segment_distance(pt, {m.gp.x[g0], m.gp.y[g0]}, {m.gp.x[g1], m.gp.y[g1]});
          const bool in = set.count({b, k}) > 0;
          if (b == a) EXPECT_FALSE(in);
          else if (dist < radius * (1 - 1e-6)) EXPECT_TRUE(in) << "corner " << p << " edge " << b << ":" << k;
          else if (dist > radius * (1 + 1e-6)) EXPECT_FALSE(in) << "corner " << p << " edge " << b << ":" << k;
        }
      near_total += static_cast<int>(got.size());
    }
  }
  EXPECT_GT(near_total, 100);  // the field is dense enough for the test to mean something
}

// The candidates are, in key order and once each, the (corner, block) pairs whose geometry measured
// against all of B's edges has a gap within d (+ tol): the reach loses no contact.
TEST(ContactStages, CandidatesAreThePairsWithinDAgainstBruteForce) {
  const double d = 0.01;
  Model m = random_field(d, 11);
  const Ring ring = index_rings(m);
  const DetectionScales s = detection_scales(d);
  const EdgeGrid grid = build_edge_grid(m, ring, default_cell_size(m, ring));
  const std::vector<double> deeper(m.blocks.ring_gp.size(), 0.0);
  const std::vector<Candidate> found = find_candidates(m, ring, grid, deeper, s);
  for (std::size_t i = 1; i < found.size(); ++i)
    EXPECT_LT(std::tie(found[i - 1].key_corner, found[i - 1].key_block), std::tie(found[i].key_corner, found[i].key_block));
  std::vector<std::tuple<GlobalId, GlobalId, double>> brute;
  for (Index p = 0; p < static_cast<Index>(m.blocks.ring_gp.size()); ++p) {
    const Index a = ring.owner[p];
    for (Index b = 0; b < static_cast<Index>(m.blocks.size()); ++b) {
      if (b == a) continue;
      std::vector<Index> all(static_cast<std::size_t>(m.blocks.ring_size(b)));
      for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<Index>(k);
      Geometry g;
      if (!corner_geometry_among(m, a, p - m.blocks.ring_offset[a], b, all, d, g) || g.gap > d + s.tol) continue;
      brute.emplace_back(m.gp.gid[m.blocks.ring_gp[p]], m.blocks.gid[b], g.gap);
    }
  }
  std::sort(brute.begin(), brute.end());
  ASSERT_EQ(found.size(), brute.size());
  ASSERT_GT(found.size(), 20u);
  for (std::size_t i = 0; i < found.size(); ++i) {
    EXPECT_EQ(found[i].key_corner, std::get<0>(brute[i]));
    EXPECT_EQ(found[i].key_block, std::get<1>(brute[i]));
    EXPECT_EQ(found[i].g.gap, std::get<2>(brute[i]));  // the same features, the same numbers
    EXPECT_EQ(find_candidate(found, found[i].key_corner, found[i].key_block), static_cast<std::ptrdiff_t>(i));
  }
  EXPECT_EQ(find_candidate(found, -5, 0), -1);
}

// A corner's reach grows by its deepest old overlap beyond d, and its absorbed twin's with it; within d
// it stays the 3 d reach bit for bit.
TEST(ContactStages, QueryDeepeningFollowsTheDeepestOldOverlapBeyondD) {
  const double d = 0.01;
  Model m = empty_model(d);
  add_block(m, rect(0, 0, 1, 1));
  add_block(m, rect(1, 0, 2, 1));
  index_rings(m);
  Contacts& c = m.contacts;
  c.resize(4);
  const double gaps[4] = {-0.5 * d, -2.5 * d, -1.5 * d, -3.0 * d};
  const Index corners[4] = {0, 1, 1, 5};
  for (int i = 0; i < 4; ++i) {
    c.corner[i] = corners[i];
    c.gap[i] = gaps[i];
    c.twin[i] = -1;
  }
  c.twin[3] = 2;  // corner 5 absorbed corner gid 2 (gridpoint 2) as its twin
  const std::vector<double> deeper = query_deepening(m, c);
  ASSERT_EQ(deeper.size(), 8u);
  EXPECT_EQ(deeper[0], 0.0);  // 0.5 d: within d
  EXPECT_DOUBLE_EQ(deeper[1], 1.5 * d);  // the deeper of its two contacts
  EXPECT_DOUBLE_EQ(deeper[5], 2.0 * d);
  EXPECT_DOUBLE_EQ(deeper[2], 2.0 * d);  // the twin shares its keeper's overlap
  for (int p : {3, 4, 6, 7}) EXPECT_EQ(deeper[p], 0.0);
  const DetectionScales s = detection_scales(d);
  const Reach plain = corner_reach(s, 0.0);
  EXPECT_EQ(plain.grid_radius, s.query_radius);
  EXPECT_EQ(plain.dist2, 9.0 * d * d * (1.0 + 1e-9));
  EXPECT_GT(corner_reach(s, deeper[1]).grid_radius, 4.5 * d);
}

// The band of a half-edge: a face of B parallel to the half-edge counts over the half-edge's extent
// while it lies between depth inside A and d outside; the union of pieces is disjoint and sorted and
// measures what the pieces cover.
TEST(ContactStages, HalfEdgeBandClipsAndIntervalsMerge) {
  const double d = 0.01;
  HalfEdge h{};
  h.ox = 0;
  h.oy = 0;
  h.tx = 1;
  h.ty = 0;
  h.nx = 0;
  h.ny = -1;  // A above the half-edge, its outside below
  h.half = 0.5;
  h.depth = 3 * d;
  const double tol = 1e-7 * d, out = d + tol;
  // B's face at offset n along h's outward normal (y = -n): from 2.9 d inside A to 0.9 d outside.
  for (double n : {-2.9 * d, -0.5 * d, 0.0, 0.9 * d}) {
    std::vector<Interval> got;
    clip_to_band(h, 1.0, -n, -1.0, -n, tol, out, got);
    ASSERT_EQ(got.size(), 1u) << n;
    EXPECT_DOUBLE_EQ(got[0].first, 0.0);
    EXPECT_DOUBLE_EQ(got[0].second, 0.5);
  }
  for (double n : {-3.1 * d, 1.1 * d}) {  // beyond the band: nothing
    std::vector<Interval> got;
    clip_to_band(h, 1.0, -n, -1.0, -n, tol, out, got);
    EXPECT_TRUE(got.empty()) << n;
  }
  // A tilted face crossing the band's outer edge at s = 0.25: only the part inside counts.
  std::vector<Interval> tilted;
  clip_to_band(h, 0.0, 0.0, 0.5, -2 * d, tol, out, tilted);
  ASSERT_EQ(tilted.size(), 1u);
  EXPECT_NEAR(tilted[0].first, 0.0, 1e-12);
  EXPECT_NEAR(tilted[0].second, 0.25 * (1 + 1e-7), 1e-9);
  std::vector<Interval> v = {{0.3, 0.4}, {0.0, 0.1}, {0.05, 0.2}, {0.35, 0.5}, {0.6, 0.6}, {0.2, 0.25}};
  merge_intervals(v);
  const std::vector<Interval> want = {{0.0, 0.25}, {0.3, 0.5}};
  EXPECT_EQ(v, want);
}

// Lengths: the two sides of a closed joint add up to its length once, whether the gridpoints match or
// not, and a corner pressed onto the middle of a face (little of its edges over B) is lone and gets
// half its shorter edge.
TEST(ContactStages, ContactLengthsAddUpToTheJointAndTopUpALoneCorner) {
  const double d = 0.01;
  for (const auto& ts : {std::vector<std::vector<double>>{{}, {}, {}, {0.25, 0.5}},
                         std::vector<std::vector<double>>{{}, {}, {}, {0.1, 0.35, 0.61}}}) {
    Model m = empty_model(d);
    add_block(m, rect(0, 0, 1, 1, {{}, {0.2, 0.7}, {}, {}}));
    add_block(m, rect(1, 0, 2, 1, ts));
    const Ring ring = index_rings(m);
    const DetectionScales s = detection_scales(d);
    const EdgeGrid grid = build_edge_grid(m, ring, default_cell_size(m, ring));
    const std::vector<Candidate> found = find_candidates(m, ring, grid, std::vector<double>(m.blocks.ring_gp.size(), 0.0), s);
    const ContactLengths l = contact_lengths(m, ring, grid, found, s);
    ASSERT_EQ(l.length.size(), found.size());
    double sum = 0;
    for (double x : l.length) sum += x;
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
  Model m = empty_model(d);
  add_block(m, rect(0, 0, 1, 1));
  // A triangle's tip 0.2 d above B's face (its arc, 0.53 d above the tip, within d of the face).
  add_block(m, {{0.5, 1.0 + 0.2 * d}, {0.7, 1.3}, {0.3, 1.3}});
  const Ring ring = index_rings(m);
  const DetectionScales s = detection_scales(d);
  const EdgeGrid grid = build_edge_grid(m, ring, default_cell_size(m, ring));
  const std::vector<Candidate> found = find_candidates(m, ring, grid, std::vector<double>(m.blocks.ring_gp.size(), 0.0), s);
  ASSERT_EQ(found.size(), 1u);
  const ContactLengths l = contact_lengths(m, ring, grid, found, s);
  EXPECT_EQ(l.lone[0], 1);
  EXPECT_NEAR(l.length[0], 0.5 * std::hypot(0.2, 0.3 - 0.2 * d), 1e-12);
}

// Twin merging merges exactly the matched pairs of the mesh (a corner whose facing-edge end had its
// reference position): each pair becomes its keeper, carrying both lengths and naming the other as
// its twin; an unmatched candidate passes unchanged. A pair that was two contacts at the last
// detection stays two.
TEST(ContactStages, TwinMergingMergesExactlyTheMatchedPairs) {
  const double d = 0.01;
  Model m = empty_model(d);
  add_block(m, rect(0, 0, 1, 1, {{}, {0.5}, {}, {}}));         // A: matched with B at (1, 0), (1, 0.5), (1, 1)
  add_block(m, rect(1, 0, 2, 1.4, {{}, {}, {}, {0.4 / 1.4, 0.9 / 1.4}}));  // B: (1, 1.4) has no partner
  const Ring ring = index_rings(m);
  const DetectionScales s = detection_scales(d);
  const EdgeGrid grid = build_edge_grid(m, ring, default_cell_size(m, ring));
  const std::vector<Candidate> found = find_candidates(m, ring, grid, std::vector<double>(m.blocks.ring_gp.size(), 0.0), s);
  const ContactLengths lengths = contact_lengths(m, ring, grid, found, s);
  const Contacts none;
  const OldContacts old = index_old_contacts(m, none);
  const MergedCandidates merged = merge_twins(m, ring, found, lengths, old, true, s);
  // Brute force: pairs of candidates (P, B), (Q, A) with P, Q at one reference position.
  int pairs = 0;
  for (std::size_t i = 0; i < found.size(); ++i)
    for (std::size_t j = i + 1; j < found.size(); ++j) {
      const Index p = found[i].corner, q = found[j].corner;
      const bool at_one_point = std::hypot(m.gp.x0[p] - m.gp.x0[q], m.gp.y0[p] - m.gp.y0[q]) < 1e-12;
      if (found[i].a == found[j].b && found[i].b == found[j].a && at_one_point) ++pairs;
    }
  EXPECT_EQ(pairs, 3);
  ASSERT_EQ(merged.found.size(), found.size() - pairs);
  double before = 0, after = 0;
  for (double x : lengths.length) before += x;
  for (double x : merged.lengths.length) after += x;
  EXPECT_NEAR(after, before, 1e-12);
  int twins = 0;
  for (std::size_t i = 0; i < merged.found.size(); ++i) {
    const Candidate& f = merged.found[i];
    const std::ptrdiff_t k = find_candidate(found, f.key_corner, f.key_block);
    ASSERT_GE(k, 0);
    if (merged.twin_of[i] < 0) {
      EXPECT_EQ(merged.lengths.length[i], lengths.length[k]);
      continue;
    }
    ++twins;
    const Index q = static_cast<Index>(merged.twin_of[i]);  // gid == index here
    EXPECT_NEAR(m.gp.x0[q], m.gp.x0[f.corner], 1e-12);
    EXPECT_NEAR(m.gp.y0[q], m.gp.y0[f.corner], 1e-12);
    const std::ptrdiff_t t = find_candidate(found, merged.twin_of[i], m.blocks.gid[f.a]);
    ASSERT_GE(t, 0);
    EXPECT_EQ(merged.lengths.length[i], lengths.length[k] + lengths.length[t]);
  }
  EXPECT_EQ(twins, pairs);
  // Both halves of every pair were contacts at the last detection (split): no merging after the start.
  Contacts split;
  split.resize(found.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    split.corner[i] = found[i].corner;
    split.block_a[i] = found[i].a;
    split.block_b[i] = found[i].b;
  }
  const OldContacts old_split = index_old_contacts(m, split);
  EXPECT_EQ(merge_twins(m, ring, found, lengths, old_split, false, s).found.size(), found.size());
}

// The new list keeps the history of every contact whose key persists (forces, shear, state, failure,
// reference gap and applied length), gives the others their birth state, and counts them.
TEST(ContactStages, NewContactListCarriesTheHistoryOfPersistingKeys) {
  const double d = 0.01;
  Model m = empty_model(d);
  add_block(m, rect(0, 0, 1, 1));
  add_block(m, rect(0.2, 1 + 0.2 * d, 0.6, 1.4));
  ASSERT_EQ(detect_contacts(m, true).contacts, 2);
  // History on one of the two; a third, stale contact that no longer exists.
  Contacts& c = m.contacts;
  c.resize(3);
  c.corner[2] = 0;
  c.block_a[2] = 0;
  c.block_b[2] = 1;
  c.fn[0] = 123.0;
  c.fs[0] = -4.5;
  c.us[0] = 1e-4;
  c.state[0] = kContactOpen;
  c.failed[0] = 0;
  c.gap_ref[0] = 0.1 * d;
  c.length[0] = 0.07;
  c.dilation[0] = 2e-5;
  const GlobalId kept_corner = m.gp.gid[c.corner[0]], new_corner = m.gp.gid[c.corner[1]];
  c.fn[1] = 99.0;
  c.corner[1] = 6;  // A's top corner, far from B: the second's old key is gone, its contact is new
  const DetectionReport r = detect_contacts(m, false);
  EXPECT_EQ(r.contacts, 2);
  EXPECT_EQ(r.kept, 1);
  EXPECT_EQ(r.created, 1);
  EXPECT_EQ(r.deleted, 2);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const GlobalId key = m.gp.gid[c.corner[i]];
    if (key == kept_corner) {
      EXPECT_EQ(c.fn[i], 123.0);
      EXPECT_EQ(c.fs[i], -4.5);
      EXPECT_EQ(c.us[i], 1e-4);
      EXPECT_EQ(c.state[i] & kContactOpen, kContactOpen);
      EXPECT_EQ(c.failed[i], 0);
      EXPECT_EQ(c.gap_ref[i], 0.1 * d);
      EXPECT_EQ(c.length[i], 0.07);
      EXPECT_EQ(c.dilation[i], 2e-5);
    } else {
      EXPECT_EQ(key, new_corner);
      EXPECT_EQ(c.fn[i], 0.0);  // born after the start: no bond, no force
      EXPECT_EQ(c.failed[i], 1);
      EXPECT_EQ(c.gap_ref[i], 0.0);
      EXPECT_EQ(c.length[i], c.length_target[i]);
    }
  }
}
