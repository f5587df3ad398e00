// Contact detection and rounded-corner geometry on small hand-made models (paper 2.2): exact gaps and
// normals, corner-corner normals along the arc centres, creation/deletion at the rounding length,
// history carry-over, contact lengths adding up to the joint length, deterministic order and
// independence of the bin size (against a brute-force search).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <random>
#include <tuple>
#include <vector>

#include "archdem/contact_detection.hpp"
#include "archdem/kernels.hpp"
#include "archdem/model.hpp"
#include "ring_blocks.hpp"
#include "contact/contact_geometry.hpp"
#include "contact/detection_stages.hpp"

using namespace archdem;

namespace {

using archdem::testing::Pt;

// Geometric round-off on coordinates of order 1 m: a few ulps times a handful of operations.
constexpr double kGeomTol = 1e-12;

using archdem::testing::add_block;
using archdem::testing::empty_model;

// Polygon corners (CCW) with extra boundary gridpoints on side i at parameters ts[i] (0 < t < 1).
std::vector<Pt> subdivided(const std::vector<Pt>& corners, const std::vector<std::vector<double>>& ts) {
  std::vector<Pt> out;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Pt a = corners[i], b = corners[(i + 1) % corners.size()];
    out.push_back(a);
    if (i < ts.size())
      for (double t : ts[i]) out.push_back({a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])});
  }
  return out;
}

std::vector<Pt> rect(double x0, double y0, double x1, double y1, const std::vector<std::vector<double>>& ts = {}) {
  return subdivided({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}, ts);
}

void translate(Model& m, Index b, double dx, double dy) {
  for (Index p = m.blocks.ring_offset[b]; p < m.blocks.ring_offset[b + 1]; ++p) {
    m.gp.x[m.blocks.ring_gp[p]] += dx;
    m.gp.y[m.blocks.ring_gp[p]] += dy;
  }
}

Index find_contact(const Model& m, Index corner, Index b) {
  for (std::size_t i = 0; i < m.contacts.size(); ++i)
    if (m.contacts.corner[i] == corner && m.contacts.block_b[i] == b) return static_cast<Index>(i);
  return -1;
}

// Where contact c applies B's reaction: at xi on B's edge e0 -> e1.
Pt reaction_point(const Model& m, Index c) {
  const Index e0 = m.contacts.e0[c], e1 = m.contacts.e1[c];
  const double xi = m.contacts.xi[c];
  return {(1 - xi) * m.gp.x[e0] + xi * m.gp.x[e1], (1 - xi) * m.gp.y[e0] + xi * m.gp.y[e1]};
}

// Distance of B's reaction point from contact c's line of action through A's corner, (P - X) x n: zero
// when the pair of forces makes no couple.
double off_line_of_action(const Model& m, Index c) {
  const Index p = m.contacts.corner[c];
  const auto [x, y] = reaction_point(m, c);
  return (m.gp.x[p] - x) * m.contacts.ny[c] - (m.gp.y[p] - y) * m.contacts.nx[c];
}

// Sum of contact lengths between blocks a and b (both directions).
double pair_length(const Model& m, Index a, Index b) {
  double s = 0;
  for (std::size_t i = 0; i < m.contacts.size(); ++i)
    if ((m.contacts.block_a[i] == a && m.contacts.block_b[i] == b) ||
        (m.contacts.block_a[i] == b && m.contacts.block_b[i] == a))
      s += m.contacts.length[i];
  return s;
}

}  // namespace

TEST(ContactGeometry, RoundingRadiusAndCentreOfAConvexCorner) {
  // Triangle with a 60 degree corner at the origin: r = d tan(30 deg), centre on the bisector at
  // d / cos(30 deg) from the corner.
  const double d = 0.01;
  Model m = empty_model(d);
  const double c = std::cos(kPi / 3), s = std::sin(kPi / 3);
  const Index b = add_block(m, {{0, 0}, {1, 0}, {c, s}});
  const contact::Vertex v = contact::vertex_rounding(m, b, 0, d);
  ASSERT_TRUE(v.rounded);
  EXPECT_NEAR(v.r, d * std::tan(kPi / 6), kGeomTol);
  EXPECT_NEAR(v.cx, d / std::cos(kPi / 6) * std::cos(kPi / 6), kGeomTol);
  EXPECT_NEAR(v.cy, d / std::cos(kPi / 6) * std::sin(kPi / 6), kGeomTol);
  // Short edges limit d' to half the edge.
  Model m2 = empty_model(0.3);
  const Index b2 = add_block(m2, {{0, 0}, {0.4, 0}, {0.4, 1}, {0, 1}});
  EXPECT_NEAR(contact::vertex_rounding(m2, b2, 0, 0.3).dt, 0.2, kGeomTol);
  // A flat vertex (180 deg) is not rounded; both its edges' normals (whose normalised sum is its
  // vertex normal) are the edge normal.
  Model m3 = empty_model(d);
  const Index b3 = add_block(m3, rect(0, 0, 1, 1, {{0.5}}));
  const contact::Vertex f = contact::vertex_rounding(m3, b3, 1, d);
  EXPECT_FALSE(f.rounded);
  EXPECT_NEAR(f.n0x, 0.0, kGeomTol);
  EXPECT_NEAR(f.n0y, -1.0, kGeomTol);
  EXPECT_NEAR(f.n1x, 0.0, kGeomTol);
  EXPECT_NEAR(f.n1y, -1.0, kGeomTol);
  // A point straight below it (flat parts and vertex tie; either way): the edge normal.
  const contact::Closest q = contact::closest_feature_window(m3, b3, 1, 0.5, -0.2, d);
  EXPECT_NEAR(q.ny, -1.0, kGeomTol);
}

TEST(ContactDetection, CornerEdgeGapAndNormalAreExact) {
  const double d = 0.01, g = 0.3 * d;
  Model m = empty_model(d);
  const Index B = add_block(m, rect(0, 0, 1, 1));
  const Index A = add_block(m, rect(0.4, 1 + g, 0.6, 1.2 + g));
  const DetectionReport r = detect_contacts(m, true);
  EXPECT_EQ(r.contacts, 2);  // A's two bottom corners on B's top edge; B's corners are far from A
  EXPECT_EQ(r.corner_edge, 2);
  const Index corner = m.blocks.ring_gp[m.blocks.ring_offset[A]];  // (0.4, 1+g)
  const Index i = find_contact(m, corner, B);
  ASSERT_GE(i, 0);
  EXPECT_EQ(m.contacts.type[i], ContactType::CornerEdge);
  EXPECT_NEAR(m.contacts.gap[i], g, kGeomTol);
  // Initially apart (gap 0.3 d > 1e-3 d): near but not touching, so not bonded: no force until it closes.
  EXPECT_EQ(m.contacts.gap_ref[i], 0.0);
  EXPECT_NEAR(m.contacts.nx[i], 0.0, kGeomTol);
  EXPECT_NEAR(m.contacts.ny[i], 1.0, kGeomTol);
  // B's top edge runs (1,1) -> (0,1) in the CCW ring: xi = 0.6 at x = 0.4.
  EXPECT_EQ(m.contacts.e0[i], m.blocks.ring_gp[m.blocks.ring_offset[B] + 2]);
  EXPECT_EQ(m.contacts.e1[i], m.blocks.ring_gp[m.blocks.ring_offset[B] + 3]);
  EXPECT_NEAR(m.contacts.xi[i], 0.6, kGeomTol);
  EXPECT_EQ(m.contacts.failed[i], 1);
  // Overlap: gap negative, same normal and edge.
  translate(m, A, 0.0, -2 * g);
  update_contact_geometry(m);
  EXPECT_NEAR(m.contacts.gap[i], -g, kGeomTol);
  EXPECT_NEAR(m.contacts.ny[i], 1.0, kGeomTol);
  EXPECT_NEAR(m.contacts.xi[i], 0.6, kGeomTol);
  // Slide A along the edge by a lot per call: the walk along B's ring follows it.
  translate(m, A, 0.3, 0.0);
  update_contact_geometry(m);
  EXPECT_NEAR(m.contacts.xi[i], 0.3, kGeomTol);
}

