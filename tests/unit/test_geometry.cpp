// Tests of the Voronoi tessellation and the block mesher (include/archdem/geometry.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "archdem/geometry.hpp"

namespace archdem {
namespace {

double cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}
double dist(const Point2& a, const Point2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }
double dist_to_segment(const Point2& p, const Point2& a, const Point2& b) {
  const double ex = b[0] - a[0], ey = b[1] - a[1];
  const double t = std::clamp(((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
  return std::hypot(p[0] - a[0] - t * ex, p[1] - a[1] - t * ey);
}
bool on_boundary(const Polygon& domain, const Point2& p, double tol) {
  for (std::size_t k = 0; k < domain.size(); ++k)
    if (dist_to_segment(p, domain[k], domain[(k + 1) % domain.size()]) <= tol) return true;
  return false;
}
bool inside(const Polygon& poly, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i][1] > y) != (poly[j][1] > y) &&
        x < poly[j][0] + (y - poly[j][1]) * (poly[i][0] - poly[j][0]) / (poly[i][1] - poly[j][1]))
      in = !in;
  return in;
}
// Proper or touching intersection of two closed segments (exact enough for test geometry: it is only
// asked about non-adjacent edges of one polygon).
bool segments_touch(const Point2& a, const Point2& b, const Point2& c, const Point2& d) {
  const double d1 = cross(a, b, c), d2 = cross(a, b, d), d3 = cross(c, d, a), d4 = cross(c, d, b);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on = [](const Point2& p, const Point2& q, const Point2& r) {  // r on segment pq, given collinear
    return std::min(p[0], q[0]) <= r[0] && r[0] <= std::max(p[0], q[0]) && std::min(p[1], q[1]) <= r[1] &&
           r[1] <= std::max(p[1], q[1]);
  };
  return (d1 == 0 && on(a, b, c)) || (d2 == 0 && on(a, b, d)) || (d3 == 0 && on(c, d, a)) || (d4 == 0 && on(c, d, b));
}
bool is_simple(const Polygon& p) {
  const std::size_t n = p.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // adjacent edges share a vertex
      if (segments_touch(p[i], p[(i + 1) % n], p[j], p[(j + 1) % n])) return false;
    }
  return true;
}
bool is_convex(const Polygon& p) {
  for (std::size_t i = 0; i < p.size(); ++i)
    if (cross(p[i], p[(i + 1) % p.size()], p[(i + 2) % p.size()]) < 0) return false;
  return true;
}

// An arch-fill-like domain: rectangle minus a circular segment (the extrados of a segmental arch),
// the arc discretised into `segments` straight edges.
Polygon arch_fill_domain(int segments = 40) {
  const double half_width = 2.0, height = 1.2, radius = 2.5, yc = -1.6;  // arc crown at y = 0.9
  const double x0 = std::sqrt(radius * radius - yc * yc);                // springing at y = 0
  const double th0 = std::atan2(-yc, x0);
  Polygon d{{-half_width, 0.0}, {-x0, 0.0}};
  for (int i = 1; i < segments; ++i) {
    const double th = std::numbers::pi - th0 - (std::numbers::pi - 2 * th0) * i / segments;
    d.push_back({radius * std::cos(th), yc + radius * std::sin(th)});
  }
  for (const Point2& q : Polygon{{x0, 0.0}, {half_width, 0.0}, {half_width, height}, {-half_width, height}})
    d.push_back(q);
  return d;
}

Polygon rectangle(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }

