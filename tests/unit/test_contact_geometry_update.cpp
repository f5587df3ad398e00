// The per-step contact geometry update (update_contact_geometry) searches the contact's current
// facing edge first and the neighbouring features only when they could be closer; on a block with no
// sharp reflex vertex it stops at the current edge when that edge's feature is settled (its region
// holds the point, and no neighbour's region can: contact_geometry.cpp, "settled"). It must choose
// the feature the window search it replaced chooses (edges kb-2 .. kb+2, kept as
// contact::closest_feature_window), with the same bits, but where two features are at an exact tie
// (the same distance), where either is right. Checked on brick walls and on meshed Voronoi cells whose
// gridpoints are displaced at random, by up to the remap limit (the motion allowed between
// re-detections) and, to reach the far features, by up to twelve rounding lengths (displaced this
// much, most cells get a sharp reflex vertex, so these runs check the full search bit for bit);
// around rounded polygons, where the whole-ring fallback runs and the convex polygons settle; and at
// points all around nearly undisplaced cells (convex but for their flat vertices), where the search
// settles or must not: overlaps deeper than an end's arc radius, and points within |gap| tan(theta)
// of an unrounded end.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "archdem/contact_detection.hpp"
#include "archdem/geometry.hpp"
#include "archdem/kernels.hpp"
#include "archdem/model.hpp"
#include "archdem/synthetic.hpp"
#include "contact/contact_geometry.hpp"

using namespace archdem;
using contact::Closest;
using contact::Feature;