TEST(ContactDetection, CornerCornerNormalAlongArcCentres) {
  // Square A diagonally off B's top-right corner: both corners rounded (90 deg, r = d).
  const double d = 0.01, sx = 0.05 * d, sy = -0.1 * d;
  Model m = empty_model(d);
  const Index B = add_block(m, rect(0, 0, 1, 1));
  const Index A = add_block(m, rect(1 + sx, 1 + sy, 2 + sx, 2 + sy));
  detect_contacts(m, true);
  const Index corner = m.blocks.ring_gp[m.blocks.ring_offset[A]];
  const Index i = find_contact(m, corner, B);
  ASSERT_GE(i, 0);
  EXPECT_EQ(m.contacts.type[i], ContactType::CornerCorner);
  const double cax = 1 + sx + d, cay = 1 + sy + d, cbx = 1 - d, cby = 1 - d;
  const double dc = std::hypot(cax - cbx, cay - cby);
  EXPECT_NEAR(m.contacts.gap[i], dc - 2 * d, kGeomTol);
  EXPECT_NEAR(m.contacts.nx[i], (cax - cbx) / dc, kGeomTol);
  EXPECT_NEAR(m.contacts.ny[i], (cay - cby) / dc, kGeomTol);
  const Index q = m.blocks.ring_gp[m.blocks.ring_offset[B] + 2];  // B's corner (1,1)
  // B's reaction goes to an edge of B at its corner q, where the line of action through A's corner
  // crosses it: (P - X) x n = 0, so the pair of forces makes no couple.
  EXPECT_TRUE(m.contacts.e0[i] == q || m.contacts.e1[i] == q);
  EXPECT_NEAR(off_line_of_action(m, i), 0.0, kGeomTol);
  // The symmetric contact of B's corner on A is corner-corner too, with the opposite normal.
  const Index j = find_contact(m, q, A);
  ASSERT_GE(j, 0);
  EXPECT_EQ(m.contacts.type[j], ContactType::CornerCorner);
  EXPECT_NEAR(m.contacts.nx[j], -m.contacts.nx[i], kGeomTol);
  EXPECT_NEAR(m.contacts.gap[j], m.contacts.gap[i], kGeomTol);
  EXPECT_NEAR(off_line_of_action(m, j), 0.0, kGeomTol);
  // Pressed 0.01 d together: the contact forces have no resultant and no moment. With B's reaction
  // at q itself the pair would make a couple fn |(P - q) x n| = fn 1.07e-3 m here, a non-conservative
  // moment (sliding the corners round a closed path would do net work on them).
  double fn = 0;
  for (std::size_t k = 0; k < m.contacts.size(); ++k) {
    m.contacts.gap_ref[k] = m.contacts.gap[k] + 0.01 * d;
    m.contacts.failed[k] = 1;
  }
  contact_forces(m, 1e-6, {});
  for (std::size_t k = 0; k < m.contacts.size(); ++k) fn = std::max(fn, m.contacts.fn[k]);
  ASSERT_GT(fn, 0.0);
  double fx = 0, fy = 0, moment = 0;
  for (std::size_t g = 0; g < m.gp.size(); ++g) {
    fx += m.gp.fx[g];
    fy += m.gp.fy[g];
    moment += m.gp.x[g] * m.gp.fy[g] - m.gp.y[g] * m.gp.fx[g];
  }
  EXPECT_NEAR(fx, 0.0, 1e-12 * fn);
  EXPECT_NEAR(fy, 0.0, 1e-12 * fn);
  EXPECT_NEAR(moment, 0.0, 1e-9 * fn * d);  // round-off of products of 1 m coordinates
}

TEST(ContactDetection, ReactionStaysUnderTheContactAtTheCellJunctionOfThe5cmCase) {
  // Two cells of the 5 cm elasto-plastic Voronoi case (cells 1265 and 1976, at the positions of step
  // 482 641 of its gravity stage; d = 2.2 mm). Cell A's corner P sits on cell B's
  // vertex V (3.3 um from it, 1.4 um of overlap), and the corner-corner normal, along the arc centres,
  // is parallel to B's edge V -> W (W 1.79 cm from V) to 1e-5 rad: the line of action meets that
  // edge's line wherever the ratio of two tiny numbers puts it. The reaction was sent to W (xi = 1) in
  // this step and back to V in the next, a self-excited oscillation of the corner pair that held the
  // damping servo at 1.9 / dt and kept the gravity stage from converging in 1 M steps. B's reaction
  // must act under the contact, within its reach of P (|gap| + d'), here within d' of V.
  const double d = 0.0021999999999999902;
  Model m = empty_model(d);
  const Index A = add_block(m, {{7.1582225102499528, 1.1559675101348799}, {7.1671683251935434, 1.1270062207626586},
                                {7.1832542911148405, 1.1166950827871929}, {7.2104783207021717, 1.1249221611615059},
                                {7.2143539940769097, 1.1354104603642501}, {7.2037572037091113, 1.1593222385430975},
                                {7.1809897579947926, 1.1576439528752689}});
  const Index B = add_block(m, {{7.1671598184575815, 1.1270039263174374}, {7.1582253379294931, 1.1559657965137666},
                                {7.1411405606480098, 1.1506742800986016}, {7.1268259160112004, 1.1304850819794707},
                                {7.1125112751548372, 1.1102956457073638}, {7.1389914108953647, 1.0957531533361837}});
  detect_contacts(m, true);
  update_contact_geometry(m);
  const Index p = m.blocks.ring_gp[m.blocks.ring_offset[A]];
  const Index v = m.blocks.ring_gp[m.blocks.ring_offset[B] + 1];
  const Index i = find_contact(m, p, B);
  ASSERT_GE(i, 0);
  EXPECT_EQ(m.contacts.type[i], ContactType::CornerCorner);
  const auto [x, y] = reaction_point(m, i);
  EXPECT_LE(std::hypot(x - m.gp.x[v], y - m.gp.y[v]), d * (1 + 1e-9))
      << "xi " << m.contacts.xi[i] << " on " << m.contacts.e0[i] << "-" << m.contacts.e1[i];
}

TEST(ContactDetection, ReactionOfASharpCornerInABluntVertexStaysOnTheLineOfAction) {
  // A's 40-degree corner P (d'_A = d, arc radius d tan 20) just touches, arc on arc, B's 90-degree
  // vertex V whose short incoming edge (0.4 d) gives it d'_B = 0.2 d. Touching arc on arc, P itself
  // lies 0.79 d behind V along the line of action: |P - arc| up to d'_A plus the overlap. A reach of
  // |gap| + d'_B (0.21 d) rejected the crossing near V, and B's reaction went to the end of V's
  // rounding zone, 7.1e-5 m (0.03 d) off the line of action: a couple on the pair. With d'_A in the
  // reach it stays on the line.
  const double d = 0.0022, pi = std::acos(-1.0), half = 20.0 * pi / 180.0;
  Model m = empty_model(d);
  const Index B = add_block(m, {{-1, -1}, {-0.3, -1}, {0, -0.4 * d}, {0, 0}, {-1, 0}});
  const double nvx = std::sqrt(0.5), nvy = std::sqrt(0.5);  // V's bisector, outward
  const double rb = 0.2 * d, cbx = -0.2 * d, cby = -0.2 * d;  // V's arc: d'_B = 0.2 d, 90 degrees
  const double ra = d * std::tan(half), pca = d / std::cos(half);
  const double overlap = 0.01 * d, side = 0.05 * d;  // a little off the bisector: a generic crossing
  const double cax = cbx + (rb + ra - overlap) * nvx - side * nvy, cay = cby + (rb + ra - overlap) * nvy + side * nvx;
  const double px = cax - pca * nvx, py = cay - pca * nvy;
  auto leg = [&](double ang) {  // a point 0.5 m from P along the bisector nv turned by ang
    const double c = std::cos(ang), s = std::sin(ang);
    return Pt{px + 0.5 * (c * nvx - s * nvy), py + 0.5 * (s * nvx + c * nvy)};
  };
  const Index A = add_block(m, {{px, py}, leg(-half), leg(half)});  // counter-clockwise
  detect_contacts(m, true);
  update_contact_geometry(m);
  const Index p = m.blocks.ring_gp[m.blocks.ring_offset[A]];
  const Index i = find_contact(m, p, B);
  ASSERT_GE(i, 0);
  ASSERT_EQ(m.contacts.type[i], ContactType::CornerCorner);
  const double dc = std::hypot(cax - cbx, cay - cby);
  ASSERT_NEAR(m.contacts.gap[i], dc - ra - rb, kGeomTol);  // arc on arc, the geometry intended
  EXPECT_NEAR(off_line_of_action(m, i), 0.0, kGeomTol)
      << "xi " << m.contacts.xi[i] << " on " << m.contacts.e0[i] << "-" << m.contacts.e1[i];
  const auto [x, y] = reaction_point(m, i);
  EXPECT_LE(std::hypot(x, y), d) << "the reaction left V's rounding zone";
}

