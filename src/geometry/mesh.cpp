// Meshing of blocks into constant-strain triangles: all outlines go into one constrained Delaunay
// triangulation refined by CGAL's Delaunay mesher, so edges shared by two blocks get the same Steiner
// points on both sides; then each block receives its own copy of its gridpoints.
// The algorithm and its parameters are described in docs/theory-geometry.md.
#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "archdem/geometry.hpp"

namespace archdem {
namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Delaunay_mesh_vertex_base_2<K, CGAL::Triangulation_vertex_base_with_info_2<int, K>>;
using FaceInfoBase = CGAL::Triangulation_face_base_with_info_2<int, K>;
using FaceBase = CGAL::Delaunay_mesh_face_base_2<
    K, CGAL::Constrained_Delaunay_triangulation_face_base_2<K, CGAL::Constrained_triangulation_face_base_2<K, FaceInfoBase>>>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using CDT = CGAL::Constrained_Delaunay_triangulation_2<K, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;
using VertexHandle = CDT::Vertex_handle;
using FaceHandle = CDT::Face_handle;

// Outline vertices closer than this fraction of the model's bounding-box diagonal are one point, and
// a vertex that close to another block's edge is a T-junction on it (double-rounding of coordinates
// computed in different ways by the case builder is ~1e-16 relative).
constexpr double kSnapTolFraction = 1e-9;
// Ruppert/Shewchuk refinement terminates for angle bounds up to ~20.7 deg; CGAL usually reaches 30
// deg, beyond that it may not terminate.
constexpr double kMaxMinAngleDeg = 30.0;
// A constrained sub-edge continues an outline edge if its direction is within ~4.5e-5 rad of it;
// mesher Steiner points on an edge are midpoints, off the line only by rounding (~1e-16).
constexpr double kChainCosTol = 1e-9;

double distance(const Point2& a, const Point2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

void validate(const std::vector<BlockOutline>& blocks, const MeshParams& p) {
  const std::string where = "mesh_blocks: ";
  if (!(p.zone_size > 0) || !std::isfinite(p.zone_size))
    throw InputError(where + "zone_size must be a positive length, got " + std::to_string(p.zone_size));
  if (!(p.min_angle_deg > 0) || p.min_angle_deg > kMaxMinAngleDeg)
    throw InputError(where + "min_angle_deg must be in (0, 30], got " + std::to_string(p.min_angle_deg));
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    const Polygon& o = blocks[b].outline;
    const std::string name = "block " + std::to_string(b) + ": ";
    if (o.size() < 3)
      throw InputError(where + name + "outline has " + std::to_string(o.size()) + " vertices, at least 3 needed");
    for (std::size_t i = 0; i < o.size(); ++i) {
      if (!std::isfinite(o[i][0]) || !std::isfinite(o[i][1]))
        throw InputError(where + name + "outline vertex " + std::to_string(i) + " is not finite");
      if (o[i] == o[(i + 1) % o.size()])
        throw InputError(where + name + "outline vertices " + std::to_string(i) + " and " +
                         std::to_string((i + 1) % o.size()) + " coincide");
    }
    if (!(polygon_area(o) > 0))
      throw InputError(where + name + "outline must be counter-clockwise with positive area");
    std::vector<K::Point_2> poly;
    for (const auto& q : o) poly.emplace_back(q[0], q[1]);
    static const K traits;  // a named traits object (a temporary trips -Wmaybe-uninitialized in CGAL)
    if (!CGAL::is_simple_2(poly.begin(), poly.end(), traits)) throw InputError(where + name + "outline is not a simple polygon");
    if (blocks[b].material < 0) throw InputError(where + name + "material index is negative");
  }
}

// Buckets of point ids on a uniform grid, for near-point and near-segment queries.
class PointGrid {
 public:
  PointGrid(double x0, double y0, double cell) : x0_(x0), y0_(y0), cell_(cell) {}
  void add(const Point2& q, int id) { bucket_[key(ix(q[0]), iy(q[1]))].push_back(id); }
  template <class F>
  void visit(double xmin, double ymin, double xmax, double ymax, F&& f) const {
    for (std::int64_t i = ix(xmin); i <= ix(xmax); ++i)
      for (std::int64_t j = iy(ymin); j <= iy(ymax); ++j) {
        const auto it = bucket_.find(key(i, j));
        if (it != bucket_.end())
          for (int id : it->second) f(id);
      }
  }