namespace {

// Bitwise equality of doubles (EXPECT_EQ on doubles is ==, which calls -0.0 and 0.0 equal).
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Voronoi cells of a 1 m x 0.6 m rectangle (mean size 0.1 m), meshed at 0.04 m so that the cell
// edges carry intermediate boundary gridpoints (nearly flat, unrounded ring vertices) as in the
// Prestwood fill; rounding 5 mm.
Model voronoi_model(std::uint64_t seed) {
  VoronoiParams vp;
  vp.mean_size = 0.1;
  vp.seed = seed;
  const std::vector<Polygon> cells = voronoi_tessellation({{0, 0}, {1, 0}, {1, 0.6}, {0, 0.6}}, vp);
  std::vector<BlockOutline> outlines;
  for (const Polygon& p : cells) outlines.push_back({p, BlockKind::Generic, 0});
  Model m;
  MeshParams mp;
  mp.zone_size = 0.04;
  mesh_blocks(outlines, mp, m);
  m.rounding = 0.005;
  m.zone_materials.push_back({ZoneLaw::Elastic, 2000.0, 1e9, 0.3});
  JointMaterial j;
  j.kn = 1e9;
  j.ks = 1e9;
  m.joint_materials.push_back(j);
  m.interface_joint[static_cast<int>(InterfaceKind::Generic)] = 0;
  return m;
}

// What the search found, over all checks: so that the test demonstrably reaches the paths that
// differ between the two searches.
struct Tally {
  long contacts = 0;
  long off_current_edge = 0;  // the feature is not one of the current edge's three
  long outside_window = 0;    // beyond edges kb-2 .. kb+2: found by the whole-ring fallback
};

// For every contact of m: both searches agree bitwise; then update_contact_geometry (the
// feature-first search with the per-step rounding cache) gives the geometry that the window search
// and contact_geometry give.
void check_against_window(Model& m, Tally& tally) {
  using namespace contact;
  const Contacts before = m.contacts;
  const double d = m.rounding;
  std::vector<Geometry> expect(before.size());
  std::vector<bool> has(before.size(), false);
  for (std::size_t i = 0; i < before.size(); ++i) {
    const Index a = before.block_a[i], b = before.block_b[i];
    const Index ka = m.blocks.ring_pos[before.corner[i]] - m.blocks.ring_offset[a];
    const Index kb = m.blocks.ring_pos[before.e0[i]] - m.blocks.ring_offset[b];
    const double px = m.gp.x[before.corner[i]], py = m.gp.y[before.corner[i]];
    const Closest w = closest_feature_window(m, b, kb, px, py, d);
    const Closest f = closest_feature_first(m, b, kb, px, py, d);
    ++tally.contacts;
    ASSERT_EQ(static_cast<int>(f.kind), static_cast<int>(w.kind)) << "contact " << i;
    ASSERT_EQ(f.k, w.k) << "contact " << i;
    EXPECT_TRUE(same_bits(f.dist, w.dist)) << "contact " << i;
    EXPECT_TRUE(same_bits(f.gap, w.gap)) << "contact " << i;
    EXPECT_TRUE(same_bits(f.nx, w.nx)) << "contact " << i;
    EXPECT_TRUE(same_bits(f.ny, w.ny)) << "contact " << i;
    EXPECT_TRUE(same_bits(f.cx, w.cx)) << "contact " << i;
    EXPECT_TRUE(same_bits(f.cy, w.cy)) << "contact " << i;
    EXPECT_TRUE(same_bits(f.r, w.r)) << "contact " << i;
    if (w.kind != Feature::None) {
      const Index n = m.blocks.ring_size(b);
      const bool on_edge = w.kind == Feature::Segment ? w.k == kb : (w.k == kb || w.k == (kb + 1) % n);
      if (!on_edge) ++tally.off_current_edge;
      // Ring offset of the feature from kb in -n/2 .. n/2; the window holds -2 .. 2 (segments), -2 .. 3.
      const Index off = ((w.k - kb) % n + n + n / 2) % n - n / 2;
      if (n > 5 && (off < -2 || off > (w.kind == Feature::Segment ? 2 : 3))) ++tally.outside_window;
    }
    // The reference geometry: the corner (its arc when rounded) with the window search.
    has[i] = corner_geometry_window(m, a, ka, b, kb, d, expect[i]);
  }
  update_contact_geometry(m);
  const Contacts& after = m.contacts;
  for (std::size_t i = 0; i < before.size(); ++i) {
    // No feature: the last geometry is kept.
    const Geometry g = has[i] ? expect[i]
                              : contact::Geometry{before.type[i], before.e0[i], before.e1[i], before.xi[i],
                                                  before.nx[i], before.ny[i], before.gap[i]};
    EXPECT_EQ(static_cast<int>(after.type[i]), static_cast<int>(g.type)) << "contact " << i;
    EXPECT_EQ(after.e0[i], g.e0) << "contact " << i;
    EXPECT_EQ(after.e1[i], g.e1) << "contact " << i;
    EXPECT_TRUE(same_bits(after.xi[i], g.xi)) << "contact " << i;
    EXPECT_TRUE(same_bits(after.nx[i], g.nx)) << "contact " << i;
    EXPECT_TRUE(same_bits(after.ny[i], g.ny)) << "contact " << i;
    EXPECT_TRUE(same_bits(after.gap[i], g.gap)) << "contact " << i;
  }
}

// Displaces every free gridpoint by a random vector of length up to `reach` (uniform in the disc).
void jiggle(Model& m, double reach, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (std::size_t g = 0; g < m.gp.size(); ++g) {
    double dx, dy;
    do {
      dx = u(rng);
      dy = u(rng);
    } while (dx * dx + dy * dy > 1.0);
    m.gp.x[g] += reach * dx;
    m.gp.y[g] += reach * dy;
  }
}

// From the detected state, sequences of random displacements: each step the update runs from the
// previous step's facing edges (as in a run between re-detections), and once in a while a large jump.
void run_sequences(const Model& start, std::uint64_t seed, Tally& tally) {
  std::mt19937_64 rng(seed);
  const double d = start.rounding;
  // Remap limit: re-detection once a block has moved remap_fraction * d (default 0.25); each
  // gridpoint moving up to that gives relative motions of twice that between two blocks.
  const double remap = 0.25 * d;
  for (double jump : {remap, 1.0 * d, 4.0 * d, 12.0 * d}) {
    Model m = start;
    for (int step = 0; step < 6; ++step) {
      jiggle(m, step == 0 ? jump : 0.25 * remap, rng);
      check_against_window(m, tally);
      if (::testing::Test::HasFatalFailure()) return;
    }
  }
}

}  // namespace

TEST(ContactGeometryUpdate, FeatureFirstEqualsWindowSearchOnVoronoiCells) {
  Tally tally;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Model m = voronoi_model(seed);
    detect_contacts(m, true);
    ASSERT_GT(m.contacts.size(), 500u);
    run_sequences(m, 100 + seed, tally);
    if (HasFatalFailure()) return;
  }
  // The test reaches the cases that matter: features off the current edge (found only by the
  // neighbour tests). (Features outside the window do not occur here: an unrounded ring vertex's region
  // is the whole plane, so the window always finds one; the polygon test below reaches them.)
  EXPECT_GT(tally.off_current_edge, 100);
  std::printf("contacts checked %ld, feature off the current edge %ld, outside the window %ld\n",
              tally.contacts, tally.off_current_edge, tally.outside_window);
}