TEST(ContactDetection, GapOfARoundedCornerIsContinuousNextToBsRoundedCorner) {
  // A's rounded bottom-right corner P (90 deg, r = d, centre Ca = P + (-d, d)) sunk g into B's top
  // face next to B's rounded corner (1, 1) (centre Cb = (1 - d, 1 - d); B's flat part ends at the
  // tangent point x = 1 - d). Two borders, each crossed by moving A 2e-6 d: the gap must change by no
  // more than the geometry does (second order, ~1e-12 d).
  // 1. P crosses x = 1 - d (Ca stays over the flat part): the gap stays -g. The former measure (the
  //    corner point against a flat part, the arc centres against an arc) jumped there from -g to
  //    sqrt(d^2 + (2d - g)^2) - 2d = +0.06 d: pressed to apart (or back) in one step; a corner that
  //    sank while "apart" met its whole overlap at once (30 cm Voronoi case: 0.54 mm, 44 kN in one
  //    step).
  // 2. P crosses x = 1 (Ca enters the region of B's arc): corner-corner, still -g.
  const double d = 0.01, g = 0.2 * d, eps = 1e-6 * d;
  for (double x : {1 - d - eps, 1 - eps}) {
    Model m = empty_model(d);
    const Index B = add_block(m, rect(0, 0, 1, 1));
    const Index A = add_block(m, rect(x - 0.5, 1 - g, x, 1 - g + 0.5));
    detect_contacts(m, true);
    const Index corner = m.blocks.ring_gp[m.blocks.ring_offset[A] + 1];
    const Index i = find_contact(m, corner, B);
    ASSERT_GE(i, 0);
    EXPECT_EQ(m.contacts.type[i], ContactType::CornerEdge) << "x = " << x;
    EXPECT_NEAR(m.contacts.gap[i], -g, kGeomTol) << "x = " << x;
    translate(m, A, 2 * eps, 0.0);
    update_contact_geometry(m);
    EXPECT_EQ(m.contacts.type[i], x < 1 - d ? ContactType::CornerEdge : ContactType::CornerCorner) << "x = " << x;
    EXPECT_NEAR(m.contacts.gap[i], -g, 1e-9 * d) << "x = " << x;
    EXPECT_NEAR(m.contacts.ny[i], 1.0, 1e-9) << "x = " << x;
  }
  // Farther right, A's bottom edge passes over B's rounded corner: the direction from Cb to Ca leaves
  // A's sector, the part of A's corner nearest B is the end of its arc, the tangent point T0 = P - (d, 0)
  // on the bottom edge, and the gap is T0's against B's arc, |T0 - Cb| - d (corner-corner still).
  Model m = empty_model(d);
  const Index B = add_block(m, rect(0, 0, 1, 1));
  const double x = 1 + 0.5 * d;
  const Index A = add_block(m, rect(x - 0.5, 1 - g, x, 1 - g + 0.5));
  detect_contacts(m, true);
  const Index i = find_contact(m, m.blocks.ring_gp[m.blocks.ring_offset[A] + 1], B);
  ASSERT_GE(i, 0);
  EXPECT_EQ(m.contacts.type[i], ContactType::CornerCorner);
  const double tx = x - d, ty = 1 - g, cbx = 1 - d, cby = 1 - d;
  EXPECT_NEAR(m.contacts.gap[i], std::hypot(tx - cbx, ty - cby) - d, kGeomTol);
  EXPECT_NEAR(m.contacts.nx[i], (tx - cbx) / std::hypot(tx - cbx, ty - cby), kGeomTol);
}

TEST(ContactDetection, CornerOnRoundedCornerOfFlatPointIsCornerEdgeWithArcNormal) {
  // A flat boundary gridpoint of A facing B's rounded corner: corner-edge with the arc normal.
  const double d = 0.01;
  Model m = empty_model(d);
  const Index B = add_block(m, rect(0, 0, 1, 1));
  const double g = 0.2 * d;
  const Index A = add_block(m, rect(0.5, 1 + g, 1.5, 2, {{0.5}}));  // gridpoint at (1, 1+g)
  detect_contacts(m, true);
  const Index p = m.blocks.ring_gp[m.blocks.ring_offset[A] + 1];
  const Index i = find_contact(m, p, B);
  ASSERT_GE(i, 0);
  EXPECT_EQ(m.contacts.type[i], ContactType::CornerEdge);
  const double wx = 1 - (1 - d), wy = 1 + g - (1 - d), w = std::hypot(wx, wy);
  EXPECT_NEAR(m.contacts.gap[i], w - d, kGeomTol);
  EXPECT_NEAR(m.contacts.nx[i], wx / w, kGeomTol);
  EXPECT_NEAR(m.contacts.ny[i], wy / w, kGeomTol);
}

TEST(ContactDetection, CreatedWithinRoundingLengthNotBeyond) {
  const double d = 0.01;
  for (double g : {0.99 * d, 1.01 * d}) {
    Model m = empty_model(d);
    add_block(m, rect(0, 0, 1, 1));
    add_block(m, rect(0.4, 1 + g, 0.6, 1.2 + g));
    const DetectionReport r = detect_contacts(m, true);
    EXPECT_EQ(r.contacts, g < d ? 2 : 0) << "gap " << g;
  }
}

TEST(ContactDetection, DeletedWhenSeparatedAndHistoryKeptAcrossRedetection) {
  const double d = 0.01;
  Model m = empty_model(d);
  const Index B = add_block(m, rect(0, 0, 1, 1));
  // A tilted: left bottom corner at gap 0.5d, right one at 1.5d (not in contact yet).
  const Index A = add_block(m, {{0.4, 1 + 0.5 * d}, {0.6, 1 + 1.5 * d}, {0.6, 1.2}, {0.4, 1.2}});
  DetectionReport r = detect_contacts(m, true);
  ASSERT_EQ(r.contacts, 1);
  EXPECT_EQ(r.created, 1);
  const Index left = m.blocks.ring_gp[m.blocks.ring_offset[A]];
  const Index right = m.blocks.ring_gp[m.blocks.ring_offset[A] + 1];
  ASSERT_EQ(m.contacts.corner[0], left);
  m.contacts.fn[0] = 123.0;
  m.contacts.fs[0] = -45.0;
  m.contacts.us[0] = 6e-6;
  m.contacts.state[0] = kContactSlipPast;
  m.contacts.dilation[0] = 1e-7;
  m.contacts.failed[0] = 0;  // pretend bonded, to see that `failed` is carried over too
  // Move A down 1.2 d: both rounded corners within d of B (measured from their arcs, about 0.4 d
  // inside the corner points); the left one is kept, the right one is new.
  translate(m, A, 0, -1.2 * d);
  r = detect_contacts(m, false);
  EXPECT_EQ(r.contacts, 2);
  EXPECT_EQ(r.kept, 1);
  EXPECT_EQ(r.created, 1);
  EXPECT_EQ(r.deleted, 0);
  const Index il = find_contact(m, left, B), ir = find_contact(m, right, B);
  ASSERT_GE(il, 0);
  ASSERT_GE(ir, 0);
  EXPECT_EQ(m.contacts.fn[il], 123.0);
  EXPECT_EQ(m.contacts.fs[il], -45.0);
  EXPECT_EQ(m.contacts.us[il], 6e-6);
  EXPECT_EQ(m.contacts.state[il], kContactSlipPast);
  EXPECT_EQ(m.contacts.dilation[il], 1e-7);
  EXPECT_EQ(m.contacts.failed[il], 0);             // history carried over (set by the test above)
  EXPECT_EQ(m.contacts.gap_ref[il], 0.0);          // initially 0.5 d apart: not bonded
  // The gap of the left corner: its arc against B's top face, (Ca_y - 1) - ra (0.7 d point overlap).
  const contact::Vertex vl = contact::vertex_rounding(m, A, 0, d);
  ASSERT_TRUE(vl.rounded);
  EXPECT_NEAR(m.contacts.gap[il], (vl.cy - 1.0) - vl.r, kGeomTol);
  EXPECT_LT(m.contacts.gap[il], 0.0);
  // New touching after the start: no bond, stress-free at zero gap.
  EXPECT_EQ(m.contacts.gap_ref[ir], 0.0);
  EXPECT_EQ(m.contacts.failed[ir], 1);
  EXPECT_EQ(m.contacts.fn[ir], 0.0);
  // Lift A clear: everything deleted.
  translate(m, A, 0, 3 * d);
  r = detect_contacts(m, false);
  EXPECT_EQ(r.contacts, 0);
  EXPECT_EQ(r.deleted, 2);
}