 private:
  std::int64_t ix(double x) const { return static_cast<std::int64_t>(std::floor((x - x0_) / cell_)); }
  std::int64_t iy(double y) const { return static_cast<std::int64_t>(std::floor((y - y0_) / cell_)); }
  static std::uint64_t key(std::int64_t i, std::int64_t j) {
    return (static_cast<std::uint64_t>(i) << 32) ^ static_cast<std::uint64_t>(j & 0xffffffff);
  }
  double x0_, y0_, cell_;
  std::unordered_map<std::uint64_t, std::vector<int>> bucket_;
};

// Outline vertices merged within the snap tolerance, and outlines split at T-junctions: the result
// is, per block, a ring of unique point ids whose consecutive pairs become constraints.
struct Outlines {
  std::vector<Point2> point;
  std::vector<std::vector<int>> ring;
};

Outlines conform_outlines(const std::vector<BlockOutline>& blocks) {
  double xmin = std::numeric_limits<double>::infinity(), ymin = xmin, xmax = -xmin, ymax = -xmin;
  double edge_sum = 0;
  std::size_t edges = 0;
  for (const auto& b : blocks)
    for (std::size_t i = 0; i < b.outline.size(); ++i) {
      const Point2& q = b.outline[i];
      xmin = std::min(xmin, q[0]), xmax = std::max(xmax, q[0]);
      ymin = std::min(ymin, q[1]), ymax = std::max(ymax, q[1]);
      edge_sum += distance(q, b.outline[(i + 1) % b.outline.size()]);
      ++edges;
    }
  const double diag = std::hypot(xmax - xmin, ymax - ymin);
  const double tol = kSnapTolFraction * diag;

  Outlines out;
  out.ring.resize(blocks.size());
  PointGrid snap(xmin, ymin, 2 * tol);
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    std::vector<int>& ring = out.ring[b];
    for (const Point2& q : blocks[b].outline) {
      int id = -1;
      snap.visit(q[0] - tol, q[1] - tol, q[0] + tol, q[1] + tol, [&](int c) {
        if (id < 0 && distance(out.point[c], q) <= tol) id = c;
      });
      if (id < 0) {
        id = static_cast<int>(out.point.size());
        out.point.push_back(q);
        snap.add(q, id);
      }
      if (ring.empty() || ring.back() != id) ring.push_back(id);
    }
    if (ring.size() > 1 && ring.front() == ring.back()) ring.pop_back();
    if (ring.size() < 3)
      throw InputError("mesh_blocks: block " + std::to_string(b) + ": outline degenerates after merging "
                       "vertices closer than " + std::to_string(tol) + " m");
  }

  // T-junctions: a unique point within tol of the interior of another outline edge splits that edge.
  const double cell = std::max(edge_sum / static_cast<double>(edges), 1e3 * tol);
  PointGrid near(xmin, ymin, cell);
  for (std::size_t i = 0; i < out.point.size(); ++i) near.add(out.point[i], static_cast<int>(i));
  for (auto& ring : out.ring) {
    std::vector<int> split;
    for (std::size_t i = 0; i < ring.size(); ++i) {
      const int a = ring[i], c = ring[(i + 1) % ring.size()];
      const Point2 pa = out.point[a], pc = out.point[c];
      const double ex = pc[0] - pa[0], ey = pc[1] - pa[1], len2 = ex * ex + ey * ey;
      std::vector<std::pair<double, int>> on_edge;
      near.visit(std::min(pa[0], pc[0]) - tol, std::min(pa[1], pc[1]) - tol, std::max(pa[0], pc[0]) + tol,
                 std::max(pa[1], pc[1]) + tol, [&](int w) {
                   if (w == a || w == c) return;
                   const Point2& q = out.point[w];
                   const double t = ((q[0] - pa[0]) * ex + (q[1] - pa[1]) * ey) / len2;
                   if (t <= 0 || t >= 1) return;
                   if (std::hypot(q[0] - (pa[0] + t * ex), q[1] - (pa[1] + t * ey)) <= tol)
                     on_edge.emplace_back(t, w);
                 });
      std::sort(on_edge.begin(), on_edge.end());
      split.push_back(a);
      for (const auto& [t, w] : on_edge) split.push_back(w);
    }
    ring = std::move(split);
  }
  return out;
}

// The face to the left of the directed edge (a, b), which must be an edge of the triangulation.
FaceHandle left_face(const CDT& cdt, VertexHandle a, VertexHandle b) {
  FaceHandle f;
  int i = 0;
  if (!cdt.is_edge(a, b, f, i)) throw std::logic_error("mesh_blocks: outline edge missing from the triangulation");
  // Going counter-clockwise round f, the edge opposite vertex i runs from vertex ccw(i) to vertex cw(i).
  return f->vertex(CDT::ccw(i)) == a ? f : f->neighbor(i);
}