TEST(ContactGeometryUpdate, FeatureFirstEqualsWindowSearchOnABrickWall) {
  Tally tally;
  CaseSpec c = brick_wall_case(6, 5, 4, 2);
  detect_contacts(c.model, true);
  ASSERT_GT(c.model.contacts.size(), 100u);
  run_sequences(c.model, 7, tally);
  EXPECT_GT(tally.off_current_edge, 10);
  std::printf("contacts checked %ld, feature off the current edge %ld, outside the window %ld\n",
              tally.contacts, tally.off_current_edge, tally.outside_window);
}

TEST(ContactGeometryUpdate, FeatureFirstEqualsWindowSearchAnywhereAroundRoundedPolygons) {
  // Convex polygons of 4 to 9 sides, every corner rounded (no unrounded vertex, whose region is the
  // whole plane): points far from the facing edge lie in no region of the window, so the whole-ring
  // fallback runs; rings of up to 5 edges are searched whole. Points anywhere within 3 rounding
  // lengths of the polygon's box, every edge as kb.
  using namespace contact;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  long checked = 0, outside_window = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const int n = 4 + trial % 6;
    const double d = 0.01;
    Model m;
    m.rounding = d;
    m.blocks.ring_offset.push_back(0);
    m.blocks.zone_offset.push_back(0);
    m.gp.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
      // Radius 0.1 to 0.12 at jittered angles: convex, sides of 5 cm or more, corners rounded.
      const double t = 2.0 * kPi * (k + 0.3 * (u(rng) - 0.5)) / n, r = 0.1 + 0.02 * u(rng);
      m.gp.x[k] = m.gp.x0[k] = 0.5 + r * std::cos(t);
      m.gp.y[k] = m.gp.y0[k] = 0.3 + r * std::sin(t);
      m.gp.gid[k] = k;
      m.blocks.ring_gp.push_back(k);
    }
    m.blocks.gid.push_back(0);
    m.blocks.kind.push_back(BlockKind::Generic);
    m.blocks.material.push_back(0);
    m.blocks.ring_offset.push_back(n);
    m.blocks.zone_offset.push_back(0);
    for (int k = 0; k < n; ++k) ASSERT_TRUE(vertex_rounding(m, 0, k, d).rounded);
    for (int sample = 0; sample < 400; ++sample) {
      const double px = 0.5 + (0.12 + 3 * d) * (2 * u(rng) - 1), py = 0.3 + (0.12 + 3 * d) * (2 * u(rng) - 1);
      const Index kb = sample % n;
      const Closest w = closest_feature_window(m, 0, kb, px, py, d);
      const Closest f = closest_feature_first(m, 0, kb, px, py, d);
      ++checked;
      ASSERT_EQ(static_cast<int>(f.kind), static_cast<int>(w.kind));
      ASSERT_EQ(f.k, w.k);
      EXPECT_TRUE(same_bits(f.dist, w.dist));
      EXPECT_TRUE(same_bits(f.gap, w.gap));
      EXPECT_TRUE(same_bits(f.nx, w.nx));
      EXPECT_TRUE(same_bits(f.ny, w.ny));
      const Index off = ((w.k - kb) % n + n + n / 2) % n - n / 2;
      if (w.kind != Feature::None && (off < -2 || off > (w.kind == Feature::Segment ? 2 : 3))) ++outside_window;
    }
  }
  EXPECT_GT(outside_window, 100);
  std::printf("points checked %ld, feature outside the window %ld\n", checked, outside_window);
}