// A matched pair of corners (a twin pair) is one contact. Under load at a soft joint the overlap
// reaches the rounding length and swings with every vibration; the pair's decisions must not follow it.
// A pair that split whenever |P - Q| > d (the overlap counts in that distance), with a keeper that
// followed the deeper of the two gaps: on the elastic 10 cm Voronoi case (seed 2) a cell
// under the platen re-split and re-merged at every few re-detections, each time a contact appeared
// with its whole overlap at once, and the fill gained more energy from it than the platen put in.
TEST(ContactDetection, TwinPairStaysOneContactWhileItsOverlapSwingsAcrossD) {
  const double d = 0.01;
  Model m = empty_model(d);
  const Index A = add_block(m, rect(0, 0, 1, 1, {{}, {0.5}, {}, {}}));
  const Index B = add_block(m, rect(1, 0, 2, 1, {{}, {}, {}, {0.5}}));
  DetectionReport r = detect_contacts(m, true);
  ASSERT_EQ(r.contacts, 3);  // three matched pairs along x = 1
  std::vector<Index> keepers(m.contacts.corner.begin(), m.contacts.corner.end());
  std::sort(keepers.begin(), keepers.end());
  // Each pair is kept by its smaller gid, A's gridpoints (added first): the two corners of a pair are both
  // rounded (the 90 deg corners) or both flat (the midpoints), so the rounded-at-rest rule does not decide.
  for (Index k : keepers) EXPECT_EQ(m.gp.block[k], A);
  // B pressed into A by 0.6 d, 0.95 d, 0.6 d, ... and slid along the joint by 0.4 d: the corners of
  // each pair are 0.72 d, then 1.03 d apart, but slid apart by only 0.4 d.
  double dx = 0;
  for (int k = 0; k < 6; ++k) {
    const double target = (k % 2 == 0 ? -0.6 : -0.95) * d;
    translate(m, B, target - dx, k == 0 ? 0.4 * d : 0.0);
    dx = target;
    r = detect_contacts(m, false);
    EXPECT_EQ(r.contacts, 3) << "detection " << k;
    EXPECT_EQ(r.created, 0) << "detection " << k;
    EXPECT_EQ(r.deleted, 0) << "detection " << k;
    std::vector<Index> now(m.contacts.corner.begin(), m.contacts.corner.end());
    std::sort(now.begin(), now.end());
    EXPECT_EQ(now, keepers) << "detection " << k;
    for (std::size_t i = 0; i < m.contacts.size(); ++i) EXPECT_LT(m.contacts.gap[i], -0.3 * d);
  }
  // Slid apart along the joint by more than d: two blocks no longer sharing the point, two contacts.
  translate(m, B, 0, 1.0 * d);
  r = detect_contacts(m, false);
  EXPECT_GT(r.contacts, 3);
  // The corners that were dropped into a twin come back overlapping A (the joint is pressed 0.95 d):
  // the keeper's length carried them and moves off gradually, so theirs moves on gradually from 0,
  // pushing from contact (gap_ref 0), not force-free like a contact born overlapping out of nowhere.
  int split = 0;
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    if (std::find(keepers.begin(), keepers.end(), m.contacts.corner[i]) != keepers.end()) continue;
    if (m.contacts.gap[i] > -0.5 * d) continue;
    ++split;
    EXPECT_EQ(m.contacts.length[i], 0.0);
    EXPECT_GT(m.contacts.length_target[i], 0.0);
    EXPECT_EQ(m.contacts.gap_ref[i], 0.0);
  }
  EXPECT_GT(split, 0);
  EXPECT_EQ(r.born_overlapping, 0);
  // Slid back to 0.9 d: the pairs stay split (no merging and splitting at alternate re-detections of a
  // pair whose slide hovers at d, which pumps energy into a joint under the platen).
  const Index split_count = r.contacts;
  translate(m, B, 0, -0.5 * d);
  r = detect_contacts(m, false);
  EXPECT_EQ(r.contacts, split_count);
  EXPECT_EQ(r.created, 0);
  // Opened beyond d and closed again (still slid by 0.9 d): a matched pair is one contact again.
  translate(m, B, 2.5 * d, 0);
  r = detect_contacts(m, false);
  EXPECT_EQ(r.contacts, 0);
  translate(m, B, -2.5 * d, 0);
  r = detect_contacts(m, false);
  EXPECT_EQ(r.contacts, 3);
}

// A twin pair whose two corners no longer stand at one point: two cells of the model-3 case at 50 cm
// (seed 2) at a junction, at two consecutive re-detections (tests/unit/data/twin-junction-50cm.txt).
// Cell 55's corner Q (gid 1988) lies 1.45 d inside cell 54; cell 54's corner P (gid 1901), matched with
// Q at rest and the pair's keeper, is 0.9 d off cell 55. P's contact was deleted at the first (its gap
// beyond d) while Q's, a split twin, pushed. At the second a merge let P take over Q's history, force
// included, at P's open gap: the force was released at once with Q's spring energy and more, and the
// pair split and merged again at every re-detection while P's gap swung about d: -455 J/m on that
// run. Where the two gaps differ by more than d the pair stays two contacts; Q keeps its force.
TEST(ContactDetection, TwinKeeperDoesNotTakeOverAForceAcrossAGapDifferenceBeyondD) {
  std::ifstream in(std::string(ARCHDEM_SOURCE_DIR) + "/tests/unit/data/twin-junction-50cm.txt");
  ASSERT_TRUE(in) << "tests/unit/data/twin-junction-50cm.txt";
  Model m = empty_model(0.0022);  // the case's rounding length
  const double d = m.rounding;
  std::vector<std::array<double, 4>> later;  // per gridpoint: x1 y1 x2 y2
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream head(line);
    std::string word;
    long block_gid = 0, n = 0;
    head >> word >> block_gid >> n;
    ASSERT_EQ(word, "block");
    std::vector<Pt> ring;
    std::vector<GlobalId> gids;
    for (long k = 0; k < n; ++k) {
      long gid = 0;
      double x0, y0, x1, y1, x2, y2;
      in >> gid >> x0 >> y0 >> x1 >> y1 >> x2 >> y2;
      ring.push_back({x0, y0});
      gids.push_back(gid);
      later.push_back({x1, y1, x2, y2});
    }
    std::getline(in, line);
    const Index b = add_block(m, ring);
    m.blocks.gid[b] = block_gid;
    for (long k = 0; k < n; ++k) m.gp.gid[m.blocks.ring_gp[m.blocks.ring_offset[b] + k]] = gids[k];
  }
  ASSERT_EQ(m.blocks.size(), 2u);
  const Index A = 0, B = 1;  // cells 54 and 55
  auto gp_of = [&](GlobalId gid) {
    for (std::size_t g = 0; g < m.gp.size(); ++g)
      if (m.gp.gid[g] == gid) return static_cast<Index>(g);
    return Index{-1};
  };
  const Index P = gp_of(1901), Q = gp_of(1988);
  ASSERT_GE(P, 0);
  ASSERT_GE(Q, 0);
  auto place = [&](int which) {
    for (std::size_t g = 0; g < m.gp.size(); ++g) {
      m.gp.x[g] = later[g][2 * which];
      m.gp.y[g] = later[g][2 * which + 1];
    }
  };
  detect_contacts(m, true);  // at rest: P and Q one contact, kept by P
  ASSERT_GE(find_contact(m, P, B), 0);
  ASSERT_LT(find_contact(m, Q, A), 0);
  place(0);
  detect_contacts(m, false);
  ASSERT_LT(find_contact(m, P, B), 0) << "P's gap beyond d";
  const Index q0 = find_contact(m, Q, A);
  ASSERT_GE(q0, 0);
  EXPECT_LT(m.contacts.gap[q0], -d);
  m.contacts.fn[q0] = 3000.0;  // as it pushed on that run (3.6 kN/m)
  m.contacts.length[q0] = m.contacts.length_target[q0];
  place(1);
  detect_contacts(m, false);
  const Index p1 = find_contact(m, P, B), q1 = find_contact(m, Q, A);
  ASSERT_GE(p1, 0) << "P within d of B again";
  ASSERT_GE(q1, 0) << "Q merged into P, which took over its force";
  EXPECT_GT(m.contacts.gap[p1] - m.contacts.gap[q1], d);
  EXPECT_GT(m.contacts.gap[p1], 0.5 * d);
  EXPECT_EQ(m.contacts.fn[q1], 3000.0);
  EXPECT_EQ(m.contacts.fn[p1], 0.0);
  EXPECT_EQ(m.contacts.twin[p1], -1);
}