// Vertices along the constrained chain from a to b (a included, b excluded), following at each vertex
// the constrained edge best aligned with the direction to b.
void append_chain(const CDT& cdt, VertexHandle a, VertexHandle b, std::vector<VertexHandle>& out) {
  VertexHandle w = a;
  const std::size_t limit = cdt.number_of_vertices();
  for (std::size_t step = 0; w != b; ++step) {
    if (step > limit) throw std::logic_error("mesh_blocks: constrained chain does not close");
    out.push_back(w);
    const double bx = b->point().x() - w->point().x(), by = b->point().y() - w->point().y();
    const double blen = std::hypot(bx, by);
    VertexHandle best;
    double best_cos = -2;
    auto ec = cdt.incident_edges(w);
    const auto done = ec;
    do {
      if (cdt.is_infinite(*ec) || !cdt.is_constrained(*ec)) continue;
      const FaceHandle f = ec->first;
      const int i = ec->second;
      const VertexHandle x = f->vertex(CDT::ccw(i)) == w ? f->vertex(CDT::cw(i)) : f->vertex(CDT::ccw(i));
      const double dx = x->point().x() - w->point().x(), dy = x->point().y() - w->point().y();
      const double c = (dx * bx + dy * by) / (std::hypot(dx, dy) * blen);
      if (c > best_cos) best_cos = c, best = x;
    } while (++ec != done);
    if (best_cos < 1 - kChainCosTol) throw std::logic_error("mesh_blocks: outline edge lost in the triangulation");
    w = best;
  }
}

double triangle_min_angle_deg(const Point2& a, const Point2& b, const Point2& c) {
  auto angle = [](const Point2& p, const Point2& q, const Point2& r) {
    const double ux = q[0] - p[0], uy = q[1] - p[1], vx = r[0] - p[0], vy = r[1] - p[1];
    return std::atan2(std::abs(ux * vy - uy * vx), ux * vx + uy * vy);
  };
  return std::min({angle(a, b, c), angle(b, c, a), angle(c, a, b)}) * 180.0 / std::numbers::pi;
}

// The outline points inserted into `cdt`, and the outline edges as constraints. Returns the vertex
// of each outline point.
std::vector<VertexHandle> insert_outlines(const Outlines& outlines, CDT& cdt) {
  std::vector<VertexHandle> vertex(outlines.point.size());
  FaceHandle hint;
  for (std::size_t i = 0; i < outlines.point.size(); ++i) {
    vertex[i] = cdt.insert(K::Point_2(outlines.point[i][0], outlines.point[i][1]), hint);
    hint = vertex[i]->face();
  }
  for (const auto& ring : outlines.ring)
    for (std::size_t i = 0; i < ring.size(); ++i) cdt.insert_constraint(vertex[ring[i]], vertex[ring[(i + 1) % ring.size()]]);
  // Crossing constraints make the triangulation insert their intersection points.
  if (cdt.number_of_vertices() != outlines.point.size())
    throw InputError("mesh_blocks: block outlines cross each other (blocks overlap)");
  return vertex;
}

// The faces of each block, found by flooding from start[b] (the face left of the block's first
// outline edge) without crossing constraints; each face's info() becomes its block (-1: none). A face
// reached from two blocks, or the outside reached from a block, means that blocks overlap.
std::vector<std::vector<FaceHandle>> classify_faces(CDT& cdt, const std::vector<FaceHandle>& start) {
  const std::size_t nb = start.size();
  std::vector<std::vector<FaceHandle>> block_faces(nb);
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info() = -1;
  for (std::size_t b = 0; b < nb; ++b) {
    std::deque<FaceHandle> queue{start[b]};
    if (cdt.is_infinite(start[b])) throw std::logic_error("mesh_blocks: block outside the triangulation");
    start[b]->info() = static_cast<int>(b);
    while (!queue.empty()) {
      const FaceHandle f = queue.front();
      queue.pop_front();
      block_faces[b].push_back(f);
      for (int i = 0; i < 3; ++i) {
        if (f->is_constrained(i)) continue;
        const FaceHandle g = f->neighbor(i);
        if (g->info() == static_cast<int>(b)) continue;
        if (g->info() >= 0 || cdt.is_infinite(g))
          throw InputError("mesh_blocks: block " + std::to_string(b) + " overlaps " +
                           (cdt.is_infinite(g) ? std::string("the outside") : "block " + std::to_string(g->info())));
        g->info() = static_cast<int>(b);
        queue.push_back(g);
      }
    }
  }
  return block_faces;
}

