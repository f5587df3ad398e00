// Contact detection (paper 2.2): cell-space binning of block boundary edges, point contacts of every
// boundary gridpoint with every other block within the rounding length, contact lengths, history
// carry-over by key (corner gid, block B gid). Method and parameters: docs/theory-contacts.md.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

#include "contact/contact_geometry.hpp"

namespace archdem::contact {

namespace {

// Boundary edges of all blocks in a uniform grid of cells (CSR). Edge p is ring position p: from
// ring_gp[p] to the next gridpoint of the same ring.
struct EdgeGrid {
  double x0 = 0, y0 = 0, h = 1;
  Index nx = 1, ny = 1;
  std::vector<Index> start;  // size nx*ny+1
  std::vector<Index> edges;

  Index cx(double x) const { return std::clamp<Index>(static_cast<Index>(std::floor((x - x0) / h)), 0, nx - 1); }
  Index cy(double y) const { return std::clamp<Index>(static_cast<Index>(std::floor((y - y0) / h)), 0, ny - 1); }
};

struct Ring {
  std::vector<Index> owner;  // block of each ring position
  Index next(const Model& m, Index p) const {
    const Index b = owner[p];
    return p + 1 < m.blocks.ring_offset[b + 1] ? p + 1 : m.blocks.ring_offset[b];
  }
  Index prev(const Model& m, Index p) const {
    const Index b = owner[p];
    return p > m.blocks.ring_offset[b] ? p - 1 : m.blocks.ring_offset[b + 1] - 1;
  }
};

EdgeGrid build_grid(const Model& m, const Ring& ring, double h) {
  const auto& rg = m.blocks.ring_gp;
  EdgeGrid g;
  double xmin = std::numeric_limits<double>::infinity(), ymin = xmin, xmax = -xmin, ymax = -xmin;
  for (Index gp : rg) {
    xmin = std::min(xmin, m.gp.x[gp]);
    xmax = std::max(xmax, m.gp.x[gp]);
    ymin = std::min(ymin, m.gp.y[gp]);
    ymax = std::max(ymax, m.gp.y[gp]);
  }
  if (rg.empty()) xmin = xmax = ymin = ymax = 0;
  // Never more cells than about 4 per edge: a tiny cell size on a large model would only waste memory.
  const double cap = 4.0 * static_cast<double>(rg.size()) + 16.0;
  auto cells = [&](double hh) { return (std::floor((xmax - xmin) / hh) + 1) * (std::floor((ymax - ymin) / hh) + 1); };
  while (cells(h) > cap) h *= 2;
  g.h = h;
  g.x0 = xmin;
  g.y0 = ymin;
  g.nx = static_cast<Index>(std::floor((xmax - xmin) / h)) + 1;
  g.ny = static_cast<Index>(std::floor((ymax - ymin) / h)) + 1;
  g.start.assign(static_cast<std::size_t>(g.nx) * g.ny + 1, 0);
  auto for_cells = [&](Index p, auto&& f) {
    const Index a = rg[p], b = rg[ring.next(m, p)];
    const Index i0 = g.cx(std::min(m.gp.x[a], m.gp.x[b])), i1 = g.cx(std::max(m.gp.x[a], m.gp.x[b]));
    const Index j0 = g.cy(std::min(m.gp.y[a], m.gp.y[b])), j1 = g.cy(std::max(m.gp.y[a], m.gp.y[b]));
    for (Index j = j0; j <= j1; ++j)
      for (Index i = i0; i <= i1; ++i) f(static_cast<std::size_t>(j) * g.nx + i);
  };
  const Index ne = static_cast<Index>(rg.size());
  for (Index p = 0; p < ne; ++p) for_cells(p, [&](std::size_t c) { ++g.start[c + 1]; });
  for (std::size_t c = 0; c + 1 < g.start.size(); ++c) g.start[c + 1] += g.start[c];
  g.edges.resize(g.start.back());
  std::vector<Index> fill(g.start.begin(), g.start.end() - 1);
  for (Index p = 0; p < ne; ++p) for_cells(p, [&](std::size_t c) { g.edges[fill[c]++] = p; });
  return g;
}

// Edges (ring positions) with a cell within `radius` of (px, py), as (block, ring position), sorted
// and unique, excluding block `skip`.
void query(const Model& m, const EdgeGrid& g, const Ring& ring, double px, double py, double radius,
           Index skip, std::vector<std::pair<Index, Index>>& out) {
  out.clear();
  const Index i0 = g.cx(px - radius), i1 = g.cx(px + radius);
  const Index j0 = g.cy(py - radius), j1 = g.cy(py + radius);
  for (Index j = j0; j <= j1; ++j)
    for (Index i = i0; i <= i1; ++i) {
      const std::size_t c = static_cast<std::size_t>(j) * g.nx + i;
      for (Index q = g.start[c]; q < g.start[c + 1]; ++q) {
        const Index p = g.edges[q];
        if (ring.owner[p] != skip) out.emplace_back(ring.owner[p], p);
      }
    }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  (void)m;
}

// cos of the largest angle between an edge's outward normal and the reversed normal of the block it
// faces for the edge to count in the contact length (60 deg: beyond that it is a side, not a joint).
constexpr double kFacingCos = 0.5;

// How deep (times d) the other face of a closed joint may lie inside A and still cover A's edge in the
// contact length (section 3 of docs/theory-contacts.md): the query radius, beyond any overlap the
// rounded-corner geometry represents.
constexpr double kCoverOverlap = 3.0;

struct NewContact {
  GlobalId key_corner, key_block;
  Index corner, a, b, ka;  // ka: ring position of the corner
  Geometry g;
};

}  // namespace

DetectionReport detect_contacts_with_cell(Model& m, bool initial, double cell_size) {
  const Blocks& bl = m.blocks;
  const Index nb = static_cast<Index>(bl.size());
  const Index nr = static_cast<Index>(bl.ring_gp.size());
  const double d = m.rounding;
  if (!(d >= 0)) throw InputError("rounding length " + std::to_string(d) + " m must be >= 0");
  if (static_cast<Index>(bl.ring_offset.size()) != nb + 1)
    throw InputError("blocks: ring_offset has " + std::to_string(bl.ring_offset.size()) + " entries, expected " +
                     std::to_string(nb + 1));
  for (Index b = 0; b < nb; ++b)
    if (bl.ring_size(b) < 3)
      throw InputError("block " + std::to_string(bl.gid[b]) + " has a boundary ring of " +
                       std::to_string(bl.ring_size(b)) + " gridpoints (needs >= 3)");

  // Ring bookkeeping: owner block of each ring position, inverse map gridpoint -> ring position.
  Ring ring;
  ring.owner.resize(nr);
  for (Index b = 0; b < nb; ++b)
    for (Index p = bl.ring_offset[b]; p < bl.ring_offset[b + 1]; ++p) ring.owner[p] = b;
  m.blocks.ring_pos.assign(m.gp.size(), -1);
  for (Index p = 0; p < nr; ++p) m.blocks.ring_pos[bl.ring_gp[p]] = p;

  double mean_edge = 0;
  for (Index p = 0; p < nr; ++p) {
    const Index a = bl.ring_gp[p], b = bl.ring_gp[ring.next(m, p)];
    mean_edge += std::hypot(m.gp.x[b] - m.gp.x[a], m.gp.y[b] - m.gp.y[a]);
  }
  mean_edge = nr > 0 ? mean_edge / nr : 1.0;
  // Absolute round-off allowance on distances (well below any physical gap).
  // From the rounding length only, never from the model's own edges: a rank's local model has other
  // edges than the whole model, and a tolerance that differed between them would make contact decisions
  // near a threshold depend on the partition.
  const double tol = d > 0 ? 1e-7 * d : 1e-12;
  // A rounded corner is measured from its arc, which lies within d' <= d of the corner point, so a
  // feature within d of it (a contact) lies within 2d of the corner; the edges of such features lie
  // within d' <= d more, hence the query radius 3d.
  const double query_radius = 3.0 * d + 2.0 * tol;
  const double h = cell_size > 0 ? cell_size : std::max(6.0 * d, mean_edge);
  const EdgeGrid grid = build_grid(m, ring, h > 0 ? h : 1.0);

  // A corner in contact reaches as deep as its deepest contact: a closed joint under load overlaps by
  // its kn-overlap, which at soft cell joints under the platen exceeds 2 d (3.5 d on model 3 at 75 cm).
  // Beyond about 2 d the 3 d radius no longer reached B's edge, so the corner lost its contact, or its
  // facing edge changed to a farther one, and the joint's stiffness and spring energy with it (-300 J/m
  // on model 3 at 75 cm, session 17). Each corner's radius grows by its deepest old overlap beyond d; a
  // matched twin (absorbed into its keeper, section 2b) shares the keeper's overlap. It is history,
  // carried like the forces, so the same on every rank; within d it is the 3 d of before, bit for bit.
  std::vector<double> deeper(nr, 0.0);
  {
    const Contacts& oc = m.contacts;
    std::vector<std::pair<GlobalId, Index>> by_gid;  // twin corners are named by gid
    bool any_twin = false;
    for (std::size_t o = 0; o < oc.size(); ++o) any_twin = any_twin || oc.twin[o] >= 0;
    if (any_twin) {
      by_gid.reserve(m.gp.size());
      for (std::size_t g = 0; g < m.gp.size(); ++g) by_gid.emplace_back(m.gp.gid[g], static_cast<Index>(g));
      std::sort(by_gid.begin(), by_gid.end());
    }
    auto raise = [&](Index gp, double extra) {
      const Index p = m.blocks.ring_pos[gp];
      if (p >= 0) deeper[p] = std::max(deeper[p], extra);
    };
    for (std::size_t o = 0; o < oc.size(); ++o) {
      const double extra = -oc.gap[o] - d;
      if (!(extra > 0)) continue;
      raise(oc.corner[o], extra);
      if (oc.twin[o] >= 0) {
        auto it = std::lower_bound(by_gid.begin(), by_gid.end(), std::make_pair(oc.twin[o], Index{-1}));
        if (it != by_gid.end() && it->first == oc.twin[o]) raise(it->second, extra);
      }
    }
  }

  // 1. Candidate contacts: each corner against each other block near it.
  std::vector<NewContact> found;
  std::vector<std::pair<Index, Index>> cand;
  std::vector<Index> edges;  // local ring indices of one candidate block's edges near the corner
  for (Index p = 0; p < nr; ++p) {
    const Index a = ring.owner[p];
    const Index corner = bl.ring_gp[p];
    const double px = m.gp.x[corner], py = m.gp.y[corner];
    const double extra = deeper[p];
    query(m, grid, ring, px, py, extra > 0 ? query_radius + extra : query_radius, a, cand);
    for (std::size_t i = 0; i < cand.size();) {
      const Index b = cand[i].first;
      edges.clear();
      for (; i < cand.size() && cand[i].first == b; ++i) edges.push_back(cand[i].second - bl.ring_offset[b]);
      Geometry g;
      if (!corner_geometry_among(m, a, p - bl.ring_offset[a], b, edges, d, extra, g)) continue;
      if (g.gap > d + tol) continue;
      found.push_back({m.gp.gid[corner], bl.gid[b], corner, a, b, p, g});
    }
  }
  std::sort(found.begin(), found.end(), [](const NewContact& x, const NewContact& y) {
    return std::tie(x.key_corner, x.key_block) < std::tie(y.key_corner, y.key_block);
  });

  auto find_new = [&](GlobalId corner, GlobalId block) -> std::ptrdiff_t {
    NewContact probe{corner, block, 0, 0, 0, 0, {}};
    auto it = std::lower_bound(found.begin(), found.end(), probe, [](const NewContact& x, const NewContact& y) {
      return std::tie(x.key_corner, x.key_block) < std::tie(y.key_corner, y.key_block);
    });
    return (it != found.end() && it->key_corner == corner && it->key_block == block) ? it - found.begin() : -1;
  };

  // 2. Contact lengths (docs/theory-contacts.md section 3). A corner P of A carries, of each of its two
  // edges, the half next to it: the part of that half-edge that lies over B ("in contact": over an edge
  // of B that looks back at it, with B's face between kCoverOverlap d inside A and d outside), less half
  // of the part that B's corners carry too (the projection of their own in-contact half-edges), so that
  // the two sides of a joint add up to its length once. Every measure is that of intervals whose ends
  // move continuously with the gridpoints: a re-detection changes a length by little when the geometry
  // changed by little, and a closed joint swinging across a threshold does not switch its stiffness
  // (sessions 14-15: each binary test - a band edge, a neighbour's contact, a midpoint within d - was a
  // place where a vibrating joint's length doubled and halved and pumped energy into it).
  using Interval = std::pair<double, double>;
  // Inside A the band reaches kCoverOverlap d, or, at a deep joint (above), d beyond the overlap of the
  // half-edge's ends against B: its corner's and its neighbour's (B's face over the half-edge lies
  // between the two; at the end of a joint the corner itself may be nearer B's side than B's face).
  const double band_out = d + tol;
  std::vector<double> band_depth(2 * found.size(), kCoverOverlap * d);
  for (std::size_t i = 0; i < found.size(); ++i) {
    const NewContact& f = found[i];
    for (int side = 0; side < 2; ++side) {
      double deepest = -f.g.gap;
      const Index nbr = bl.ring_gp[side == 0 ? ring.prev(m, f.ka) : ring.next(m, f.ka)];
      if (const std::ptrdiff_t j = find_new(m.gp.gid[nbr], f.key_block); j >= 0) deepest = std::max(deepest, -found[j].g.gap);
      if (deepest + d > kCoverOverlap * d) band_depth[2 * i + side] = deepest + d;
    }
  }
  // Frame of A's half-edge from corner g toward its neighbour gn: origin g, unit tangent, outward normal
  // (outward for a counter-clockwise ring: the edge in ring order turned -90 degrees).
  struct HalfEdge {
    double ox, oy, tx, ty, nx, ny, half;
    double wnx = 0, wny = 0;  // outward normal of A's other edge at the corner
    bool convex = false;
    double depth = 0;  // how deep inside A the band reaches
  };
  auto half_edge = [&](Index g, Index gn, bool g_first) {
    HalfEdge h{};
    h.ox = m.gp.x[g];
    h.oy = m.gp.y[g];
    const double ex = m.gp.x[gn] - h.ox, ey = m.gp.y[gn] - h.oy;
    const double len = std::hypot(ex, ey);
    h.half = 0.5 * len;
    if (!(len > 0)) return h;
    h.tx = ex / len;
    h.ty = ey / len;
    // Ring order runs g -> gn when g_first, else gn -> g; outward = ring direction turned -90 degrees.
    const double rx = g_first ? h.tx : -h.tx, ry = g_first ? h.ty : -h.ty;
    h.nx = ry;
    h.ny = -rx;
    return h;
  };
  // Part of the straight piece X0 -> X1 (world) that, seen from half-edge h, lies over [0, half] with
  // its offset from h's line within the band, appended to `out` as intervals of h's coordinate s. At a
  // convex corner the part inside A's line must also be inside A's other edge at the corner (wn: its
  // outward normal): beyond it, a face within the inner band is another joint's, outside A (at an acute
  // corner, or a junction whose next joint is within 3 d). That wedge is empty for a flat vertex, so the
  // measure stays continuous as a corner's turn passes zero.
  auto clip = [&](const HalfEdge& h, double x0, double y0, double x1, double y1, std::vector<Interval>& out) {
    double s0 = (x0 - h.ox) * h.tx + (y0 - h.oy) * h.ty, n0 = (x0 - h.ox) * h.nx + (y0 - h.oy) * h.ny;
    double s1 = (x1 - h.ox) * h.tx + (y1 - h.oy) * h.ty, n1 = (x1 - h.ox) * h.nx + (y1 - h.oy) * h.ny;
    double w0 = (x0 - h.ox) * h.wnx + (y0 - h.oy) * h.wny, w1 = (x1 - h.ox) * h.wnx + (y1 - h.oy) * h.wny;
    if (s1 < s0) {
      std::swap(s0, s1);
      std::swap(n0, n1);
      std::swap(w0, w1);
    }
    double lo = std::max(s0, 0.0), hi = std::min(s1, h.half);
    if (!(hi > lo)) return;
    // Where a quantity linear in s (v0 at s0, v1 at s1) is within [vlo, vhi]: an s range.
    auto range = [&](double v0, double v1, double vlo, double vhi) -> Interval {
      const double inf = std::numeric_limits<double>::infinity();
      if (v1 == v0) return (v0 >= vlo && v0 <= vhi) ? Interval{-inf, inf} : Interval{inf, -inf};
      const double slope = (v1 - v0) / (s1 - s0);
      double a = s0 + (vlo - v0) / slope, b = s0 + (vhi - v0) / slope;
      if (a > b) std::swap(a, b);
      return {a, b};
    };
    const Interval band = range(n0, n1, -h.depth - tol, band_out);
    lo = std::max(lo, band.first);
    hi = std::min(hi, band.second);
    if (!(hi > lo)) return;
    if (h.convex) {  // cut {n < 0 and w > 0}: inside A's line but outside its other edge
      const double inf = std::numeric_limits<double>::infinity();
      const Interval in = range(n0, n1, -inf, 0.0), beyond = range(w0, w1, 0.0, inf);
      const double c0 = std::max(in.first, beyond.first), c1 = std::min(in.second, beyond.second);
      if (c1 > lo && c0 < hi) {
        if (c0 > lo) out.push_back({lo, c0});
        if (c1 < hi) out.push_back({c1, hi});
        return;
      }
    }
    out.push_back({lo, hi});
  };
  auto merge = [](std::vector<Interval>& v) {  // sorted union, in place
    std::sort(v.begin(), v.end());
    std::size_t w = 0;
    for (const Interval& x : v) {
      if (!(x.second > x.first)) continue;
      if (w > 0 && x.first <= v[w - 1].second) v[w - 1].second = std::max(v[w - 1].second, x.second);
      else v[w++] = x;
    }
    v.resize(w);
  };

  // B's edges that look back at h (outward normals within 60 deg of opposite, kFacingCos) and may reach
  // its band, as ring positions of B. The 60 deg test keeps out the edges of a third block's joint at a
  // junction (at a Voronoi junction the neighbouring joints meet at 120 deg).
  std::vector<Index> facing_edges;
  auto looking_back = [&](const HalfEdge& h, Index a, Index b) {
    facing_edges.clear();
    const double cx = h.ox + 0.5 * h.half * h.tx, cy = h.oy + 0.5 * h.half * h.ty;
    const double beyond = h.depth > kCoverOverlap * d ? h.depth + d : (kCoverOverlap + 1.0) * d;
    query(m, grid, ring, cx, cy, 0.5 * h.half + beyond + 2.0 * tol, a, cand);
    for (const auto& [cb, cp] : cand) {
      if (cb != b) continue;
      const Index h0 = bl.ring_gp[cp], h1 = bl.ring_gp[ring.next(m, cp)];
      const double fx = m.gp.x[h1] - m.gp.x[h0], fy = m.gp.y[h1] - m.gp.y[h0];
      const double fl = std::hypot(fx, fy);
      if (!(fl > 0)) continue;
      // B's outward normal (fy, -fx) / fl against -n of h.
      if ((fy * h.nx - fx * h.ny) / fl <= -kFacingCos) facing_edges.push_back(cp);
    }
  };
  // Pass 1: the in-contact part of each candidate's two half-edges (side 0: toward the previous ring
  // gridpoint, side 1: toward the next), in the half-edge's own coordinate.
  std::vector<Index> piece_start(2 * found.size() + 1, 0);
  std::vector<Interval> pieces;
  // B's looking-back edges of each half-edge, kept for pass 2 (the same query there).
  std::vector<Index> facing_start(2 * found.size() + 1, 0), facing_all;
  std::vector<Interval> scratch;
  auto side_frame = [&](const NewContact& f, int side) {
    const Index gp = bl.ring_gp[ring.prev(m, f.ka)], gn = bl.ring_gp[ring.next(m, f.ka)];
    HalfEdge h = half_edge(f.corner, side == 0 ? gp : gn, side == 1);
    const HalfEdge o = half_edge(f.corner, side == 0 ? gn : gp, side == 0);
    h.wnx = o.nx;
    h.wny = o.ny;
    // Convex: the ring turns left at the corner (incoming prev -> corner, outgoing corner -> next).
    const double ax = m.gp.x[f.corner] - m.gp.x[gp], ay = m.gp.y[f.corner] - m.gp.y[gp];
    const double bx = m.gp.x[gn] - m.gp.x[f.corner], by = m.gp.y[gn] - m.gp.y[f.corner];
    h.convex = ax * by - ay * bx > 0;
    h.depth = band_depth[2 * static_cast<std::size_t>(&f - found.data()) + side];
    return h;
  };
  for (std::size_t i = 0; i < found.size(); ++i) {
    const auto& f = found[i];
    for (int side = 0; side < 2; ++side) {
      const HalfEdge h = side_frame(f, side);
      scratch.clear();
      if (h.half > 0) {
        looking_back(h, f.a, f.b);
        for (Index cp : facing_edges) {
          const Index h0 = bl.ring_gp[cp], h1 = bl.ring_gp[ring.next(m, cp)];
          clip(h, m.gp.x[h0], m.gp.y[h0], m.gp.x[h1], m.gp.y[h1], scratch);
        }
        merge(scratch);
        facing_all.insert(facing_all.end(), facing_edges.begin(), facing_edges.end());
      }
      pieces.insert(pieces.end(), scratch.begin(), scratch.end());
      piece_start[2 * i + side + 1] = static_cast<Index>(pieces.size());
      facing_start[2 * i + side + 1] = static_cast<Index>(facing_all.size());
    }
  }
  // Pass 2: lengths. Shared: the projection of the in-contact half-edges of B's corners that have a
  // contact with A (each B edge q looking back: its first gridpoint's side 1, its second's side 0), each
  // weighted by how closed that corner is: 1 up to a gap of d/2, 0 at d, where its contact is created
  // or deleted. Without the weight a contact created at gap d shared its half-edges at once and halved
  // the length of a closed corner facing them (a quarter edge in one detection). The gap is that of the
  // physical point: a flat vertex facing a rounded corner of a matched pair (a twin, section 2b) stays
  // apart by up to d' while its twin touches, so the pair's smaller gap counts.
  const double coincide = 1e-3 * d + tol;
  // The candidate (Q, A) of f's facing-edge end Q when Q had the reference position of f's corner P
  // (the other half of a matched pair of the mesh, section 2b); -1 when Q is elsewhere or has none.
  auto coincident_partner = [&](const NewContact& f, Index q) -> std::ptrdiff_t {
    if (std::hypot(m.gp.x0[q] - m.gp.x0[f.corner], m.gp.y0[q] - m.gp.y0[f.corner]) > coincide) return -1;
    return find_new(m.gp.gid[q], bl.gid[f.a]);
  };
  auto share_weight = [&](std::size_t j) {
    const NewContact& fj = found[j];
    double gap = fj.g.gap;
    for (Index q : {fj.g.e0, fj.g.e1}) {
      const std::ptrdiff_t k = coincident_partner(fj, q);
      if (k >= 0) gap = std::min(gap, found[k].g.gap);
    }
    return std::clamp((d - gap) / (0.5 * d), 0.0, 1.0);
  };
  std::vector<double> length(found.size(), 0.0);
  std::vector<char> lone(found.size(), 0);
  std::vector<Interval> cut;
  for (std::size_t i = 0; i < found.size(); ++i) {
    const auto& f = found[i];
    double l = 0, raw = 0, len_min = std::numeric_limits<double>::infinity();
    for (int side = 0; side < 2; ++side) {
      const HalfEdge h = side_frame(f, side);
      len_min = std::min(len_min, 2.0 * h.half);
      const auto p0 = pieces.begin() + piece_start[2 * i + side], p1 = pieces.begin() + piece_start[2 * i + side + 1];
      if (p0 == p1) continue;
      double own_len = 0;
      for (auto it = p0; it != p1; ++it) own_len += it->second - it->first;
      double both = 0;  // weighted measure of the own pieces that B's corners carry too
      for (Index k = facing_start[2 * i + side]; k < facing_start[2 * i + side + 1]; ++k) {
        const Index cp = facing_all[k];
        const Index qe[2] = {bl.ring_gp[cp], bl.ring_gp[ring.next(m, cp)]};
        for (int end = 0; end < 2; ++end) {
          const std::ptrdiff_t j = find_new(m.gp.gid[qe[end]], bl.gid[f.a]);
          if (j < 0) continue;
          const double w = share_weight(static_cast<std::size_t>(j));
          if (!(w > 0)) continue;
          // q is the next edge of its first gridpoint (side 1) and the previous of its second (side 0).
          const int sj = end == 0 ? 1 : 0;
          const HalfEdge hq = side_frame(found[j], sj);
          for (Index k = piece_start[2 * j + sj]; k < piece_start[2 * j + sj + 1]; ++k) {
            const auto [u0, u1] = pieces[k];
            cut.clear();
            clip(h, hq.ox + u0 * hq.tx, hq.oy + u0 * hq.ty, hq.ox + u1 * hq.tx, hq.oy + u1 * hq.ty, cut);
            for (const auto& [c0, c1] : cut)
              for (auto it = p0; it != p1; ++it) both += w * std::max(0.0, std::min(c1, it->second) - std::max(c0, it->first));
          }
        }
      }
      raw += own_len;
      l += own_len - 0.5 * both;
    }
    // A lone corner (little of its edges over B, e.g. a corner pressed onto a face or nearing one):
    // at least half its shorter adjacent edge, touching or not. Apart and unbonded it carries nothing
    // (no tension, gap_ref = 0); once it closes it must push at once: with length 0 it sank into B with
    // no force until the next detection, up to the remap distance (d/4 per block), then met the whole
    // overlap in one step (impulses of 0.5-0.9 MN/m at the ring-fill interface of the Voronoi cases;
    // docs/theory-contacts.md section 3). The top-up is continuous: it fades as the edges' in-contact
    // part grows to that length.
    const double lone_len = 0.5 * len_min;
    if (raw < lone_len) {
      l += lone_len - raw;
      lone[i] = 1;
    }
    length[i] = l;
  }

  // 3. History carry-over and the new contact list.
  const Contacts old = std::move(m.contacts);
  std::vector<std::size_t> old_order(old.size());
  std::iota(old_order.begin(), old_order.end(), std::size_t{0});
  auto old_key = [&](std::size_t i) { return std::make_pair(m.gp.gid[old.corner[i]], bl.gid[old.block_b[i]]); };
  std::sort(old_order.begin(), old_order.end(), [&](std::size_t x, std::size_t y) { return old_key(x) < old_key(y); });
  auto find_old = [&](GlobalId corner, GlobalId block) -> std::ptrdiff_t {
    const auto key = std::make_pair(corner, block);
    auto it = std::lower_bound(old_order.begin(), old_order.end(), key,
                               [&](std::size_t o, const std::pair<GlobalId, GlobalId>& k) { return old_key(o) < k; });
    return (it != old_order.end() && old_key(*it) == key) ? static_cast<std::ptrdiff_t>(*it) : -1;
  };

  // 2b. Twins: a corner P of A whose facing edge on B ends at a gridpoint Q of B that had the same
  // reference position as P (a matched pair of the mesh) gives two candidates, (P, B) and (Q, A), at
  // one physical point. They become one contact carrying both lengths, so that the end of an interface,
  // where one of the two faces a rounded corner and stays apart, is not lost. The choice uses only the
  // reference and current geometry (the same on every rank, docs/parallel.md) and, for a pair that has
  // split, the previous contact list (history, carried like the forces), and neither decision
  // follows a quantity that swings with vibration (session 14, docs/theory-contacts.md section 3):
  // each change of the choice changes the force at once, and when the choice followed the deeper gap
  // and the distance |P - Q| the changes created energy on balance, a pump that kept elastic Voronoi
  // fills vibrating under the platen.
  // - The pair stays one contact while P and Q have not slid apart along the joint by more than d: the
  //   separation along their shared edge. (|P - Q| also counts the overlap, which at soft joints under
  //   load reaches d; the contact normals are no guide, a corner-corner normal turns with the overlap.)
  // - The keeper is the one rounded at rest if only one is (a flat or reflex vertex facing a rounded
  //   corner stays apart, the end of an interface), otherwise the smaller corner gid (two rounded
  //   corners, each measured from its arc, both have gap 0 at rest). If the keeper's candidate is not
  //   found, the other takes over its twin's history.

  // Whether the vertex at ring position p is rounded in the reference geometry (the rule of
  // contact_geometry.cpp, kFlatTurn): a property of the mesh, the same on every rank and at every step.
  auto rounded_at_rest = [&](Index p) {
    const Index g0 = bl.ring_gp[ring.prev(m, p)], g = bl.ring_gp[p], g1 = bl.ring_gp[ring.next(m, p)];
    const double ax = m.gp.x0[g] - m.gp.x0[g0], ay = m.gp.y0[g] - m.gp.y0[g0];
    const double bx = m.gp.x0[g1] - m.gp.x0[g], by = m.gp.y0[g1] - m.gp.y0[g];
    return std::atan2(ax * by - ay * bx, ax * bx + ay * by) > contact::kFlatTurn;
  };
  std::vector<GlobalId> twin_of(found.size(), -1);
  std::vector<char> absorbed(found.size(), 0);
  for (std::size_t i = 0; i < found.size(); ++i) {
    if (absorbed[i] || twin_of[i] >= 0) continue;
    const auto& f = found[i];
    for (Index q : {f.g.e0, f.g.e1}) {
      const std::ptrdiff_t j = coincident_partner(f, q);
      if (j < 0 || absorbed[j] || twin_of[j] >= 0) continue;
      // ... and still together: blocks that slid apart along the joint by more than d no longer share
      // the point. Along the joint: the edge of A from P to its neighbour that was matched with Q's
      // neighbour on B (the shared edge of the mesh); without one, the full distance.
      const double sx = m.gp.x[q] - m.gp.x[f.corner], sy = m.gp.y[q] - m.gp.y[f.corner];
      double slid = std::hypot(sx, sy);
      const Index kq = bl.ring_pos[q];
      const Index ep[2][2] = {{bl.ring_gp[ring.next(m, f.ka)], bl.ring_gp[ring.prev(m, kq)]},
                              {bl.ring_gp[ring.prev(m, f.ka)], bl.ring_gp[ring.next(m, kq)]}};
      for (const auto& [pa, qb] : ep) {
        if (std::hypot(m.gp.x0[pa] - m.gp.x0[qb], m.gp.y0[pa] - m.gp.y0[qb]) > coincide) continue;
        const double tx = m.gp.x[pa] - m.gp.x[f.corner], ty = m.gp.y[pa] - m.gp.y[f.corner];
        const double tl = std::hypot(tx, ty);
        if (tl > 0) slid = std::abs(sx * tx + sy * ty) / tl;
        break;
      }
      if (slid > d) continue;
      // ... and not split at the last detection: a pair that slid apart by d stays two contacts until
      // one of them goes (the joint opens). Under the platen a pair crept to a slide of about d and was
      // merged and split at alternate re-detections; its two corners overlap differently (0.75 and 2.65
      // mm on model 3 at 20 cm), so every move of the second tributary length from the one to the other
      // changed the spring energy, and the alternation pumped energy into the joint (session 16).
      const bool old_i = find_old(f.key_corner, f.key_block) >= 0;
      const bool old_j = find_old(found[j].key_corner, found[j].key_block) >= 0;
      if (!initial && old_i && old_j) continue;
      // A corner rounded at rest touches the other's flat part; the other, a flat or reflex vertex
      // measured as a point, lies d' tan(theta/4) off the rounded corner's arc and would never close.
      const bool ri = rounded_at_rest(f.ka), rj = rounded_at_rest(found[j].ka);
      const bool keep_i = ri != rj ? ri : f.key_corner < found[j].key_corner;
      const std::size_t keep = keep_i ? i : static_cast<std::size_t>(j), drop = keep_i ? static_cast<std::size_t>(j) : i;
      // ... and not a takeover across a gap: a keeper without a contact of its own at the last detection
      // takes over its twin's history (below), forces included, which is continuous only while the two
      // stand at one point. Where their gaps differ by more than d they do not (a junction: the twin
      // 1.3 d inside A, the keeper 0.9 d off B), and the taken-over force met the keeper's open gap:
      // released at once, the twin's spring energy and more lost (the trapezoid over the jump). At the
      // keeper's gap swinging about d that repeated at every re-detection: -455 J/m on model 3 at 50 cm,
      // seed 2 (session 18, docs/validation-history.md 4.0o). The two stay separate contacts, each with its own
      // history, as a split pair does.
      const bool old_keep = keep_i ? old_i : old_j, old_drop = keep_i ? old_j : old_i;
      if (!initial && !old_keep && old_drop && std::abs(f.g.gap - found[j].g.gap) > d) continue;
      absorbed[drop] = 1;
      length[keep] += length[drop];
      twin_of[keep] = found[drop].key_corner;
      break;
    }
  }
  {  // drop the absorbed candidates (order is kept)
    std::size_t w = 0;
    for (std::size_t i = 0; i < found.size(); ++i)
      if (!absorbed[i]) {
        found[w] = found[i];
        length[w] = length[i];
        lone[w] = lone[i];
        twin_of[w] = twin_of[i];
        ++w;
      }
    found.resize(w);
    length.resize(w);
    lone.resize(w);
    twin_of.resize(w);
  }

  // Keys (corner gid, block gid) of the corners dropped into a twin at the last detection: corner Q of
  // block B that was absorbed by the keeper (P, B) of block A is the candidate (Q, A).
  std::vector<std::pair<GlobalId, GlobalId>> old_twins;
  for (std::size_t o = 0; o < old.size(); ++o)
    if (old.twin[o] >= 0) old_twins.emplace_back(old.twin[o], bl.gid[old.block_a[o]]);
  std::sort(old_twins.begin(), old_twins.end());
  auto split_twin = [&](GlobalId corner, GlobalId block) {
    return std::binary_search(old_twins.begin(), old_twins.end(), std::make_pair(corner, block));
  };
  const double birth_tol = 1e-3 * m.rounding;

  DetectionReport rep;
  Contacts& c = m.contacts;
  c = Contacts{};
  c.resize(found.size());
  for (std::size_t i = 0; i < found.size(); ++i) {
    const auto& f = found[i];
    const BlockKind ka = bl.kind[f.a], kb = bl.kind[f.b];
    const Index joint = m.interface_joint[static_cast<int>(interface_kind(ka, kb))];
    if (joint < 0 || joint >= static_cast<Index>(m.joint_materials.size()))
      throw InputError("no joint material for the interface between block " + std::to_string(bl.gid[f.a]) +
                       " (kind " + std::to_string(static_cast<int>(ka)) + ") and block " +
                       std::to_string(bl.gid[f.b]) + " (kind " + std::to_string(static_cast<int>(kb)) +
                       "), interface kind " + std::to_string(static_cast<int>(interface_kind(ka, kb))));
    c.corner[i] = f.corner;
    c.block_a[i] = f.a;
    c.block_b[i] = f.b;
    c.e0[i] = f.g.e0;
    c.e1[i] = f.g.e1;
    c.type[i] = f.g.type;
    c.xi[i] = f.g.xi;
    c.nx[i] = f.g.nx;
    c.ny[i] = f.g.ny;
    c.gap[i] = f.g.gap;
    c.length[i] = c.length_target[i] = length[i];
    c.joint[i] = joint;
    c.twin[i] = twin_of[i];
    (f.g.type == ContactType::CornerCorner ? rep.corner_corner : rep.corner_edge)++;
    std::ptrdiff_t found_old = find_old(f.key_corner, f.key_block);
    double shear_sign = 1.0;
    if (found_old < 0 && twin_of[i] >= 0) {  // the keeper changed: take over the twin's history; its
      found_old = find_old(twin_of[i], bl.gid[f.a]);  // normal points the other way, so its shear too
      shear_sign = -1.0;
    }
    if (found_old >= 0) {
      const std::size_t o = static_cast<std::size_t>(found_old);
      c.gap_ref[i] = old.gap_ref[o];
      c.fn[i] = old.fn[o];
      c.fs[i] = shear_sign * old.fs[o];
      c.us[i] = shear_sign * old.us[o];
      c.state[i] = old.state[o];
      c.failed[i] = old.failed[o];
      c.dilation[i] = o < old.dilation.size() ? old.dilation[o] : 0.0;
      // The length the force uses moves to the new tributary length gradually (contact_forces): a
      // ring-joint end whose share doubled at a re-detection doubled its force in one step and rang.
      c.length[i] = old.length[o];
      // A contact born overlapping (below) keeps its birth overlap force-free until it lets go: while it
      // is open its reference closes up to the gap (never past 0), with no force before or after, so a
      // later closing pushes from contact again.
      if (c.failed[i] && (c.state[i] & kContactOpen) && c.gap_ref[i] < 0.0 && f.g.gap > c.gap_ref[i])
        c.gap_ref[i] = std::min(0.0, f.g.gap);
      ++rep.kept;
    } else {
      // New. In the initial geometry, points that touch (gap within 1e-3 d: matched or collinear
      // boundaries) are bonded and stress-free (gap_ref = gap). Points that are only near (inside the
      // rounding distance but apart, e.g. a gridpoint facing a rounded corner) are not bonded and carry
      // force only once they close: giving them gap_ref = gap would let a separated point push, which
      // locks sliding blocks. A touching formed later has no bond either.
      const bool bonded = initial && f.g.gap <= birth_tol;
      c.gap_ref[i] = bonded ? f.g.gap : 0.0;
      c.failed[i] = bonded ? 0 : 1;
      if (!initial && f.g.gap < -birth_tol) {
        // Born overlapping: a corner that was already inside B when its contact appeared (the remap
        // trigger keeps a corner that approaches B from closing past d unseen, so this is a corner
        // whose nearest feature of B changed, or the second corner of a twin pair that slid apart).
        // With gap_ref = 0 it would push with kn (overlap) L at once, spring energy from nothing: 1.5 kJ/m
        // in one contact of model 2 at 20 cm (session 15). A twin's second corner was carried by the
        // keeper's length, which now moves off gradually: its own length moves on gradually as well.
        // Any other starts force-free at its birth overlap (gap_ref = gap), as UDEC's incremental normal
        // force starts from zero, and resists only further closing.
        if (split_twin(f.key_corner, f.key_block)) {
          c.length[i] = 0.0;
        } else {
          c.gap_ref[i] = f.g.gap;
          ++rep.born_overlapping;
        }
      }
      ++rep.created;
    }
    // Geometry, not history: a kept contact's lone bit is that of this detection.
    c.state[i] = static_cast<std::uint8_t>(lone[i] ? (c.state[i] | kContactLone) : (c.state[i] & ~kContactLone));
  }
  rep.contacts = static_cast<Index>(found.size());
  rep.deleted = static_cast<Index>(old.size()) - rep.kept;
  return rep;
}

}  // namespace archdem::contact

namespace archdem {

DetectionReport detect_contacts(Model& m, bool initial) { return contact::detect_contacts_with_cell(m, initial, 0.0); }

}  // namespace archdem