// The keeper of a twin pair where a rounded corner meets a flat vertex (a block standing on a bigger
// one whose top edge has gridpoints under its corners): the rounded corner touches the flat edge, the
// flat vertex is a point d' tan(45 deg / 2) off the corner's arc. The keeper must be the rounded corner
// even where the flat vertex has the smaller gid: kept by gid alone, the pair stayed apart and unbonded
// (all four Prestwood regression ctests failed, the fill's extrados gridpoints against the voussoirs).
TEST(ContactDetection, TwinKeeperIsTheCornerRoundedAtRest) {
  const double d = 0.01;
  Model m = empty_model(d);
  const Index B = add_block(m, rect(-1, 0, 2, 1, {{}, {}, {1.0 / 3, 2.0 / 3}, {}}));  // top: (1,1), (0,1) flat
  const Index A = add_block(m, rect(0, 1, 1, 1.5));
  detect_contacts(m, true);
  for (const double x : {0.0, 1.0}) {
    Index found = -1;
    for (std::size_t i = 0; i < m.contacts.size(); ++i) {
      const Index g = m.contacts.corner[i];
      if (std::abs(m.gp.x[g] - x) < 1e-12 && std::abs(m.gp.y[g] - 1.0) < 1e-12) {
        EXPECT_EQ(found, -1) << "two contacts at the pair at x = " << x;
        found = static_cast<Index>(i);
      }
    }
    ASSERT_GE(found, 0) << "x = " << x;
    EXPECT_EQ(m.contacts.block_a[found], A) << "x = " << x;  // A's rounded corner, not B's flat vertex
    EXPECT_NEAR(m.contacts.gap[found], 0.0, kGeomTol);
    EXPECT_EQ(m.contacts.failed[found], 0) << "bonded: it touches at rest";
    EXPECT_GE(m.contacts.twin[found], 0);
    EXPECT_LT(m.contacts.twin[found], m.gp.gid[m.blocks.ring_gp[m.blocks.ring_offset[A]]]);  // the flat one has the smaller gid
  }
  (void)B;
}

TEST(ContactDetection, ForceFollowsAChangedLengthGraduallyWithoutDrift) {
  // A (0.2 m wide, gridpoint in the middle of its bottom) pressed ov into B, unbonded: the corners carry
  // kn ov 0.05, the middle point kn ov 0.1. The middle gridpoint then moves 0.05 m along the face, so at
  // the re-detection the tributary lengths become 0.075, 0.1, 0.025. The normal force is total,
  // kn (gap_ref - gap) L: taking the new L at once would raise the left corner's force 1.5x in one step
  // (on the Voronoi cases a ring-joint end doubled its share and its force at a re-detection and rang).
  // The length the law uses follows the new one with a time constant of kContactLengthRelaxationSteps
  // steps: the first step moves 1/100 of the way, and in the end the force is kn ov L_new exactly, with
  // the stress-free gap untouched (no drift: lifted clear, nothing pushes).
  const double d = 0.01, ov = 1e-4;
  Model m = empty_model(d);
  const Index B = add_block(m, rect(0, 0, 1, 1));
  const Index A = add_block(m, rect(0.4, 1 - ov, 0.6, 1.2, {{0.5}}));
  detect_contacts(m, true);
  ASSERT_EQ(m.contacts.size(), 3u);
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {  // unbonded, closed by ov
    m.contacts.gap_ref[i] = 0.0;
    m.contacts.failed[i] = 1;
  }
  const Index left = m.blocks.ring_gp[m.blocks.ring_offset[A]], mid = left + 1, right = left + 2;
  const double kn = m.joint_materials[0].kn;
  const std::map<Index, double> l0{{left, 0.05}, {mid, 0.1}, {right, 0.05}}, l1{{left, 0.075}, {mid, 0.1}, {right, 0.025}};
  // Gaps of 1e-4 m from coordinates of 1 m: round-off 1e-12 m, 1e-8 of the force.
  auto expect_forces = [&](const std::map<Index, double>& l, const char* when) {
    for (Index g : {left, mid, right}) {
      const Index i = find_contact(m, g, B);
      ASSERT_GE(i, 0);
      EXPECT_NEAR(m.contacts.gap[i], -ov, kGeomTol);
      EXPECT_NEAR(m.contacts.fn[i], kn * ov * l.at(g), 1e-8 * kn * ov * l.at(g)) << when << ", gridpoint " << g;
    }
  };
  contact_forces(m, 1e-6, {});
  expect_forces(l0, "before");
  m.gp.x[mid] += 0.05;
  detect_contacts(m, false);
  for (Index g : {left, mid, right})
    EXPECT_NEAR(m.contacts.length_target[find_contact(m, g, B)], l1.at(g), kGeomTol);
  contact_forces(m, 1e-6, {});
  std::map<Index, double> first;
  for (Index g : {left, mid, right}) first[g] = l0.at(g) + (l1.at(g) - l0.at(g)) / kContactLengthRelaxationSteps;
  expect_forces(first, "first step after the re-detection");
  for (int k = 0; k < 40 * static_cast<int>(kContactLengthRelaxationSteps); ++k) contact_forces(m, 1e-6, {});
  expect_forces(l1, "after 40 time constants");
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    EXPECT_EQ(m.contacts.length[i], m.contacts.length_target[i]);
    EXPECT_EQ(m.contacts.gap_ref[i], 0.0);
  }
  // Lifted 0.5 d clear of B (still within d): nothing pushes.
  translate(m, A, 0.0, ov + 0.5 * d);
  detect_contacts(m, false);
  contact_forces(m, 1e-6, {});
  for (std::size_t i = 0; i < m.contacts.size(); ++i) EXPECT_EQ(m.contacts.fn[i], 0.0);
}

TEST(ContactDetection, MissingJointMaterialNamesTheBlocks) {
  Model m = empty_model(0.01);
  add_block(m, rect(0, 0, 1, 1), BlockKind::Voussoir);
  add_block(m, rect(1, 0, 2, 1), BlockKind::Voussoir);  // mortar joint: not defined
  try {
    detect_contacts(m, true);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("block 0"), std::string::npos) << msg;
    EXPECT_NE(msg.find("block 1"), std::string::npos) << msg;
  }
}

TEST(ContactDetection, LengthsAddUpToTheSharedEdgeMatchingAndNonMatching) {
  const double d = 0.01;
  // Matching: the same boundary gridpoints on both sides of x = 1.
  {
    Model m = empty_model(d);
    const Index A = add_block(m, rect(0, 0, 1, 1, {{0.5}, {0.13, 0.4, 0.77}, {0.5}, {}}));
    const Index B = add_block(m, rect(1, 0, 2, 1, {{}, {}, {}, {1 - 0.77, 1 - 0.4, 1 - 0.13}}));
    const DetectionReport r = detect_contacts(m, true);
    EXPECT_EQ(r.contacts, 5);  // 5 matched pairs of gridpoints: one contact per pair (twins merged)
    EXPECT_NEAR(pair_length(m, A, B), 1.0, 1e-12);
    // Matching mesh: stress-free and touching; the 90 deg corner-corner pairs have zero gap too.
    for (std::size_t i = 0; i < m.contacts.size(); ++i) {
      EXPECT_NEAR(m.contacts.gap[i], 0.0, kGeomTol);
      EXPECT_NEAR(std::abs(m.contacts.nx[i]), 1.0, kGeomTol);
    }
  }
  // Non-matching gridpoints along the interface.
  {
    Model m = empty_model(d);
    const Index A = add_block(m, rect(0, 0, 1, 1, {{}, {0.13, 0.4, 0.77}, {}, {}}));
    const Index B = add_block(m, rect(1, 0, 2, 1, {{}, {}, {}, {0.1, 0.35, 0.5, 0.61, 0.9}}));
    detect_contacts(m, true);
    EXPECT_NEAR(pair_length(m, A, B), 1.0, 1e-12);
    for (std::size_t i = 0; i < m.contacts.size(); ++i) EXPECT_NEAR(m.contacts.gap[i], 0.0, kGeomTol);
  }
}