// Checks common to every tessellation: dense packing, validity, conformity, count, short edges.
void check_tessellation(const Polygon& domain, const VoronoiParams& p, const std::vector<Polygon>& cells,
                        const VoronoiReport& report) {
  const double area = polygon_area(domain);
  const double tol = 1e-9 * p.mean_size;  // same boundary tolerance as the implementation
  // Dense packing: the cell areas sum to the domain area. Coordinates are doubles rounded from exact
  // clipping results, so the sum is exact to ~1e-15 relative; 1e-9 is the documented requirement.
  double sum = 0;
  for (const auto& c : cells) sum += polygon_area(c);
  EXPECT_NEAR(sum / area, 1.0, 1e-9);
  EXPECT_NEAR(report.area_sum / area, 1.0, 1e-9);
  EXPECT_EQ(report.cells, cells.size());
  // Count within +-25% of A / v^2: the generator places round(A / v^2) seeds (acceptance at 0.5 v is
  // far from the jamming limit, so all are placed); clipping by a concave boundary adds pieces and
  // merging removes tiny ones, both a boundary effect of a few percent at these sizes.
  const double expected = area / (p.mean_size * p.mean_size);
  EXPECT_GT(static_cast<double>(cells.size()), 0.75 * expected);
  EXPECT_LT(static_cast<double>(cells.size()), 1.25 * expected);

  std::map<std::pair<Point2, Point2>, int> directed_edges;
  double shortest_checked = std::numeric_limits<double>::infinity();
  for (const auto& c : cells) {
    ASSERT_GE(c.size(), 3u);
    EXPECT_GT(polygon_area(c), 0.0) << "cell not counter-clockwise";
    EXPECT_TRUE(is_simple(c)) << "cell not simple";
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Point2& a = c[i];
      const Point2& b = c[(i + 1) % c.size()];
      ++directed_edges[{a, b}];
      // Edges with at most one end on the domain boundary can always be merged (the free end moves
      // onto the boundary end), so they must be at least the minimum length.
      if (!on_boundary(domain, a, tol) || !on_boundary(domain, b, tol))
        shortest_checked = std::min(shortest_checked, dist(a, b));
    }
  }
  EXPECT_GE(shortest_checked, p.min_edge_fraction * p.mean_size);
  // Conformity: an edge inside the domain is used by exactly two cells in opposite directions, with
  // bit-identical end points; an edge on the domain boundary by exactly one.
  for (const auto& [edge, count] : directed_edges) {
    const auto& [a, b] = edge;
    EXPECT_EQ(count, 1);
    const Point2 mid{0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])};
    const bool boundary_edge = on_boundary(domain, a, tol) && on_boundary(domain, b, tol) && on_boundary(domain, mid, tol);
    if (!boundary_edge) EXPECT_EQ(directed_edges.count({b, a}), 1u) << "unmatched edge";
  }
  // No gaps, no overlaps: sample points (offset by irrational fractions so none falls on an edge)
  // must each lie in exactly one cell.
  const int nx = 240, ny = 120;
  double xmin = domain[0][0], xmax = xmin, ymin = domain[0][1], ymax = ymin;
  for (const auto& q : domain) xmin = std::min(xmin, q[0]), xmax = std::max(xmax, q[0]), ymin = std::min(ymin, q[1]), ymax = std::max(ymax, q[1]);
  int bad = 0;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const double x = xmin + (xmax - xmin) * (i + 0.5 + 0.1 * std::numbers::sqrt2) / nx;
      const double y = ymin + (ymax - ymin) * (j + 0.5 + 0.1 * std::numbers::sqrt3) / ny;
      if (!inside(domain, x, y)) continue;
      int hits = 0;
      for (const auto& c : cells) hits += inside(c, x, y);
      bad += hits != 1;
    }
  EXPECT_EQ(bad, 0) << "points covered by zero or several cells";
}

TEST(Geometry, PolygonAreaSignedShoelace) {
  EXPECT_DOUBLE_EQ(polygon_area(rectangle(1, 2, 4, 4)), 6.0);
  Polygon cw = rectangle(1, 2, 4, 4);
  std::reverse(cw.begin(), cw.end());
  EXPECT_DOUBLE_EQ(polygon_area(cw), -6.0);
  EXPECT_DOUBLE_EQ(polygon_area({{0, 0}, {1, 0}, {0, 1}}), 0.5);
  // Far from the origin the shoelace about the first vertex keeps full precision (the side lengths
  // are the exact differences of the rounded coordinates).
  const double x1 = 1e6 + 0.1, y1 = 1e6 + 0.2;
  EXPECT_DOUBLE_EQ(polygon_area(rectangle(1e6, 1e6, x1, y1)), (x1 - 1e6) * (y1 - 1e6));
}

TEST(Geometry, VoronoiRectangleDenseValidConforming) {
  const Polygon domain = rectangle(0, 0, 2, 1);
  VoronoiParams p;
  p.mean_size = 0.1;
  p.seed = 7;
  VoronoiReport r;
  const auto cells = voronoi_tessellation(domain, p, &r);
  check_tessellation(domain, p, cells, r);
  EXPECT_GE(r.shortest_edge, p.min_edge_fraction * p.mean_size);  // convex domain: nothing forced
}

