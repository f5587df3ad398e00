// Voronoi tessellation of a simple (possibly non-convex) polygon: Itasca-style seed acceptance,
// Delaunay dual with exact predicates, exact clipping to the domain with CGAL's Boolean set
// operations, and merging of short edges in one shared vertex graph so neighbours stay conforming.
// The algorithm and its parameters are described in docs/theory-geometry.md.
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>

#include "archdem/geometry.hpp"

namespace archdem {
namespace {

using Epick = CGAL::Exact_predicates_inexact_constructions_kernel;
using Epeck = CGAL::Exact_predicates_exact_constructions_kernel;
using DtVertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Epick>;
using DtFaceBase = CGAL::Triangulation_face_base_with_info_2<int, Epick>;
using DtTds = CGAL::Triangulation_data_structure_2<DtVertexBase, DtFaceBase>;
using Delaunay = CGAL::Delaunay_triangulation_2<Epick, DtTds>;
using ExactPolygon = CGAL::Polygon_2<Epeck>;
using ExactPolygonWithHoles = CGAL::Polygon_with_holes_2<Epeck>;

// Accepted seeds are at least this fraction of v apart (Itasca's "distance range" acceptance). At
// 0.5 v the hard disks cover pi/16 ~ 0.2 of the area at the target density, about a third of the
// random-sequential-adsorption jamming limit (0.547), so acceptance stays high.
constexpr double kMinSeedSpacingFraction = 0.5;
// Bounded number of random tries per wanted seed before giving up on the rest.
constexpr int kSeedTriesPerSeed = 50;
// A cell vertex within this fraction of v of the domain boundary lies on it (clipping output is
// exact and only rounded to double, i.e. off by ~1e-16 relative).
constexpr double kBoundaryTolFraction = 1e-9;
// Passes of the short-edge merge; each pass collapses every collapsible short edge once.
constexpr int kMaxMergePasses = 20;
// Largest allowed min_edge_fraction: seeds are 0.5 v apart, so every interior cell contains a disk
// of radius 0.25 v; collapsing edges up to 0.4 v keeps cells far from degenerating.
constexpr double kMaxMinEdgeFraction = 0.4;
constexpr double kMaxCells = 5.0e6;

struct Rng {
  std::mt19937_64 engine;  // fully specified by the C++ standard: same sequence everywhere
  explicit Rng(std::uint64_t s) : engine(s) {}
  // 53 random bits scaled into [0, 1): bit-identical on every platform, which
  // std::uniform_real_distribution does not promise.
  double uniform() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }
};

struct Box {
  double xmin, ymin, xmax, ymax;
};

Box bounding_box(const Polygon& p) {
  Box b{p[0][0], p[0][1], p[0][0], p[0][1]};
  for (const auto& q : p) {
    b.xmin = std::min(b.xmin, q[0]);
    b.xmax = std::max(b.xmax, q[0]);
    b.ymin = std::min(b.ymin, q[1]);
    b.ymax = std::max(b.ymax, q[1]);
  }
  return b;
}

bool boxes_overlap(const Box& a, const Box& b, double tol) {
  return a.xmin <= b.xmax + tol && b.xmin <= a.xmax + tol && a.ymin <= b.ymax + tol &&
         b.ymin <= a.ymax + tol;
}

// Crossing-number test; points exactly on the boundary may go either way, which is harmless for seeds.
bool point_in_polygon(const Polygon& poly, double x, double y) {
  bool inside = false;
  const std::size_t n = poly.size();
  for (std::size_t i = 0, j = n - 1; i < n; j = i++) {
    const double xi = poly[i][0], yi = poly[i][1], xj = poly[j][0], yj = poly[j][1];
    if ((yi > y) != (yj > y)) {
      const double xc = xj + (y - yj) * (xi - xj) / (yi - yj);
      if (x < xc) inside = !inside;
    }
  }
  return inside;
}

double distance_to_segment(const Point2& p, const Point2& a, const Point2& b) {
  const double ex = b[0] - a[0], ey = b[1] - a[1];
  const double len2 = ex * ex + ey * ey;
  double t = len2 > 0 ? ((p[0] - a[0]) * ex + (p[1] - a[1]) * ey) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(p[0] - (a[0] + t * ex), p[1] - (a[1] + t * ey));
}

double distance(const Point2& a, const Point2& b) { return std::hypot(a[0] - b[0], a[1] - b[1]); }

ExactPolygon to_exact(const Polygon& p) {
  ExactPolygon e;
  for (const auto& q : p) e.push_back(Epeck::Point_2(q[0], q[1]));
  return e;
}

void validate(const Polygon& domain, const VoronoiParams& p) {
  const std::string where = "voronoi_tessellation: ";
  if (domain.size() < 3)
    throw InputError(where + "domain polygon has " + std::to_string(domain.size()) +
                     " vertices, at least 3 needed");
  for (std::size_t i = 0; i < domain.size(); ++i) {
    if (!std::isfinite(domain[i][0]) || !std::isfinite(domain[i][1]))
      throw InputError(where + "domain vertex " + std::to_string(i) + " is not finite");
    if (domain[i] == domain[(i + 1) % domain.size()])
      throw InputError(where + "domain vertices " + std::to_string(i) + " and " +
                       std::to_string((i + 1) % domain.size()) + " coincide");
  }
  if (!(p.mean_size > 0) || !std::isfinite(p.mean_size))
    throw InputError(where + "mean_size must be a positive length, got " + std::to_string(p.mean_size));
  if (!(p.min_edge_fraction >= 0) || p.min_edge_fraction > kMaxMinEdgeFraction)
    throw InputError(where + "min_edge_fraction must be in [0, 0.4], got " +
                     std::to_string(p.min_edge_fraction));
  if (p.lloyd_iterations < 0 || p.lloyd_iterations > 1000)
    throw InputError(where + "lloyd_iterations must be in [0, 1000], got " +
                     std::to_string(p.lloyd_iterations));
  const double area = polygon_area(domain);
  if (!(area > 0))
    throw InputError(where + "domain polygon must be counter-clockwise with positive area, got area " +
                     std::to_string(area));
  if (!to_exact(domain).is_simple()) throw InputError(where + "domain polygon is not simple");
  if (area / (p.mean_size * p.mean_size) > kMaxCells)
    throw InputError(where + "mean_size " + std::to_string(p.mean_size) +
                     " gives more than 5e6 cells for this domain");
}

// Random seeds inside the domain, accepted only at least kMinSeedSpacingFraction * v from every
// accepted seed (checked on a bucket grid whose cell equals that spacing, so a 3x3 look-up suffices).
std::vector<Point2> generate_seeds(const Polygon& domain, double area, const VoronoiParams& p) {
  const Box box = bounding_box(domain);
  const double v = p.mean_size;
  const auto wanted = static_cast<std::size_t>(std::max(1.0, std::round(area / (v * v))));
  const double spacing = kMinSeedSpacingFraction * v;
  const double spacing2 = spacing * spacing;
  const auto nx = static_cast<std::size_t>((box.xmax - box.xmin) / spacing) + 1;
  const auto ny = static_cast<std::size_t>((box.ymax - box.ymin) / spacing) + 1;
  std::vector<std::vector<int>> bucket(nx * ny);
  auto bucket_of = [&](double x, double y) {
    const auto ix = std::min(nx - 1, static_cast<std::size_t>((x - box.xmin) / spacing));
    const auto iy = std::min(ny - 1, static_cast<std::size_t>((y - box.ymin) / spacing));
    return std::pair{ix, iy};
  };

  Rng rng(p.seed);
  std::vector<Point2> seeds;
  seeds.reserve(wanted);
  const std::size_t max_tries = static_cast<std::size_t>(kSeedTriesPerSeed) * wanted;
  for (std::size_t tries = 0; seeds.size() < wanted && tries < max_tries; ++tries) {
    const double x = box.xmin + (box.xmax - box.xmin) * rng.uniform();
    const double y = box.ymin + (box.ymax - box.ymin) * rng.uniform();
    if (!point_in_polygon(domain, x, y)) continue;
    const auto [ix, iy] = bucket_of(x, y);
    bool too_close = false;
    for (std::size_t jx = ix > 0 ? ix - 1 : 0; jx <= std::min(nx - 1, ix + 1) && !too_close; ++jx)
      for (std::size_t jy = iy > 0 ? iy - 1 : 0; jy <= std::min(ny - 1, iy + 1) && !too_close; ++jy)
        for (int s : bucket[jx * ny + jy]) {
          const double dx = seeds[s][0] - x, dy = seeds[s][1] - y;
          if (dx * dx + dy * dy < spacing2) {
            too_close = true;
            break;
          }
        }
    if (too_close) continue;
    bucket[ix * ny + iy].push_back(static_cast<int>(seeds.size()));
    seeds.push_back({x, y});
  }
  return seeds;
}

// A piece of a clipped Voronoi cell.
struct Piece {
  int seed;
  Polygon ring;      // counter-clockwise
  bool clipped;      // went through the exact intersection with the domain
};

// Unclipped Voronoi cells of the seeds (as circumcentres of the Delaunay faces, counter-clockwise).
// Far dummy points bound the cells of hull seeds: a dummy is at least 3.5 bounding-box diagonals from
// any domain point while the nearest seed is within one diagonal, so inside the domain the cells are
// exactly the Voronoi cells of the seeds alone.
std::vector<Polygon> voronoi_cells(const std::vector<Point2>& seeds, const Box& box) {
  const double cx = 0.5 * (box.xmin + box.xmax), cy = 0.5 * (box.ymin + box.ymax);
  const double diag = std::hypot(box.xmax - box.xmin, box.ymax - box.ymin);
  const double r = 4.0 * diag;
  Delaunay dt;
  for (int i = -1; i <= 1; ++i)
    for (int j = -1; j <= 1; ++j)
      if (i != 0 || j != 0) dt.insert(Epick::Point_2(cx + i * r, cy + j * r))->info() = -1;
  // One by one in seed order (with the previous vertex as locate hint): deterministic structure.
  std::vector<Delaunay::Vertex_handle> handle(seeds.size());
  Delaunay::Face_handle hint;
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    handle[s] = dt.insert(Epick::Point_2(seeds[s][0], seeds[s][1]), hint);
    handle[s]->info() = static_cast<int>(s);
    hint = handle[s]->face();
  }
  // Each circumcentre computed once, so cells sharing it get bit-identical coordinates.
  std::vector<Point2> centre;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    const auto c = dt.circumcenter(f);
    f->info() = static_cast<int>(centre.size());
    centre.push_back({c.x(), c.y()});
  }
  std::vector<Polygon> cells(seeds.size());
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    auto fc = dt.incident_faces(handle[s]);  // circulates counter-clockwise
    const auto done = fc;
    Polygon& cell = cells[s];
    do {
      if (dt.is_infinite(fc)) throw std::logic_error("voronoi_tessellation: unbounded seed cell");
      const Point2& c = centre[fc->info()];
      if (cell.empty() || cell.back() != c) cell.push_back(c);
    } while (++fc != done);
    if (cell.size() > 1 && cell.front() == cell.back()) cell.pop_back();
  }
  return cells;
}