// A closed joint under load: its faces overlap by kn-overlaps of order d (soft cell joints under the
// platen: 1.3 d). The lengths must still add up to the joint length once, at any overlap a contact
// has: were the other face to cover A's edge only within d of its line, past d every edge would
// count whole on both sides (the joint twice as stiff), and a joint swinging across d would double
// and halve its contacts' lengths with the vibration (docs/theory-contacts.md section 3).
TEST(ContactDetection, LengthsAddUpToTheJointLengthWhenItsFacesOverlapByMoreThanD) {
  const double d = 0.01;
  for (double ov : {0.5, 0.95, 1.2, 2.0}) {
    Model m = empty_model(d);
    const Index A = add_block(m, rect(0, 0, 1, 1, {{}, {0.13, 0.4, 0.77}, {}, {}}));
    const Index B = add_block(m, rect(1, 0, 2, 1, {{}, {}, {}, {1 - 0.77, 1 - 0.4, 1 - 0.13}}));
    detect_contacts(m, true);
    translate(m, B, -ov * d, 0);
    detect_contacts(m, false);
    double target = 0;
    for (std::size_t i = 0; i < m.contacts.size(); ++i)
      if (m.contacts.block_a[i] == A || m.contacts.block_a[i] == B) target += m.contacts.length_target[i];
    EXPECT_NEAR(target, 1.0, 1e-12) << "overlap " << ov << " d";
    EXPECT_EQ(m.contacts.size(), 5u) << "overlap " << ov << " d";
  }
}

// A closed joint pressed deeper than the query radius reached: soft cell joints under the platen
// overlap by their kn-overlap, 3.5 d on model 3 at 75 cm. A corner search reaching B's edges within
// 3 d only would, past about 3 d, lose a corner's contact or its facing edge, and the joint its
// length and its spring energy (-300 J/m on that run). Pressed in by d/4 per detection (the
// remap distance), every contact is kept and the lengths still add up to the joint length once.
TEST(ContactDetection, DeepJointKeepsItsContactsAndLengthBeyondTheQueryRadius) {
  const double d = 0.01;
  Model m = empty_model(d);
  const Index A = add_block(m, rect(0, 0, 1, 1, {{}, {0.13, 0.4, 0.77}, {}, {}}));
  const Index B = add_block(m, rect(1, 0, 2, 1, {{}, {}, {}, {1 - 0.77, 1 - 0.4, 1 - 0.13}}));
  detect_contacts(m, true);
  ASSERT_EQ(m.contacts.size(), 5u);
  for (int k = 1; k <= 24; ++k) {  // to 6 d
    translate(m, B, -0.25 * d, 0);
    const DetectionReport r = detect_contacts(m, false);
    const double ov = 0.25 * k;
    EXPECT_EQ(r.contacts, 5) << "overlap " << ov << " d";
    EXPECT_EQ(r.deleted, 0) << "overlap " << ov << " d";
    EXPECT_NEAR(pair_length(m, A, B), 1.0, 1e-12) << "overlap " << ov << " d (length the force uses)";
    double target = 0;
    for (std::size_t i = 0; i < m.contacts.size(); ++i) target += m.contacts.length_target[i];
    EXPECT_NEAR(target, 1.0, 1e-12) << "overlap " << ov << " d";
    // Each interior corner still faces the joint's other face, ov d inside it (the joint's end corners
    // lie nearer B's side faces, d inside them, measured from their arcs).
    for (std::size_t i = 0; i < m.contacts.size(); ++i)
      if (const double y = m.gp.y[m.contacts.corner[i]]; y > 0.01 && y < 0.99)
        EXPECT_NEAR(m.contacts.gap[i], -ov * d, 1e-9) << "overlap " << ov << " d, contact " << i;
  }
}

// Lengths continuous in the geometry (docs/theory-contacts.md section 3): a joint whose faces are not
// parallel (B tilted by 0.04 rad, its face from 2 d outside A's to 2 d inside at the ends, gridpoints not
// matching) is pressed in by 0.01 d per detection up to 1 d. Every kept contact's length may change per
// detection only by as much as the ends of its in-contact intervals move: the press over the faces' slope,
// 0.01 d / 0.04, for each of its two half-edges. A length that is a sum of binary tests (the other
// face's edge within a band, a neighbour within d, a midpoint within d) jumps by a quarter of an edge
// (3-9 cm here) whenever one flips: a vibrating joint at such a threshold doubles and halves its
// stiffness and pumps energy into itself.
TEST(ContactDetection, LengthsChangeContinuouslyAsATiltedJointIsPressedIn) {
  const double d = 0.01, tilt = 0.04, step = 0.01 * d;
  Model m = empty_model(d);
  const Index A = add_block(m, rect(0, 0, 1, 1, {{}, {0.13, 0.4, 0.77}, {}, {}}));
  const Index B = add_block(m, rect(1, 0, 2, 1, {{}, {}, {}, {0.1, 0.35, 0.5, 0.61, 0.9}}));
  // Tilt B about the joint's midpoint (1, 0.5): its face leans into A at the top, away at the bottom.
  for (Index p = m.blocks.ring_offset[B]; p < m.blocks.ring_offset[B + 1]; ++p) {
    const Index g = m.blocks.ring_gp[p];
    const double x = m.gp.x[g] - 1.0, y = m.gp.y[g] - 0.5;
    m.gp.x[g] = 1.0 + x * std::cos(tilt) - y * std::sin(tilt);
    m.gp.y[g] = 0.5 + x * std::sin(tilt) + y * std::cos(tilt);
  }
  detect_contacts(m, false);
  auto lengths = [&] {
    std::map<std::pair<Index, Index>, double> l;
    for (std::size_t i = 0; i < m.contacts.size(); ++i)
      l[{m.contacts.corner[i], m.contacts.block_b[i]}] = m.contacts.length_target[i];
    return l;
  };
  auto before = lengths();
  std::map<std::pair<Index, Index>, std::pair<double, double>> range;  // smallest, largest length
  double largest_jump = 0, largest_change = 0;
  int compared = 0;
  for (int k = 1; k <= 100; ++k) {
    translate(m, B, -step, 0);
    detect_contacts(m, false);
    const auto now = lengths();
    for (const auto& [key, l] : now) {
      if (auto it = before.find(key); it != before.end()) {
        largest_jump = std::max(largest_jump, std::abs(l - it->second));
        ++compared;
      }
      auto [it, fresh] = range.try_emplace(key, l, l);
      it->second = {std::min(it->second.first, l), std::max(it->second.second, l)};
      largest_change = std::max(largest_change, it->second.second - it->second.first);
    }
    before = now;
  }
  ASSERT_GT(compared, 500);
  EXPECT_LE(largest_jump, 2.0 * step / tilt * (1 + 1e-6)) << "largest change of a length in one detection";
  // The lengths do follow the geometry: the in-contact parts of the edges grow as the joint closes.
  EXPECT_GT(largest_change, 0.02);
  (void)A;
}

// A contact that appears during the run already overlapping B (its corner's nearest feature of B
// changed, or B was reached unseen) starts force-free: with gap_ref = 0 it pushed with kn (overlap) L in
// its first step, spring energy from nothing (1.5 kJ/m in one contact of model 2 at 20 cm).
// It resists further closing at once, and once it has let go it pushes from contact again.
TEST(ContactDetection, ContactBornOverlappingStartsForceFreeAndPushesFromContactAfterItOpens) {
  const double d = 0.01;
  Model m = empty_model(d);
  const Index A = add_block(m, rect(0, 0, 1, 1));
  const Index B = add_block(m, rect(1, 0, 2, 1));
  translate(m, B, -0.5 * d, 0);
  const DetectionReport r = detect_contacts(m, false);  // during a run: no bonds, no earlier contacts
  ASSERT_EQ(r.contacts, 2);                              // the two corner pairs at x = 1 (twins)
  EXPECT_EQ(r.born_overlapping, 2);
  auto push = [&](double dx) {
    translate(m, B, dx, 0);
    update_contact_geometry(m);
    std::fill(m.gp.fx.begin(), m.gp.fx.end(), 0.0);
    std::fill(m.gp.fy.begin(), m.gp.fy.end(), 0.0);
    contact_forces(m, 1e-6, {});
  };
  push(0.0);
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    EXPECT_NEAR(m.contacts.gap[i], -0.5 * d, kGeomTol);
    EXPECT_EQ(m.contacts.fn[i], 0.0);
  }
  push(-0.1 * d);  // 0.1 d deeper: resisted at once
  const double kn = m.joint_materials[0].kn;
  for (std::size_t i = 0; i < m.contacts.size(); ++i)
    EXPECT_NEAR(m.contacts.fn[i], kn * 0.1 * d * m.contacts.length[i], 1e-6 * kn * d * m.contacts.length[i]);
  push(0.7 * d);  // apart by 0.1 d: open
  for (std::size_t i = 0; i < m.contacts.size(); ++i) EXPECT_EQ(m.contacts.fn[i], 0.0);
  detect_contacts(m, false);
  for (std::size_t i = 0; i < m.contacts.size(); ++i) EXPECT_EQ(m.contacts.gap_ref[i], 0.0);
  push(-0.3 * d);  // 0.2 d into A: pushes from contact
  for (std::size_t i = 0; i < m.contacts.size(); ++i)
    EXPECT_NEAR(m.contacts.fn[i], kn * 0.2 * d * m.contacts.length[i], 1e-6 * kn * d * m.contacts.length[i]);
  (void)A;
}