// A block whose faces do not fill its outline has another block inside it.
void check_no_nested_blocks(const std::vector<BlockOutline>& blocks, const std::vector<std::vector<FaceHandle>>& block_faces) {
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    double area = 0;
    for (const auto& f : block_faces[b])
      area += polygon_area({{f->vertex(0)->point().x(), f->vertex(0)->point().y()},
                            {f->vertex(1)->point().x(), f->vertex(1)->point().y()},
                            {f->vertex(2)->point().x(), f->vertex(2)->point().y()}});
    const double outline_area = polygon_area(blocks[b].outline);
    if (std::abs(area - outline_area) > 1e-9 * outline_area)
      throw InputError("mesh_blocks: block " + std::to_string(b) + " contains another block");
  }
}

// The blocks' faces in the conforming triangulation of the outlines (before refinement); marks the
// faces inside blocks as the mesher's domain.
void mark_domain(const std::vector<BlockOutline>& blocks, const Outlines& outlines, const std::vector<VertexHandle>& vertex,
                 CDT& cdt) {
  std::vector<FaceHandle> start(blocks.size());
  for (std::size_t b = 0; b < blocks.size(); ++b)
    start[b] = left_face(cdt, vertex[outlines.ring[b][0]], vertex[outlines.ring[b][1]]);
  check_no_nested_blocks(blocks, classify_faces(cdt, start));
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->set_in_domain(f->info() >= 0);
}

// Shape bound of CGAL's criteria is the squared sine of the smallest angle; size bound is the
// longest edge.
void refine(const MeshParams& p, CDT& cdt) {
  const double sine = std::sin(p.min_angle_deg * std::numbers::pi / 180.0);
  CGAL::refine_Delaunay_mesh_2(cdt, Criteria(sine * sine, p.zone_size), true);
}

// The refined triangulation seen block by block: boundary rings through all Steiner points, and the
// faces of each block (found again: the mesher replaced many of them).
struct BlockMesh {
  std::vector<std::vector<VertexHandle>> ring;
  std::vector<std::vector<FaceHandle>> faces;
};

BlockMesh block_mesh(const Outlines& outlines, const std::vector<VertexHandle>& vertex, CDT& cdt) {
  const std::size_t nb = outlines.ring.size();
  BlockMesh bm;
  bm.ring.resize(nb);
  std::vector<FaceHandle> start(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    const auto& r = outlines.ring[b];
    for (std::size_t i = 0; i < r.size(); ++i) append_chain(cdt, vertex[r[i]], vertex[r[(i + 1) % r.size()]], bm.ring[b]);
    start[b] = left_face(cdt, bm.ring[b][0], bm.ring[b][1]);
  }
  bm.faces = classify_faces(cdt, start);
  return bm;
}

// Gridpoints per block: boundary ring first, then interior points sorted by coordinates. Numbers the
// triangulation's vertices (info()) on the way.
std::vector<std::vector<VertexHandle>> block_gridpoints(const BlockMesh& bm, CDT& cdt) {
  int nv = 0;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) v->info() = nv++;
  std::vector<int> stamp(nv, -1);
  const std::size_t nb = bm.ring.size();
  std::vector<std::vector<VertexHandle>> block_gp(nb);
  for (std::size_t b = 0; b < nb; ++b) {
    auto& list = block_gp[b];
    list = bm.ring[b];
    for (const auto& v : bm.ring[b]) stamp[v->info()] = static_cast<int>(b);
    const std::size_t nring = list.size();
    for (const auto& f : bm.faces[b])
      for (int i = 0; i < 3; ++i)
        if (stamp[f->vertex(i)->info()] != static_cast<int>(b)) {
          stamp[f->vertex(i)->info()] = static_cast<int>(b);
          list.push_back(f->vertex(i));
        }
    std::sort(list.begin() + static_cast<std::ptrdiff_t>(nring), list.end(), [](const VertexHandle& u, const VertexHandle& w) {
      return std::pair{u->point().x(), u->point().y()} < std::pair{w->point().x(), w->point().y()};
    });
  }
  return block_gp;
}

void reset_model(Model& m, std::size_t ngp, std::size_t nzones, std::size_t nb) {
  m.gp = Gridpoints{};
  m.zones = Zones{};
  m.blocks = Blocks{};
  m.gp.resize(ngp);
  m.zones.resize(nzones);
  m.blocks.gid.resize(nb);
  m.blocks.kind.resize(nb);
  m.blocks.material.resize(nb);
  m.blocks.ring_offset.assign(nb + 1, 0);
  m.blocks.zone_offset.assign(nb + 1, 0);
}