TEST(Geometry, VoronoiCellsConvexWithoutMerging) {
  // Without merging, cells are Voronoi cells clipped by a convex domain: convex. (Merging moves
  // vertices to edge midpoints, which may leave slight reflex angles in neighbouring cells.)
  const Polygon domain = rectangle(0, 0, 2, 1);
  VoronoiParams p;
  p.mean_size = 0.1;
  p.min_edge_fraction = 0.0;
  for (const auto& c : voronoi_tessellation(domain, p)) EXPECT_TRUE(is_convex(c));
  // In the non-convex domain, every cell not touching the boundary is a convex Voronoi cell.
  const Polygon fill = arch_fill_domain();
  int interior = 0;
  for (const auto& c : voronoi_tessellation(fill, p)) {
    if (std::any_of(c.begin(), c.end(), [&](const Point2& q) { return on_boundary(fill, q, 1e-9 * p.mean_size); }))
      continue;
    ++interior;
    EXPECT_TRUE(is_convex(c));
  }
  EXPECT_GT(interior, 100);
}

TEST(Geometry, VoronoiNonConvexDomain) {
  const Polygon domain = arch_fill_domain();
  for (int lloyd : {0, 3}) {
    VoronoiParams p;
    p.mean_size = 0.08;
    p.seed = 3;
    p.lloyd_iterations = lloyd;
    VoronoiReport r;
    const auto cells = voronoi_tessellation(domain, p, &r);
    check_tessellation(domain, p, cells, r);
  }
}

TEST(Geometry, VoronoiLloydEvensOutCellAreas) {
  // Lloyd's iterations drive the seeds towards a centroidal tessellation, whose cells are nearly
  // equal: the coefficient of variation of the cell areas must drop markedly.
  const Polygon domain = rectangle(0, 0, 2, 1);
  auto cv = [&](int iterations) {
    VoronoiParams p;
    p.mean_size = 0.1;
    p.lloyd_iterations = iterations;
    const auto cells = voronoi_tessellation(domain, p);
    double s = 0, s2 = 0;
    for (const auto& c : cells) s += polygon_area(c), s2 += polygon_area(c) * polygon_area(c);
    const double n = static_cast<double>(cells.size()), mean = s / n;
    return std::sqrt(s2 / n - mean * mean) / mean;
  };
  const double cv0 = cv(0), cv10 = cv(10);
  EXPECT_LT(cv10, 0.6 * cv0) << cv0 << " -> " << cv10;
}

TEST(Geometry, VoronoiDeterministic) {
  const Polygon domain = arch_fill_domain();
  VoronoiParams p;
  p.mean_size = 0.1;
  p.seed = 42;
  const auto a = voronoi_tessellation(domain, p);
  const auto b = voronoi_tessellation(domain, p);
  EXPECT_EQ(a, b);  // bit-identical
  p.seed = 43;
  EXPECT_NE(voronoi_tessellation(domain, p), a);
}

TEST(Geometry, VoronoiRejectsBadInput) {
  VoronoiParams p;
  Polygon cw = rectangle(0, 0, 1, 1);
  std::reverse(cw.begin(), cw.end());
  EXPECT_THROW(voronoi_tessellation(cw, p), InputError);
  EXPECT_THROW(voronoi_tessellation({{0, 0}, {1, 1}, {1, 0}, {0, 1}}, p), InputError);  // bow-tie
  EXPECT_THROW(voronoi_tessellation({{0, 0}, {1, 0}}, p), InputError);
  p.mean_size = 0;
  EXPECT_THROW(voronoi_tessellation(rectangle(0, 0, 1, 1), p), InputError);
  p.mean_size = 0.1;
  p.min_edge_fraction = 0.6;
  EXPECT_THROW(voronoi_tessellation(rectangle(0, 0, 1, 1), p), InputError);
}

// ---- mesh ----

Polygon ring_points(const Model& m, Index b) {
  Polygon r;
  for (Index i = m.blocks.ring_offset[b]; i < m.blocks.ring_offset[b + 1]; ++i)
    r.push_back({m.gp.x[m.blocks.ring_gp[i]], m.gp.y[m.blocks.ring_gp[i]]});
  return r;
}