TEST(ContactDetection, LengthOfABlockRestingOnABiggerOne) {
  const double d = 0.01;
  Model m = empty_model(d);
  // B's top edge runs (3,1) -> (0,1); gridpoints at x = 2.5, 2, 1.75, 1.3, 1, 0.5 (A's ends included,
  // as the case builder's conforming mesh gives); A's bottom gridpoints at x = 1.2, 1.5, 1.6.
  const Index B = add_block(m, rect(0, 0, 3, 1, {{}, {}, {0.5 / 3, 1.0 / 3, 1.25 / 3, 1.7 / 3, 2.0 / 3, 2.5 / 3}, {}}));
  const Index A = add_block(m, rect(1, 1, 2, 1.5, {{0.2, 0.5, 0.6}, {}, {}, {}}));
  detect_contacts(m, true);
  EXPECT_NEAR(pair_length(m, A, B), 1.0, 1e-12);
  // Without B's gridpoints under A (only B's polygon corners, far away): A's side carries it alone.
  Model m2 = empty_model(d);
  const Index B2 = add_block(m2, rect(0, 0, 3, 1));
  const Index A2 = add_block(m2, rect(1, 1, 2, 1.5, {{0.2, 0.5, 0.6}, {}, {}, {}}));
  const DetectionReport r = detect_contacts(m2, true);
  EXPECT_EQ(r.contacts, 5);
  EXPECT_NEAR(pair_length(m2, A2, B2), 1.0, 1e-12);
}

namespace {

// A staggered, slanted "masonry" assembly: rows of height 1 split by slanted joints at random
// positions, joints of neighbouring rows apart (T-junctions, no four-block points), every joint and
// bed subdivided so both sides have the same boundary gridpoints (a conforming mesh, as the case
// builder makes). Returns the joint length per block pair (from the construction).
Model staggered_assembly(unsigned seed, double d, std::map<std::pair<Index, Index>, double>* joints) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int rows = 3;
  const double width = 4.0;
  // Joint k of row r: bottom x and top x (slanted).
  std::vector<std::vector<std::pair<double, double>>> cuts(rows);
  for (int r = 0; r < rows; ++r) {
    cuts[r].push_back({0.0, 0.0});
    double x = 0.4 + 0.5 * u(rng) + (r % 2) * 0.3;
    while (x < width - 0.5) {
      const double slant = 0.3 * (u(rng) - 0.5);
      cuts[r].push_back({x - slant, x + slant});
      x += 0.8 + 0.4 * u(rng);
    }
    cuts[r].push_back({width, width});
  }
  Model m = empty_model(d);
  std::vector<std::vector<Index>> block_of(rows);
  // Bed points at height y: all joint ends of the row below (top) and above (bottom).
  auto bed_points = [&](int r_below, int r_above) {
    std::vector<double> xs;
    if (r_below >= 0)
      for (auto& c : cuts[r_below]) xs.push_back(c.second);
    if (r_above < rows)
      for (auto& c : cuts[r_above]) xs.push_back(c.first);
    for (double t = 0.37; t < width; t += 0.61) xs.push_back(t);  // extra shared bed gridpoints
    std::sort(xs.begin(), xs.end());
    std::vector<double> out;
    for (double x : xs)
      if (out.empty() || x - out.back() > 1e-9) out.push_back(x);
    return out;
  };
  const std::vector<double> joint_ts = {0.21, 0.5, 0.83};
  for (int r = 0; r < rows; ++r) {
    const double y0 = r, y1 = r + 1.0;
    const std::vector<double> below = bed_points(r - 1, r), above = bed_points(r, r + 1);
    for (std::size_t k = 0; k + 1 < cuts[r].size(); ++k) {
      const double xb0 = cuts[r][k].first, xt0 = cuts[r][k].second;
      const double xb1 = cuts[r][k + 1].first, xt1 = cuts[r][k + 1].second;
      std::vector<Pt> ring;
      for (double x : below)
        if (x >= xb0 - 1e-12 && x < xb1 - 1e-9) ring.push_back({std::max(x, xb0), y0});
      if (ring.empty() || std::abs(ring.front()[0] - xb0) > 1e-12) ring.insert(ring.begin(), {xb0, y0});
      ring.front()[0] = xb0;
      ring.push_back({xb1, y0});
      for (double t : joint_ts) ring.push_back({xb1 + t * (xt1 - xb1), y0 + t});
      std::vector<Pt> top;
      for (double x : above)
        if (x > xt0 + 1e-9 && x < xt1 - 1e-9) top.push_back({x, y1});
      ring.push_back({xt1, y1});
      for (auto it = top.rbegin(); it != top.rend(); ++it) ring.push_back(*it);
      ring.push_back({xt0, y1});
      for (auto it = joint_ts.rbegin(); it != joint_ts.rend(); ++it)
        ring.push_back({xb0 + *it * (xt0 - xb0), y0 + *it});
      // Drop the duplicate bottom start if the bed list already had xb0.
      std::vector<Pt> clean;
      for (const Pt& p : ring)
        if (clean.empty() || std::hypot(p[0] - clean.back()[0], p[1] - clean.back()[1]) > 1e-9) clean.push_back(p);
      block_of[r].push_back(add_block(m, clean));
    }
  }
  if (joints) {
    // Joint lengths from the construction: slanted joints within a row, bed overlaps between rows.
    for (int r = 0; r < rows; ++r)
      for (std::size_t k = 1; k + 1 < cuts[r].size(); ++k) {
        const double l = std::hypot(cuts[r][k].second - cuts[r][k].first, 1.0);
        (*joints)[{block_of[r][k - 1], block_of[r][k]}] = l;
      }
    for (int r = 0; r + 1 < rows; ++r)
      for (std::size_t i = 0; i + 1 < cuts[r].size(); ++i)
        for (std::size_t k = 0; k + 1 < cuts[r + 1].size(); ++k) {
          const double lo = std::max(cuts[r][i].second, cuts[r + 1][k].first);
          const double hi = std::min(cuts[r][i + 1].second, cuts[r + 1][k + 1].first);
          if (hi - lo > 1e-9) (*joints)[{block_of[r][i], block_of[r + 1][k]}] = hi - lo;
        }
  }
  return m;
}

}  // namespace

class ConformingAssembly : public ::testing::TestWithParam<std::tuple<unsigned, double>> {};