MeshReport empty_report() {
  MeshReport report;
  report.smallest_zone_area = std::numeric_limits<double>::infinity();
  report.shortest_edge = std::numeric_limits<double>::infinity();
  report.min_angle_deg = 180.0;
  report.max_edge = 0.0;
  return report;
}

// Block b's gridpoints appended to the model from index g on; local[v->info()] becomes each one's index.
void add_block_gridpoints(const std::vector<VertexHandle>& gps, Index bi, Index& g, std::vector<Index>& local, Model& m) {
  for (const auto& v : gps) {
    local[v->info()] = g;
    m.gp.gid[g] = g;
    m.gp.x[g] = m.gp.x0[g] = v->point().x();
    m.gp.y[g] = m.gp.y0[g] = v->point().y();
    m.gp.block[g] = bi;
    ++g;
  }
}

void add_block_ring(const std::vector<VertexHandle>& ring, const std::vector<Index>& local, Model& m, MeshReport& report) {
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Index a = local[ring[i]->info()];
    m.blocks.ring_gp.push_back(a);
    const Index c = local[ring[(i + 1) % ring.size()]->info()];
    report.shortest_edge = std::min(report.shortest_edge, std::hypot(m.gp.x[a] - m.gp.x[c], m.gp.y[a] - m.gp.y[c]));
  }
}

// Block bi's faces appended to the model as zones from index z on.
void add_block_zones(const std::vector<FaceHandle>& faces, const BlockOutline& block, Index bi, const std::vector<Index>& local,
                     Index& z, Model& m, MeshReport& report) {
  for (const auto& f : faces) {
    std::array<Index, 3> t{local[f->vertex(0)->info()], local[f->vertex(1)->info()], local[f->vertex(2)->info()]};
    std::array<Point2, 3> q;
    for (int i = 0; i < 3; ++i) q[i] = {m.gp.x[t[i]], m.gp.y[t[i]]};
    const double area = polygon_area(Polygon(q.begin(), q.end()));
    m.zones.gid[z] = z;
    m.zones.gp[z] = t;
    m.zones.material[z] = block.material;
    m.zones.block[z] = bi;
    m.zones.area0[z] = area;
    m.blocks.zone_list.push_back(z);
    report.smallest_zone_area = std::min(report.smallest_zone_area, area);
    report.min_angle_deg = std::min(report.min_angle_deg, triangle_min_angle_deg(q[0], q[1], q[2]));
    for (int i = 0; i < 3; ++i) report.max_edge = std::max(report.max_edge, distance(q[i], q[(i + 1) % 3]));
    ++z;
  }
}

// The model's gridpoints, zones and blocks from the block mesh; returns the mesh quality figures.
MeshReport fill_model(const std::vector<BlockOutline>& blocks, const BlockMesh& bm,
                      const std::vector<std::vector<VertexHandle>>& block_gp, std::size_t nvertices, Model& m) {
  const std::size_t nb = blocks.size();
  std::size_t ngp = 0, nzones = 0;
  for (std::size_t b = 0; b < nb; ++b) nzones += bm.faces[b].size();
  for (std::size_t b = 0; b < nb; ++b) ngp += block_gp[b].size();
  reset_model(m, ngp, nzones, nb);
  std::vector<Index> local(nvertices, -1);
  MeshReport report = empty_report();
  Index g = 0, z = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    const Index bi = static_cast<Index>(b);
    m.blocks.gid[b] = bi;
    m.blocks.kind[b] = blocks[b].kind;
    m.blocks.material[b] = blocks[b].material;
    add_block_gridpoints(block_gp[b], bi, g, local, m);
    add_block_ring(bm.ring[b], local, m, report);
    m.blocks.ring_offset[b + 1] = static_cast<Index>(m.blocks.ring_gp.size());
    add_block_zones(bm.faces[b], blocks[b], bi, local, z, m, report);
    m.blocks.zone_offset[b + 1] = static_cast<Index>(m.blocks.zone_list.size());
  }
  return report;
}

}  // namespace

MeshReport mesh_blocks(const std::vector<BlockOutline>& blocks, const MeshParams& p, Model& m) {
  validate(blocks, p);
  const Outlines outlines = conform_outlines(blocks);
  CDT cdt;
  const std::vector<VertexHandle> vertex = insert_outlines(outlines, cdt);
  mark_domain(blocks, outlines, vertex, cdt);
  if (!blocks.empty()) refine(p, cdt);
  const BlockMesh bm = block_mesh(outlines, vertex, cdt);
  const auto block_gp = block_gridpoints(bm, cdt);
  const MeshReport report = fill_model(blocks, bm, block_gp, cdt.number_of_vertices(), m);
  return blocks.empty() ? MeshReport{} : report;
}

}  // namespace archdem