// Model invariants that every mesh must satisfy.
void check_mesh(const std::vector<BlockOutline>& blocks, const MeshParams& p, const Model& m, const MeshReport& r) {
  ASSERT_EQ(m.blocks.size(), blocks.size());
  ASSERT_EQ(m.gp.gid.size(), m.gp.size());
  for (std::size_t g = 0; g < m.gp.size(); ++g) {
    EXPECT_EQ(m.gp.gid[g], static_cast<GlobalId>(g));
    EXPECT_EQ(m.gp.x[g], m.gp.x0[g]);
    EXPECT_EQ(m.gp.y[g], m.gp.y0[g]);
  }
  double max_edge = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const Index bi = static_cast<Index>(b);
    EXPECT_EQ(m.blocks.kind[b], blocks[b].kind);
    EXPECT_EQ(m.blocks.material[b], blocks[b].material);
    // Zones: counter-clockwise, of this block, with this block's gridpoints; edges <= h (CGAL's size
    // criterion bounds the longest edge; 1e-9 covers rounding of split points).
    double zone_area = 0;
    std::set<Index> used;
    for (Index k = m.blocks.zone_offset[b]; k < m.blocks.zone_offset[b + 1]; ++k) {
      const Index z = m.blocks.zone_list[k];
      EXPECT_EQ(m.zones.block[z], bi);
      EXPECT_EQ(m.zones.material[z], blocks[b].material);
      Polygon t;
      for (Index g : m.zones.gp[z]) {
        EXPECT_EQ(m.gp.block[g], bi);
        used.insert(g);
        t.push_back({m.gp.x[g], m.gp.y[g]});
      }
      EXPECT_GT(polygon_area(t), 0.0);
      EXPECT_DOUBLE_EQ(m.zones.area0[z], polygon_area(t));
      zone_area += polygon_area(t);
      for (int i = 0; i < 3; ++i) {
        EXPECT_LE(dist(t[i], t[(i + 1) % 3]), p.zone_size * (1 + 1e-9));
        max_edge = std::max(max_edge, dist(t[i], t[(i + 1) % 3]));
      }
    }
    // Zones tile the block: areas sum to the block area (round-off only).
    EXPECT_NEAR(zone_area, polygon_area(blocks[b].outline), 1e-12 * std::max(1.0, zone_area));
    // The ring: every outline vertex present in order, every other ring point on the outline edge
    // between them, and every ring gridpoint used by a zone of the block.
    const Polygon ring = ring_points(m, bi);
    const Polygon& o = blocks[b].outline;
    ASSERT_EQ(ring[0], o[0]);
    std::size_t next = 1;
    for (std::size_t i = 1; i < ring.size(); ++i) {
      if (next < o.size() && ring[i] == o[next]) {
        ++next;
        continue;
      }
      EXPECT_LT(dist_to_segment(ring[i], o[next - 1], o[next % o.size()]), 1e-12) << "ring point off its edge";
    }
    EXPECT_EQ(next, o.size()) << "outline vertices missing from the ring of block " << b;
    for (Index i = m.blocks.ring_offset[b]; i < m.blocks.ring_offset[b + 1]; ++i)
      EXPECT_TRUE(used.count(m.blocks.ring_gp[i])) << "ring gridpoint not in a zone";
  }
  EXPECT_DOUBLE_EQ(r.max_edge, max_edge);
}

TEST(Geometry, MeshTwoSquaresSharedEdgeMatches) {
  const std::vector<BlockOutline> blocks{{rectangle(0, 0, 1, 1), BlockKind::Fill, 0},
                                         {rectangle(1, 0, 2, 1), BlockKind::Voussoir, 1}};
  MeshParams p;
  p.zone_size = 0.1;
  Model m;
  const MeshReport r = mesh_blocks(blocks, p, m);
  check_mesh(blocks, p, m, r);
  // Input angles are 90 deg, so CGAL's quality bound holds everywhere (tolerance: rounding).
  EXPECT_GE(r.min_angle_deg, p.min_angle_deg - 1e-6);
  // Every gridpoint belongs to exactly one block: the shared edge x = 1 carries two copies of the
  // same points, one per block, with identical coordinates.
  std::multiset<double> y0, y1;
  for (std::size_t g = 0; g < m.gp.size(); ++g)
    if (m.gp.x[g] == 1.0) (m.gp.block[g] == 0 ? y0 : y1).insert(m.gp.y[g]);
  EXPECT_EQ(y0, y1);
  EXPECT_GE(y0.size(), 11u);  // edge of length 1 with zone edges <= 0.1: at least 11 points
}