// Double nearest to an exact coordinate, computed from the exact value so that the same exact point
// always converts to the same double (the lazy kernel's interval approximation could differ).
double exact_to_double(const Epeck::FT& v) { return CGAL::to_double(CGAL::exact(v)); }

// Clips every cell exactly to the domain; cells whose bounding box touches no domain edge are inside
// and pass unchanged (their intersection with the domain is the cell itself).
std::vector<Piece> clip_cells(const std::vector<Polygon>& cells, const Polygon& domain,
                              const ExactPolygon& domain_exact, double tol) {
  std::vector<Box> edge_box(domain.size());
  for (std::size_t k = 0; k < domain.size(); ++k)
    edge_box[k] = bounding_box(Polygon{domain[k], domain[(k + 1) % domain.size()]});
  std::vector<Piece> pieces;
  pieces.reserve(cells.size() + cells.size() / 4);
  for (std::size_t s = 0; s < cells.size(); ++s) {
    const Polygon& cell = cells[s];
    const Box cb = bounding_box(cell);
    const bool touches = std::any_of(edge_box.begin(), edge_box.end(),
                                     [&](const Box& eb) { return boxes_overlap(cb, eb, tol); });
    if (!touches) {
      pieces.push_back({static_cast<int>(s), cell, false});
      continue;
    }
    const ExactPolygon ce = to_exact(cell);
    if (!ce.is_simple() || ce.orientation() != CGAL::COUNTERCLOCKWISE)
      throw std::logic_error("voronoi_tessellation: Voronoi cell of seed " + std::to_string(s) +
                             " is not a simple counter-clockwise polygon");
    std::vector<ExactPolygonWithHoles> out;
    CGAL::intersection(ce, domain_exact, std::back_inserter(out));
    for (const auto& pwh : out) {
      // The intersection of a convex cell with a simple polygon has simply connected components.
      if (pwh.has_holes()) throw std::logic_error("voronoi_tessellation: clipped cell with a hole");
      Polygon ring;
      for (auto it = pwh.outer_boundary().vertices_begin(); it != pwh.outer_boundary().vertices_end(); ++it)
        ring.push_back({exact_to_double(it->x()), exact_to_double(it->y())});
      pieces.push_back({static_cast<int>(s), std::move(ring), true});
    }
  }
  return pieces;
}

