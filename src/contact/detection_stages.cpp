// The stages of contact detection (detection_stages.hpp): ring index, edge grid, query-radius
// deepening, candidate search, contact lengths, twin merging and the new contact list with the
// history carried over. Method and parameters: docs/theory-contacts.md.
#include "contact/detection_stages.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>

namespace archdem::contact {

// --- rings and the edge grid ---

Ring index_rings(Model& m) {
  const Blocks& bl = m.blocks;
  const Index nb = static_cast<Index>(bl.size());
  const Index nr = static_cast<Index>(bl.ring_gp.size());
  Ring ring;
  ring.owner.resize(nr);
  for (Index b = 0; b < nb; ++b)
    for (Index p = bl.ring_offset[b]; p < bl.ring_offset[b + 1]; ++p) ring.owner[p] = b;
  m.blocks.ring_pos.assign(m.gp.size(), -1);
  for (Index p = 0; p < nr; ++p) m.blocks.ring_pos[bl.ring_gp[p]] = p;
  return ring;
}

double default_cell_size(const Model& m, const Ring& ring) {
  const Blocks& bl = m.blocks;
  const Index nr = static_cast<Index>(bl.ring_gp.size());
  double mean_edge = 0;
  for (Index p = 0; p < nr; ++p) {
    const Index a = bl.ring_gp[p], b = bl.ring_gp[ring.next(m, p)];
    mean_edge += std::hypot(m.gp.x[b] - m.gp.x[a], m.gp.y[b] - m.gp.y[a]);
  }
  mean_edge = nr > 0 ? mean_edge / nr : 1.0;
  return std::max(6.0 * m.rounding, mean_edge);
}

namespace {

// Cells i0..i1 x j0..j1 that the bounding box of edge p touches.
struct CellRange {
  Index i0, i1, j0, j1;
};

CellRange edge_cells(const Model& m, const Ring& ring, const EdgeGrid& g, Index p) {
  const auto& rg = m.blocks.ring_gp;
  const Index a = rg[p], b = rg[ring.next(m, p)];
  return {g.cx(std::min(m.gp.x[a], m.gp.x[b])), g.cx(std::max(m.gp.x[a], m.gp.x[b])),
          g.cy(std::min(m.gp.y[a], m.gp.y[b])), g.cy(std::max(m.gp.y[a], m.gp.y[b]))};
}

// The grid's frame: the bounding box of all boundary gridpoints, cells of size h doubled until there
// are at most about 4 per edge (a tiny cell size on a large model would only waste memory).
EdgeGrid grid_frame(const Model& m, double h) {
  const auto& rg = m.blocks.ring_gp;
  double xmin = std::numeric_limits<double>::infinity(), ymin = xmin, xmax = -xmin, ymax = -xmin;
  for (Index gp : rg) {
    xmin = std::min(xmin, m.gp.x[gp]);
    xmax = std::max(xmax, m.gp.x[gp]);
    ymin = std::min(ymin, m.gp.y[gp]);
    ymax = std::max(ymax, m.gp.y[gp]);
  }
  if (rg.empty()) xmin = xmax = ymin = ymax = 0;
  const double cap = 4.0 * static_cast<double>(rg.size()) + 16.0;
  while ((std::floor((xmax - xmin) / h) + 1) * (std::floor((ymax - ymin) / h) + 1) > cap) h *= 2;
  EdgeGrid g;
  g.h = h;
  g.x0 = xmin;
  g.y0 = ymin;
  g.nx = static_cast<Index>(std::floor((xmax - xmin) / h)) + 1;
  g.ny = static_cast<Index>(std::floor((ymax - ymin) / h)) + 1;
  return g;
}

}  // namespace

EdgeGrid build_edge_grid(const Model& m, const Ring& ring, double h) {
  EdgeGrid g = grid_frame(m, h);
  g.start.assign(static_cast<std::size_t>(g.nx) * g.ny + 1, 0);
  const Index ne = static_cast<Index>(m.blocks.ring_gp.size());
  for (Index p = 0; p < ne; ++p) {
    const CellRange r = edge_cells(m, ring, g, p);
    for (Index j = r.j0; j <= r.j1; ++j)
      for (Index i = r.i0; i <= r.i1; ++i) ++g.start[static_cast<std::size_t>(j) * g.nx + i + 1];
  }
  for (std::size_t c = 0; c + 1 < g.start.size(); ++c) g.start[c + 1] += g.start[c];
  g.edges.resize(g.start.back());
  std::vector<Index> fill(g.start.begin(), g.start.end() - 1);
  for (Index p = 0; p < ne; ++p) {
    const CellRange r = edge_cells(m, ring, g, p);
    for (Index j = r.j0; j <= r.j1; ++j)
      for (Index i = r.i0; i <= r.i1; ++i) g.edges[fill[static_cast<std::size_t>(j) * g.nx + i]++] = p;
  }
  return g;
}

void query_edges(const EdgeGrid& g, const Ring& ring, double px, double py, double radius, Index skip,
                 std::vector<std::pair<Index, Index>>& out) {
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
}

// --- scales ---

DetectionScales detection_scales(double d) {
  DetectionScales s;
  s.d = d;
  s.tol = d > 0 ? 1e-7 * d : 1e-12;
  // A rounded corner is measured from its arc, which lies within d' <= d of the corner point, so a
  // feature within d of it (a contact) lies within 2d of the corner; the edges of such features lie
  // within d' <= d more, hence the query radius 3d.
  s.query_radius = 3.0 * d + 2.0 * s.tol;
  s.coincide = 1e-3 * d + s.tol;
  return s;
}

// --- stage: query-radius deepening ---

// A corner in contact reaches as deep as its deepest contact: a closed joint under load overlaps by
// its kn-overlap, which at soft cell joints under the platen exceeds 2 d (3.5 d on model 3 at 75 cm).
// Beyond about 2 d a 3 d radius no longer reaches B's edge, so the corner would lose its contact, or
// its facing edge would change to a farther one, and the joint's stiffness and spring energy with it
// (-300 J/m on model 3 at 75 cm). A matched twin (absorbed into its keeper) shares the keeper's
// overlap.
std::vector<double> query_deepening(const Model& m, const Contacts& oc) {
  const double d = m.rounding;
  std::vector<double> deeper(m.blocks.ring_gp.size(), 0.0);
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
  return deeper;
}

Reach corner_reach(const DetectionScales& s, double extra) {
  const double d = s.d;
  Reach r;
  r.grid_radius = extra > 0 ? s.query_radius + extra : s.query_radius;
  r.dist2 = extra > 0 ? (3.0 * d + extra) * (3.0 * d + extra) * (1.0 + 1e-9) : 9.0 * d * d * (1.0 + 1e-9);
  return r;
}

// --- stage: candidate search ---

void edges_within_reach(const Model& m, const EdgeGrid& grid, const Ring& ring, double px, double py, Index a,
                        const Reach& reach, std::vector<std::pair<Index, Index>>& scratch,
                        std::vector<std::pair<Index, Index>>& out) {
  out.clear();
  query_edges(grid, ring, px, py, reach.grid_radius, a, scratch);
  const Index* rg = m.blocks.ring_gp.data();
  // Exact distance to the straight edge: the set does not depend on how the candidates were binned,
  // so neither does the result; every feature that can be in contact with the corner's arc (within
  // d' <= d of P) lies on these edges.
  for (const auto& [b, p] : scratch) {
    const Index g0 = rg[p], g1 = rg[ring.next(m, p)];
    const double ex = m.gp.x[g1] - m.gp.x[g0], ey = m.gp.y[g1] - m.gp.y[g0];
    const double wx = px - m.gp.x[g0], wy = py - m.gp.y[g0];
    const double l2 = ex * ex + ey * ey;
    const double t = l2 > 0 ? std::clamp((wx * ex + wy * ey) / l2, 0.0, 1.0) : 0.0;
    const double dx = wx - t * ex, dy = wy - t * ey;
    if (dx * dx + dy * dy <= reach.dist2) out.emplace_back(b, p - m.blocks.ring_offset[b]);
  }
}

std::vector<Candidate> find_candidates(const Model& m, const Ring& ring, const EdgeGrid& grid,
                                       const std::vector<double>& deeper, const DetectionScales& s) {
  const Blocks& bl = m.blocks;
  const Index nr = static_cast<Index>(bl.ring_gp.size());
  std::vector<Candidate> found;
  std::vector<std::pair<Index, Index>> scratch, near;
  std::vector<Index> edges;  // local ring indices of one block's edges within reach
  for (Index p = 0; p < nr; ++p) {
    const Index a = ring.owner[p];
    const Index corner = bl.ring_gp[p];
    edges_within_reach(m, grid, ring, m.gp.x[corner], m.gp.y[corner], a, corner_reach(s, deeper[p]), scratch, near);
    for (std::size_t i = 0; i < near.size();) {
      const Index b = near[i].first;
      edges.clear();
      for (; i < near.size() && near[i].first == b; ++i) edges.push_back(near[i].second);
      Geometry g;
      if (!corner_geometry_among(m, a, p - bl.ring_offset[a], b, edges, s.d, g)) continue;
      if (g.gap > s.d + s.tol) continue;
      found.push_back({m.gp.gid[corner], bl.gid[b], corner, a, b, p, g});
    }
  }
  std::sort(found.begin(), found.end(), [](const Candidate& x, const Candidate& y) {
    return std::tie(x.key_corner, x.key_block) < std::tie(y.key_corner, y.key_block);
  });
  return found;
}

std::ptrdiff_t find_candidate(const std::vector<Candidate>& found, GlobalId corner, GlobalId block) {
  Candidate probe{corner, block, 0, 0, 0, 0, {}};
  auto it = std::lower_bound(found.begin(), found.end(), probe, [](const Candidate& x, const Candidate& y) {
    return std::tie(x.key_corner, x.key_block) < std::tie(y.key_corner, y.key_block);
  });
  return (it != found.end() && it->key_corner == corner && it->key_block == block) ? it - found.begin() : -1;
}

std::ptrdiff_t coincident_partner(const Model& m, const std::vector<Candidate>& found, const Candidate& f, Index q,
                                  const DetectionScales& s) {
  if (std::hypot(m.gp.x0[q] - m.gp.x0[f.corner], m.gp.y0[q] - m.gp.y0[f.corner]) > s.coincide) return -1;
  return find_candidate(found, m.gp.gid[q], m.blocks.gid[f.a]);
}

// --- the previous contact list ---

std::ptrdiff_t OldContacts::find(GlobalId corner, GlobalId block) const {
  const auto k = std::make_pair(corner, block);
  auto it = std::lower_bound(order.begin(), order.end(), k,
                             [&](std::size_t o, const std::pair<GlobalId, GlobalId>& x) { return key[o] < x; });
  return (it != order.end() && key[*it] == k) ? static_cast<std::ptrdiff_t>(*it) : -1;
}

bool OldContacts::was_absorbed_twin(GlobalId corner, GlobalId block) const {
  return std::binary_search(absorbed_twins.begin(), absorbed_twins.end(), std::make_pair(corner, block));
}

OldContacts index_old_contacts(const Model& m, const Contacts& old) {
  const Blocks& bl = m.blocks;
  OldContacts o;
  o.list = &old;
  o.key.resize(old.size());
  for (std::size_t i = 0; i < old.size(); ++i) o.key[i] = std::make_pair(m.gp.gid[old.corner[i]], bl.gid[old.block_b[i]]);
  o.order.resize(old.size());
  std::iota(o.order.begin(), o.order.end(), std::size_t{0});
  std::sort(o.order.begin(), o.order.end(), [&](std::size_t x, std::size_t y) { return o.key[x] < o.key[y]; });
  // Corner Q of block B that was absorbed by the keeper (P, B) of block A is the candidate (Q, A).
  for (std::size_t i = 0; i < old.size(); ++i)
    if (old.twin[i] >= 0) o.absorbed_twins.emplace_back(old.twin[i], bl.gid[old.block_a[i]]);
  std::sort(o.absorbed_twins.begin(), o.absorbed_twins.end());
  return o;
}

}  // namespace archdem::contact