// The settled search at points around Voronoi cells meshed with flat intermediate boundary vertices,
// every gridpoint displaced by up to 1 % of d (the cells stay convex but for flat vertices turning by a
// fraction of a degree either way, as under strain): points along each edge and beyond its ends, from
// 2 d inside B (deeper than most arc radii, where strips cross) to 2 d outside, and points near each
// end within d along the edge. The feature must be the window search's, bit for bit, or one at the
// same distance (a tie on a region border: the distances then agree to round-off, 1e-12 m here; the
// wrong neighbour in a crossing region or wedge is off by at least 1e-9 m at these sizes).
TEST(ContactGeometryUpdate, SettledSearchChoosesTheWindowsFeatureAroundFlatVertices) {
  using namespace contact;
  long checked = 0, ties = 0, off_current_edge = 0, near_unrounded_end = 0, deep = 0;
  long convex_blocks = 0, blocks = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Model m = voronoi_model(seed);
    const double d = m.rounding;
    std::mt19937_64 rng(400 + seed);
    jiggle(m, 0.01 * d, rng);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (Index b = 0; b < static_cast<Index>(m.blocks.size()); ++b) {
      const Index n = m.blocks.ring_size(b);
      bool convex = true;
      for (Index k = 0; k < n; ++k) convex = convex && !sharp_reflex(vertex_rounding(m, b, k, d));
      ++blocks;
      if (convex) ++convex_blocks;
      for (Index kb = 0; kb < n; ++kb) {
        const Vertex v0 = vertex_rounding(m, b, kb, d), v1 = vertex_rounding(m, b, kb + 1, d);
        const double len = v0.l1, tx = -v0.n1y, ty = v0.n1x, nx = v0.n1x, ny = v0.n1y;
        for (int sample = 0; sample < 24; ++sample) {
          // Half along the edge and past its ends, half within d of its end vertex.
          const double s = sample % 2 == 0 ? (-0.3 + 1.6 * u(rng)) * len : len + d * (2 * u(rng) - 1);
          const double h = d * (4 * u(rng) - 2);
          const double px = v0.x + s * tx + h * nx, py = v0.y + s * ty + h * ny;
          const Closest w = closest_feature_window(m, b, kb, px, py, d);
          const Closest f = closest_feature_first(m, b, kb, px, py, d);
          ++checked;
          if (sample % 2 == 1 && !v1.rounded) ++near_unrounded_end;
          if (h < -0.5 * d) ++deep;
          if (w.kind != Feature::None) {
            const bool on_edge = w.kind == Feature::Segment ? w.k == kb : (w.k == kb || w.k == (kb + 1) % n);
            if (!on_edge) ++off_current_edge;
          }
          ASSERT_NE(static_cast<int>(f.kind), static_cast<int>(Feature::None)) << "block " << b << " edge " << kb;
          if (f.kind == w.kind && f.k == w.k) {
            EXPECT_TRUE(same_bits(f.dist, w.dist)) << "block " << b << " edge " << kb;
            EXPECT_TRUE(same_bits(f.gap, w.gap)) << "block " << b << " edge " << kb;
            EXPECT_TRUE(same_bits(f.nx, w.nx)) << "block " << b << " edge " << kb;
            EXPECT_TRUE(same_bits(f.ny, w.ny)) << "block " << b << " edge " << kb;
          } else {
            ++ties;
            EXPECT_NEAR(f.dist, w.dist, 1e-12) << "block " << b << " edge " << kb << " point " << px << " " << py
                                               << ": kind " << static_cast<int>(f.kind) << " " << f.k << " against "
                                               << static_cast<int>(w.kind) << " " << w.k;
            EXPECT_NEAR(f.gap, w.gap, 1e-12) << "block " << b << " edge " << kb;
            EXPECT_NEAR(f.nx * w.nx + f.ny * w.ny, 1.0, 1e-9) << "block " << b << " edge " << kb;
          }
          if (HasFailure()) return;
        }
      }
    }
  }
  // The cells stay convex (up to flat vertices), so the settled path runs; the points reach the
  // neighbours' features, unrounded ends and deep overlaps, where it must not settle.
  EXPECT_GT(convex_blocks, blocks * 8 / 10);
  EXPECT_GT(off_current_edge, 1000);
  EXPECT_GT(near_unrounded_end, 1000);
  EXPECT_GT(deep, 5000);
  std::printf("points checked %ld (blocks %ld, convex %ld), feature off the current edge %ld, ties %ld\n", checked,
              blocks, convex_blocks, off_current_edge, ties);
}

namespace {

// Moves every block rigidly by its own velocity (per step, in units of the rounding length) and every
// gridpoint by a random jiggle on top; returns the largest Euclidean move of a gridpoint.
double move_blocks(Model& m, const std::vector<double>& bvx, const std::vector<double>& bvy, double jiggle,
                   std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double largest = 0;
  for (std::size_t g = 0; g < m.gp.size(); ++g) {
    const Index b = m.gp.block[g];
    const double dx = bvx[b] + jiggle * u(rng), dy = bvy[b] + jiggle * u(rng);
    m.gp.x[g] += dx;
    m.gp.y[g] += dy;
    largest = std::max(largest, std::hypot(dx, dy));
  }
  return largest;
}

}  // namespace