// Where a vertex may move: interior freely, boundary vertices along their domain edge, corners never.
struct VertexKind {
  enum Type : std::uint8_t { Interior, OnEdge, Corner } type = Interior;
  int index = -1;  // domain edge k (from vertex k to k+1) or domain vertex
};

struct PointHash {
  std::size_t operator()(const Point2& p) const {
    const auto a = std::bit_cast<std::uint64_t>(p[0]), b = std::bit_cast<std::uint64_t>(p[1]);
    return std::hash<std::uint64_t>()(a * 0x9E3779B97F4A7C15ull ^ b);
  }
};

// The tessellation as one vertex graph: cells are rings of shared vertex ids, so moving a vertex moves
// it in every cell at once.
class CellGraph {
 public:
  CellGraph(const std::vector<Piece>& pieces, const Polygon& domain, double tol) : domain_(domain) {
    std::unordered_map<Point2, int, PointHash> id_of;
    for (const Piece& pc : pieces) {
      std::vector<int> ring;
      for (const Point2& q : pc.ring) {
        auto [it, inserted] = id_of.try_emplace(q, static_cast<int>(pos_.size()));
        if (inserted) {
          pos_.push_back(q);
          kind_.push_back({});
        }
        if (pc.clipped) kind_[it->second] = classify(q, tol);
        if (ring.empty() || ring.back() != it->second) ring.push_back(it->second);
      }
      if (ring.size() > 1 && ring.front() == ring.back()) ring.pop_back();
      cells_.push_back(std::move(ring));
    }
    alive_.assign(cells_.size(), 1);
    incident_.resize(pos_.size());
    for (std::size_t c = 0; c < cells_.size(); ++c) {
      if (cells_[c].size() < 3) {
        alive_[c] = 0;
        continue;
      }
      for (int vtx : cells_[c]) incident_[vtx].push_back(static_cast<int>(c));
    }
  }