TEST_P(ConformingAssembly, IsStressFreeAndLengthsAddUp) {
  const auto [seed, d] = GetParam();
  std::map<std::pair<Index, Index>, double> joints;
  Model m = staggered_assembly(seed, d, &joints);
  const DetectionReport r = detect_contacts(m, true);
  EXPECT_GT(r.corner_corner, 0);  // the slanted joints' ends at the beds
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    if (m.contacts.type[i] == ContactType::CornerEdge && m.contacts.e0[i] != m.contacts.e1[i]) {
      // Along straight shared edges the gap is zero; next to a rounded corner of B (arc normal) it is
      // the small positive distance from the corner to the arc.
      EXPECT_GE(m.contacts.gap[i], -kGeomTol);
      EXPECT_LE(m.contacts.gap[i], d);
    }
    if (m.contacts.type[i] == ContactType::CornerCorner) {
      EXPECT_GE(m.contacts.gap[i], -kGeomTol);
      EXPECT_LE(m.contacts.gap[i], d);
    }
  }
  // Points in the flat parts of B's edges touch exactly.
  int flat = 0;
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    const double n2 = m.contacts.nx[i] * m.contacts.nx[i] + m.contacts.ny[i] * m.contacts.ny[i];
    EXPECT_NEAR(n2, 1.0, kGeomTol);
    if (std::abs(m.contacts.ny[i]) > 1 - 1e-12 && m.contacts.type[i] == ContactType::CornerEdge) {
      EXPECT_NEAR(m.contacts.gap[i], 0.0, kGeomTol);
      ++flat;
    }
  }
  EXPECT_GT(flat, 0);
  // Every joint once, over the contacts of corners that face the other block. Lone corners (no facing
  // edge) apart from B near a joint end or a junction carry a length for when they close but no force
  // as built: they are left out of the sum and checked below.
  auto is_lone_apart = [&](std::size_t i) { return (m.contacts.state[i] & kContactLone) && m.contacts.gap[i] > kGeomTol; };
  Model forces = m;
  contact_forces(forces, 1e-6, {});
  for (const auto& [pair, len] : joints) {
    double sum = 0;
    for (std::size_t i = 0; i < m.contacts.size(); ++i) {
      const Index a = std::min(m.contacts.block_a[i], m.contacts.block_b[i]);
      const Index b = std::max(m.contacts.block_a[i], m.contacts.block_b[i]);
      if (std::make_pair(a, b) == pair && !is_lone_apart(i)) sum += m.contacts.length[i];
    }
    EXPECT_NEAR(sum, len, 1e-12 * len) << pair.first << "-" << pair.second;
  }
  // Blocks that share no joint may still be within d near a junction (joint ends of two rows close
  // together), but such contacts are lone corners, open, and carry nothing.
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    const Index a = std::min(m.contacts.block_a[i], m.contacts.block_b[i]);
    const Index b = std::max(m.contacts.block_a[i], m.contacts.block_b[i]);
    if (!is_lone_apart(i)) continue;
    EXPECT_EQ(forces.contacts.fn[i], 0.0) << a << "-" << b;
    EXPECT_EQ(forces.contacts.fs[i], 0.0) << a << "-" << b;
  }
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    const Index a = std::min(m.contacts.block_a[i], m.contacts.block_b[i]);
    const Index b = std::max(m.contacts.block_a[i], m.contacts.block_b[i]);
    if (joints.count({a, b})) continue;
    EXPECT_TRUE(is_lone_apart(i)) << a << "-" << b;
  }
}

// Several layouts; d = 0.05 makes some bed edges next to joint ends shorter than 2d (d' < d).
INSTANTIATE_TEST_SUITE_P(Seeds, ConformingAssembly,
                         ::testing::Combine(::testing::Values(7u, 8u, 9u, 10u), ::testing::Values(0.02, 0.05)));

TEST(ContactDetection, DeterministicSortedOrderAndBinSizeIndependence) {
  const double d = 0.02;
  Model m = staggered_assembly(11, d, nullptr);
  // Perturb every gridpoint by up to d: gaps and overlaps of all kinds.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-d, d);
  for (std::size_t g = 0; g < m.gp.size(); ++g) {
    m.gp.x[g] += u(rng);
    m.gp.y[g] += u(rng);
  }
  Model brute = m, tiny = m, coarse = m;
  detect_contacts(m, true);
  contact::detect_contacts_with_cell(brute, true, 1e6);  // one cell: every edge is a candidate
  contact::detect_contacts_with_cell(tiny, true, 0.25 * d);
  contact::detect_contacts_with_cell(coarse, true, 1.3);
  ASSERT_GT(m.contacts.size(), 50u);
  for (const Model* o : {&brute, &tiny, &coarse}) {
    ASSERT_EQ(o->contacts.size(), m.contacts.size());
    for (std::size_t i = 0; i < m.contacts.size(); ++i) {
      // Same candidates, same arithmetic: bitwise equal.
      EXPECT_EQ(o->contacts.corner[i], m.contacts.corner[i]);
      EXPECT_EQ(o->contacts.block_b[i], m.contacts.block_b[i]);
      EXPECT_EQ(o->contacts.e0[i], m.contacts.e0[i]);
      EXPECT_EQ(o->contacts.e1[i], m.contacts.e1[i]);
      EXPECT_EQ(o->contacts.gap[i], m.contacts.gap[i]);
      EXPECT_EQ(o->contacts.nx[i], m.contacts.nx[i]);
      EXPECT_EQ(o->contacts.xi[i], m.contacts.xi[i]);
      EXPECT_EQ(o->contacts.length[i], m.contacts.length[i]);
    }
  }
  // Sorted by (corner gid, block_b gid), strictly (one contact per key).
  for (std::size_t i = 1; i < m.contacts.size(); ++i) {
    const auto k0 = std::make_pair(m.gp.gid[m.contacts.corner[i - 1]], m.blocks.gid[m.contacts.block_b[i - 1]]);
    const auto k1 = std::make_pair(m.gp.gid[m.contacts.corner[i]], m.blocks.gid[m.contacts.block_b[i]]);
    EXPECT_LT(k0, k1);
  }
  // Re-detection on the same positions keeps everything and changes nothing.
  Model again = m;
  const DetectionReport r = detect_contacts(again, false);
  EXPECT_EQ(r.kept, static_cast<Index>(m.contacts.size()));
  EXPECT_EQ(r.created, 0);
  for (std::size_t i = 0; i < m.contacts.size(); ++i) EXPECT_EQ(again.contacts.gap[i], m.contacts.gap[i]);
  // update_contact_geometry from the detected state reproduces the detected geometry.
  Model upd = m;
  update_contact_geometry(upd);
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    EXPECT_EQ(upd.contacts.gap[i], m.contacts.gap[i]);
    EXPECT_EQ(upd.contacts.e0[i], m.contacts.e0[i]);
  }
}

TEST(ContactDetection, LoneCornerOnAFaceGetsALengthTouchingOrNot) {
  // A square standing on one corner on B's top face: only the corner faces B, its edges leave B at
  // 45 deg. Touching or a little above the face: half the shorter adjacent edge (0.2 / 2). The gap is
  // that of the corner's arc, (sqrt(2) - 1) d above the corner point.
  const double d = 0.01, s = 0.2 / std::sqrt(2.0);
  for (double lift : {0.0, 0.5 * d}) {
    Model m = empty_model(d);
    const Index B = add_block(m, rect(0, 0, 1, 1));
    const Index A = add_block(m, {{0.5, 1 + lift}, {0.5 + s, 1 + lift + s}, {0.5, 1 + lift + 2 * s}, {0.5 - s, 1 + lift + s}});
    const DetectionReport r = detect_contacts(m, true);
    ASSERT_EQ(r.contacts, 1);
    const Index i = find_contact(m, m.blocks.ring_gp[m.blocks.ring_offset[A]], B);
    ASSERT_GE(i, 0);
    EXPECT_NEAR(m.contacts.gap[i], lift + (std::sqrt(2.0) - 1.0) * d, kGeomTol);
    EXPECT_NEAR(m.contacts.length[i], 0.1, kGeomTol);
    EXPECT_TRUE(m.contacts.state[i] & kContactLone);
  }
}

TEST(ContactDetection, LoneCornerThatClosesBetweenDetectionsPushes) {
  // The same square detected with its arc 0.51 d above the face (corner point 0.1 d; apart: no
  // force), then moved 0.6 d down without a re-detection (within the remap distance of two blocks
  // moving towards each other): the arc is 0.09 d into B and must push with kn * overlap * L at once.
  // With length 0 for a lone corner that was apart at the detection it would sink in with no force.
  const double d = 0.01, s = 0.2 / std::sqrt(2.0), lift = 0.1 * d, sink = 0.6 * d;
  Model m = empty_model(d);
  const Index B = add_block(m, rect(0, 0, 1, 1));
  const Index A = add_block(m, {{0.5, 1 + lift}, {0.5 + s, 1 + lift + s}, {0.5, 1 + lift + 2 * s}, {0.5 - s, 1 + lift + s}});
  detect_contacts(m, true);
  const Index corner = m.blocks.ring_gp[m.blocks.ring_offset[A]];
  const Index i = find_contact(m, corner, B);
  ASSERT_GE(i, 0);
  contact_forces(m, 1e-6, {});
  EXPECT_EQ(m.contacts.fn[i], 0.0);  // apart, unbonded: nothing
  translate(m, A, 0.0, -sink);
  update_contact_geometry(m);
  std::fill(m.gp.fx.begin(), m.gp.fx.end(), 0.0);
  std::fill(m.gp.fy.begin(), m.gp.fy.end(), 0.0);
  contact_forces(m, 1e-6, {});
  const double overlap = sink - lift - (std::sqrt(2.0) - 1.0) * d, expected = m.joint_materials[0].kn * overlap * 0.1;
  EXPECT_NEAR(m.contacts.gap[i], -overlap, 1e-12);
  // Exact up to round-off of the gap (1e-12 m of 1e-3 m).
  EXPECT_NEAR(m.contacts.fn[i], expected, 1e-8 * expected);
  EXPECT_NEAR(m.gp.fy[corner], expected, 1e-8 * expected);  // pushes A up
}