TEST(Geometry, MeshTJunction) {
  // Block 0's right edge (1,0)-(1,2) carries the corner (1,1) of blocks 1 and 2: a T-junction.
  const std::vector<BlockOutline> blocks{{rectangle(0, 0, 1, 2), BlockKind::Generic, 0},
                                         {rectangle(1, 0, 2, 1), BlockKind::Generic, 0},
                                         {rectangle(1, 1, 2, 2), BlockKind::Generic, 0}};
  MeshParams p;
  p.zone_size = 0.25;
  Model m;
  const MeshReport r = mesh_blocks(blocks, p, m);
  check_mesh(blocks, p, m, r);
  const Polygon ring0 = ring_points(m, 0);
  EXPECT_NE(std::find(ring0.begin(), ring0.end(), Point2{1.0, 1.0}), ring0.end());
  std::set<double> left, right;
  for (std::size_t g = 0; g < m.gp.size(); ++g)
    if (m.gp.x[g] == 1.0) (m.gp.block[g] == 0 ? left : right).insert(m.gp.y[g]);
  EXPECT_EQ(left, right);
}

TEST(Geometry, MeshSeparatedBlocksAndHoleNotMeshed) {
  // A frame of four blocks round a 1 x 1 hole, and a separate block: faces in the hole and in the gap
  // belong to no block and are dropped.
  const std::vector<BlockOutline> blocks{{rectangle(0, 0, 3, 1), BlockKind::Generic, 0},
                                         {rectangle(2, 1, 3, 2), BlockKind::Generic, 0},
                                         {rectangle(0, 2, 3, 3), BlockKind::Generic, 0},
                                         {rectangle(0, 1, 1, 2), BlockKind::Generic, 0},
                                         {rectangle(5, 0, 6, 1), BlockKind::Generic, 0}};
  MeshParams p;
  p.zone_size = 0.2;
  Model m;
  const MeshReport r = mesh_blocks(blocks, p, m);
  check_mesh(blocks, p, m, r);
  double total = 0;
  for (double a : m.zones.area0) total += a;
  EXPECT_NEAR(total, 3 + 1 + 3 + 1 + 1, 1e-12);
}

TEST(Geometry, MeshRejectsOverlapsAndBadInput) {
  Model m;
  MeshParams p;
  EXPECT_THROW(mesh_blocks({{rectangle(0, 0, 1, 1)}, {rectangle(0.5, 0.5, 2, 2)}}, p, m), InputError);
  EXPECT_THROW(mesh_blocks({{rectangle(0, 0, 3, 3)}, {rectangle(1, 1, 2, 2)}}, p, m), InputError);  // nested
  Polygon cw = rectangle(0, 0, 1, 1);
  std::reverse(cw.begin(), cw.end());
  EXPECT_THROW(mesh_blocks({{cw}}, p, m), InputError);
  p.zone_size = -1;
  EXPECT_THROW(mesh_blocks({{rectangle(0, 0, 1, 1)}}, p, m), InputError);
}