  // Collapses edges shorter than min_length, shortest first, as long as all cells stay valid.
  void merge_short_edges(double min_length) {
    if (!(min_length > 0)) return;
    for (int pass = 0; pass < kMaxMergePasses; ++pass) {
      std::vector<std::tuple<double, int, int>> shortest;
      for (std::size_t c = 0; c < cells_.size(); ++c) {
        if (!alive_[c]) continue;
        const auto& r = cells_[c];
        for (std::size_t i = 0; i < r.size(); ++i) {
          const int a = r[i], b = r[(i + 1) % r.size()];
          const double len = distance(pos_[a], pos_[b]);
          if (len < min_length) shortest.emplace_back(len, std::min(a, b), std::max(a, b));
        }
      }
      std::sort(shortest.begin(), shortest.end());
      shortest.erase(std::unique(shortest.begin(), shortest.end()), shortest.end());
      bool changed = false;
      for (const auto& [len0, a, b] : shortest) {
        if (incident_[a].empty() || incident_[b].empty() || !adjacent(a, b)) continue;
        if (distance(pos_[a], pos_[b]) >= min_length) continue;  // an earlier collapse moved them
        changed |= try_collapse(a, b);
      }
      if (!changed) break;
    }
  }

  std::vector<Polygon> polygons() const {
    std::vector<Polygon> out;
    for (std::size_t c = 0; c < cells_.size(); ++c) {
      if (!alive_[c]) continue;
      Polygon p;
      for (int vtx : cells_[c]) p.push_back(pos_[vtx]);
      out.push_back(std::move(p));
    }
    return out;
  }