// The bound the sleeping of open contacts rests on (kernels.hpp, kContactSleepLipschitz): between two
// geometry updates the gap moves by at most a few times the largest gridpoint displacement. Voronoi
// cells (sharp and blunt corners, short edges, nearly flat unrounded ring vertices), first displaced by
// a rounding length so that contacts are open, closed and sliding, then displaced again by 1e-3 d:
// the gap's change over the largest move stays within half the constant the kernel assumes. A rounded
// corner that switched between being measured from its arc and from its point is allowed its jump d.
TEST(ContactGeometryUpdate, GapMovesAtMostHalfTheSleepBoundPerGridpointMove) {
  using namespace contact;
  double worst = 0;
  long checked = 0, switched = 0;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Model start = voronoi_model(seed);
    detect_contacts(start, true);
    std::mt19937_64 rng(200 + seed);
    jiggle(start, start.rounding, rng);
    update_contact_geometry(start);
    const double d = start.rounding;
    for (int trial = 0; trial < 4; ++trial) {
      Model m = start;
      const Contacts& c = m.contacts;
      std::vector<Geometry> before(c.size());
      std::vector<bool> has(c.size());
      auto local = [&](std::size_t i, Index& ka, Index& kb) {
        ka = m.blocks.ring_pos[c.corner[i]] - m.blocks.ring_offset[c.block_a[i]];
        kb = m.blocks.ring_pos[c.e0[i]] - m.blocks.ring_offset[c.block_b[i]];
      };
      for (std::size_t i = 0; i < c.size(); ++i) {
        Index ka, kb;
        local(i, ka, kb);
        has[i] = corner_geometry_window(m, c.block_a[i], ka, c.block_b[i], kb, d, before[i]);
      }
      std::vector<double> zero(m.blocks.size(), 0.0);
      const double move = move_blocks(m, zero, zero, 1e-3 * d, rng);
      for (std::size_t i = 0; i < c.size(); ++i) {
        if (!has[i]) continue;
        Index ka, kb;
        local(i, ka, kb);
        Geometry g;
        if (!corner_geometry_window(m, c.block_a[i], ka, c.block_b[i], kb, d, g)) continue;
        ++checked;
        const double change = std::abs(g.gap - before[i].gap);
        if (g.from_arc != before[i].from_arc) {
          ++switched;
          EXPECT_LE(change, d + kContactSleepLipschitz * move) << "contact " << i;
          continue;
        }
        worst = std::max(worst, change / move);
      }
    }
  }
  EXPECT_GT(checked, 5000);
  EXPECT_LE(worst, 0.5 * kContactSleepLipschitz);
  std::printf("contacts checked %ld, largest gap change / largest move %.3f, arc/point switches %ld\n", checked,
              worst, switched);
}

// What sleeping must never do: skip the update of a contact that carries force. Blocks of Voronoi
// cells move rigidly at their own constant velocities (up to 1e-3 d per step, so gaps open and close by
// up to a rounding length over the run) with a jiggle of every gridpoint on top; the same motion is
// given to a model updated every step and to one that lets open contacts sleep on the travel bound.
// Wherever the sleeping model skipped a contact, the contact is open in the reference (no force).
TEST(ContactGeometryUpdate, SleepingSkipsOnlyContactsThatAreOpen) {
  long skipped = 0, updates = 0;
  for (std::uint64_t seed : {1u, 2u}) {
    Model start = voronoi_model(seed);
    start.joint_materials[0].tension = 0.0;  // never bonded: open means no force
    detect_contacts(start, true);
    std::mt19937_64 rng(300 + seed);
    jiggle(start, 0.5 * start.rounding, rng);
    update_contact_geometry(start);
    const double d = start.rounding;
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<double> bvx(start.blocks.size()), bvy(start.blocks.size());
    for (std::size_t b = 0; b < bvx.size(); ++b) {
      bvx[b] = 1e-3 * d * u(rng);
      bvy[b] = 1e-3 * d * u(rng);
    }
    Model ref = start, sleep = start;
    double travel = 0;
    for (int step = 0; step < 1000; ++step) {
      std::mt19937_64 twin = rng;  // the same motion for both
      move_blocks(ref, bvx, bvy, 1e-5 * d, twin);
      travel += move_blocks(sleep, bvx, bvy, 1e-5 * d, rng);
      const std::vector<double> wake = sleep.contacts.wake;  // asleep this step: wake > travel
      update_contact_geometry(ref);
      update_contact_geometry(sleep, travel);
      const Contacts& r = ref.contacts;
      for (std::size_t i = 0; i < r.size(); ++i) {
        ++updates;
        if (!(wake[i] > travel)) continue;
        ++skipped;
        ASSERT_GT(r.gap[i] - r.gap_ref[i] - r.dilation[i], 0.0)
            << "contact " << i << " skipped at step " << step << " while closed (seed " << seed << ")";
      }
    }
  }
  EXPECT_GT(skipped, 10000);
  std::printf("contact updates %ld, skipped while asleep %ld\n", updates, skipped);
}