TEST(Geometry, MeshVoronoiCellsOfArchFill) {
  const Polygon domain = arch_fill_domain();
  VoronoiParams vp;
  vp.mean_size = 0.08;
  const auto cells = voronoi_tessellation(domain, vp);
  std::vector<BlockOutline> blocks;
  for (const auto& c : cells) blocks.push_back({c, BlockKind::Cell, 2});
  MeshParams p;
  p.zone_size = 0.1;
  Model m;
  const MeshReport r = mesh_blocks(blocks, p, m);
  check_mesh(blocks, p, m, r);
  // Shared edges match: every ring edge inside the domain appears, reversed, in exactly one other ring.
  std::map<std::pair<Point2, Point2>, int> edges;
  for (Index b = 0; b < static_cast<Index>(m.blocks.size()); ++b) {
    const Polygon ring = ring_points(m, b);
    for (std::size_t i = 0; i < ring.size(); ++i) ++edges[{ring[i], ring[(i + 1) % ring.size()]}];
  }
  for (const auto& [e, n] : edges) {
    EXPECT_EQ(n, 1);
    if (!on_boundary(domain, e.first, 1e-9) || !on_boundary(domain, e.second, 1e-9))
      EXPECT_EQ(edges.count({e.second, e.first}), 1u) << "unmatched boundary edge";
  }
  // CGAL's angle bound holds except near input angles below 60 deg (Shewchuk's "small input angle"
  // clusters, which the mesher leaves unrefined to guarantee termination): every zone below the bound
  // must lie within one zone size of an outline corner with an input angle below 60 deg.
  std::vector<Point2> sharp;
  for (const auto& c : cells)
    for (std::size_t i = 0; i < c.size(); ++i) {
      const Point2& a = c[(i + c.size() - 1) % c.size()];
      const Point2& q = c[i];
      const Point2& b = c[(i + 1) % c.size()];
      double ang = std::atan2(cross(q, b, a), (b[0] - q[0]) * (a[0] - q[0]) + (b[1] - q[1]) * (a[1] - q[1]));
      if (ang < 0) ang += 2 * std::numbers::pi;
      if (ang < std::numbers::pi / 3) sharp.push_back(q);
    }
  for (std::size_t z = 0; z < m.zones.size(); ++z) {
    Polygon t;
    for (Index g : m.zones.gp[z]) t.push_back({m.gp.x[g], m.gp.y[g]});
    double min_angle = 180;
    for (int i = 0; i < 3; ++i) {
      const Point2 &a = t[i], &b = t[(i + 1) % 3], &c = t[(i + 2) % 3];
      min_angle = std::min(min_angle, std::atan2(std::abs(cross(a, b, c)), (b[0] - a[0]) * (c[0] - a[0]) + (b[1] - a[1]) * (c[1] - a[1])) * 180 / std::numbers::pi);
    }
    if (min_angle >= p.min_angle_deg - 1e-6) continue;
    const bool near_sharp = std::any_of(sharp.begin(), sharp.end(), [&](const Point2& s) {
      return std::min({dist(s, t[0]), dist(s, t[1]), dist(s, t[2])}) <= p.zone_size;
    });
    EXPECT_TRUE(near_sharp) << "zone " << z << " has min angle " << min_angle << " away from small input angles";
  }
}

TEST(Geometry, MeshDeterministic) {
  VoronoiParams vp;
  vp.mean_size = 0.1;
  std::vector<BlockOutline> blocks;
  for (const auto& c : voronoi_tessellation(arch_fill_domain(), vp)) blocks.push_back({c, BlockKind::Cell, 0});
  Model a, b;
  mesh_blocks(blocks, MeshParams{}, a);
  mesh_blocks(blocks, MeshParams{}, b);
  EXPECT_EQ(a.gp.x, b.gp.x);
  EXPECT_EQ(a.gp.y, b.gp.y);
  EXPECT_EQ(a.zones.gp, b.zones.gp);
  EXPECT_EQ(a.blocks.ring_gp, b.blocks.ring_gp);
}

}  // namespace
// The Hilbert order (the case builder's numbering of Voronoi cells): on a 2^k x 2^k grid of points the
// curve visits every point once and each step goes to one of the four neighbours (the property that
// keeps neighbours near in memory; a Morton order jumps across the square at every quadrant).
TEST(Geometry, HilbertOrderStepsToANeighbourOnAGrid) {
  const int n = 16;
  std::vector<Point2> pts;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) pts.push_back({0.3 * i + 5.0, 0.3 * j - 2.0});  // spacing 0.3, off the origin
  // Shuffle deterministically, so the order cannot come from the input order.
  std::vector<Point2> shuffled(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) shuffled[(k * 97) % pts.size()] = pts[k];
  const std::vector<std::size_t> order = hilbert_order(shuffled);
  ASSERT_EQ(order.size(), shuffled.size());
  std::vector<int> seen(shuffled.size(), 0);
  for (std::size_t k : order) ++seen[k];
  for (int s : seen) EXPECT_EQ(s, 1);
  for (std::size_t k = 1; k < order.size(); ++k) {
    const Point2& a = shuffled[order[k - 1]];
    const Point2& b = shuffled[order[k]];
    EXPECT_NEAR(std::hypot(a[0] - b[0], a[1] - b[1]), 0.3, 1e-9) << "step " << k;
  }
}

}  // namespace archdem