 private:
  VertexKind classify(const Point2& q, double tol) const {
    const std::size_t n = domain_.size();
    int best = -1;
    double best_d = tol;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = distance(q, domain_[i]);
      if (d <= best_d) best = static_cast<int>(i), best_d = d;
    }
    if (best >= 0) return {VertexKind::Corner, best};
    best_d = tol;
    for (std::size_t k = 0; k < n; ++k) {
      const double d = distance_to_segment(q, domain_[k], domain_[(k + 1) % n]);
      if (d <= best_d) best = static_cast<int>(k), best_d = d;
    }
    if (best >= 0) return {VertexKind::OnEdge, best};
    return {};
  }

  bool adjacent(int a, int b) const {
    for (int c : incident_[a]) {
      const auto& r = cells_[c];
      for (std::size_t i = 0; i < r.size(); ++i) {
        const int p = r[i], q = r[(i + 1) % r.size()];
        if ((p == a && q == b) || (p == b && q == a)) return true;
      }
    }
    return false;
  }

  // Decides where the merged vertex of edge (a, b) goes, keeping boundary vertices on the boundary and
  // corners fixed. Returns false when the domain forbids the merge.
  bool merge_target(int a, int b, int& keep, int& gone, Point2& at, VertexKind& kind) const {
    const VertexKind ka = kind_[a], kb = kind_[b];
    const std::size_t n = domain_.size();
    const Point2 mid{0.5 * (pos_[a][0] + pos_[b][0]), 0.5 * (pos_[a][1] + pos_[b][1])};
    auto take = [&](int k, int g, const Point2& p, VertexKind kd) {
      keep = k, gone = g, at = p, kind = kd;
      return true;
    };
    if (ka.type == VertexKind::Interior && kb.type == VertexKind::Interior) return take(a, b, mid, ka);
    if (ka.type == VertexKind::Interior) return take(b, a, pos_[b], kb);
    if (kb.type == VertexKind::Interior) return take(a, b, pos_[a], ka);
    if (ka.type == VertexKind::Corner && kb.type == VertexKind::Corner)
      return ka.index == kb.index && take(a, b, domain_[ka.index], ka);
    if (ka.type == VertexKind::OnEdge && kb.type == VertexKind::OnEdge)
      return ka.index == kb.index && take(a, b, mid, ka);  // midpoint stays on the straight edge
    // A corner and an edge vertex: merge only along an edge that ends at the corner.
    const VertexKind corner = ka.type == VertexKind::Corner ? ka : kb;
    const VertexKind edge = ka.type == VertexKind::Corner ? kb : ka;
    if (edge.index != corner.index && static_cast<std::size_t>(edge.index + 1) % n != static_cast<std::size_t>(corner.index))
      return false;
    return ka.type == VertexKind::Corner ? take(a, b, domain_[ka.index], ka)
                                         : take(b, a, domain_[kb.index], kb);
  }

  bool try_collapse(int a, int b) {
    int keep = -1, gone = -1;
    Point2 at{};
    VertexKind kind;
    if (!merge_target(a, b, keep, gone, at, kind)) return false;
    std::vector<int> affected = incident_[keep];
    affected.insert(affected.end(), incident_[gone].begin(), incident_[gone].end());
    std::sort(affected.begin(), affected.end());
    affected.erase(std::unique(affected.begin(), affected.end()), affected.end());
    // The new position lies on the collapsed edge, so it is inside the union of the affected cells;
    // requiring every affected cell to stay simple and counter-clockwise rules out fold-overs.
    std::vector<std::vector<int>> rings(affected.size());
    for (std::size_t i = 0; i < affected.size(); ++i) {
      std::vector<int>& r = rings[i];
      for (int vtx : cells_[affected[i]]) {
        const int w = vtx == gone ? keep : vtx;
        if (r.empty() || r.back() != w) r.push_back(w);
      }
      if (r.size() > 1 && r.front() == r.back()) r.pop_back();
      if (r.size() < 3) continue;  // the cell collapses away; its neighbours cover its area
      std::vector<Epick::Point_2> poly;
      for (int w : r) poly.push_back(w == keep ? Epick::Point_2(at[0], at[1]) : Epick::Point_2(pos_[w][0], pos_[w][1]));
      // A named traits object: a temporary trips -Wmaybe-uninitialized inside CGAL.
      static const Epick traits;
      if (!CGAL::is_simple_2(poly.begin(), poly.end(), traits) ||
          CGAL::orientation_2(poly.begin(), poly.end(), traits) != CGAL::COUNTERCLOCKWISE)
        return false;
    }
    pos_[keep] = at;
    kind_[keep] = kind;
    std::vector<int> keep_cells;
    for (std::size_t i = 0; i < affected.size(); ++i) {
      const int c = affected[i];
      if (rings[i].size() < 3) {
        alive_[c] = 0;
        for (int w : rings[i]) {
          auto& inc = incident_[w];
          inc.erase(std::remove(inc.begin(), inc.end(), c), inc.end());
        }
        continue;
      }
      cells_[c] = std::move(rings[i]);
      keep_cells.push_back(c);
    }
    incident_[keep] = std::move(keep_cells);
    incident_[gone].clear();
    return true;
  }

  const Polygon& domain_;
  std::vector<Point2> pos_;
  std::vector<VertexKind> kind_;
  std::vector<std::vector<int>> cells_;
  std::vector<std::uint8_t> alive_;
  std::vector<std::vector<int>> incident_;
};

// Area-weighted centroid of all pieces of each seed's cell (Lloyd's step).
void move_seeds_to_centroids(std::vector<Point2>& seeds, const std::vector<Piece>& pieces, const Polygon& domain) {
  std::vector<double> area(seeds.size(), 0.0), mx(seeds.size(), 0.0), my(seeds.size(), 0.0);
  for (const Piece& pc : pieces) {
    const auto& r = pc.ring;
    const double ox = r[0][0], oy = r[0][1];
    for (std::size_t i = 1; i + 1 < r.size(); ++i) {
      const double ax = r[i][0] - ox, ay = r[i][1] - oy, bx = r[i + 1][0] - ox, by = r[i + 1][1] - oy;
      const double a = 0.5 * (ax * by - ay * bx);
      area[pc.seed] += a;
      mx[pc.seed] += a * (ox + r[i][0] + r[i + 1][0]) / 3.0;
      my[pc.seed] += a * (oy + r[i][1] + r[i + 1][1]) / 3.0;
    }
  }
  for (std::size_t s = 0; s < seeds.size(); ++s) {
    if (!(area[s] > 0)) continue;
    const double x = mx[s] / area[s], y = my[s] / area[s];
    // A centroid of a split cell in a non-convex domain may fall outside: keep the seed then.
    if (point_in_polygon(domain, x, y)) seeds[s] = {x, y};
  }
}

}  // namespace

std::vector<Polygon> voronoi_tessellation(const Polygon& domain, const VoronoiParams& p, VoronoiReport* report) {
  validate(domain, p);
  const double area = polygon_area(domain);
  const double tol = kBoundaryTolFraction * p.mean_size;
  const Box box = bounding_box(domain);
  const ExactPolygon domain_exact = to_exact(domain);

  std::vector<Point2> seeds = generate_seeds(domain, area, p);
  std::vector<Piece> pieces;
  if (seeds.empty()) {
    pieces.push_back({0, domain, true});  // a domain too thin to place a seed is one cell
  } else {
    pieces = clip_cells(voronoi_cells(seeds, box), domain, domain_exact, tol);
    for (int it = 0; it < p.lloyd_iterations; ++it) {
      move_seeds_to_centroids(seeds, pieces, domain);
      pieces = clip_cells(voronoi_cells(seeds, box), domain, domain_exact, tol);
    }
  }

  CellGraph graph(pieces, domain, tol);
  graph.merge_short_edges(p.min_edge_fraction * p.mean_size);
  std::vector<Polygon> cells = graph.polygons();

  if (report) {
    report->cells = cells.size();
    report->shortest_edge = std::numeric_limits<double>::infinity();
    report->area_sum = 0.0;
    for (const auto& c : cells) {
      report->area_sum += polygon_area(c);
      for (std::size_t i = 0; i < c.size(); ++i)
        report->shortest_edge = std::min(report->shortest_edge, distance(c[i], c[(i + 1) % c.size()]));
    }
  }
  return cells;
}

}  // namespace archdem
