// Rounded-corner geometry (Itasca-style rounding, paper 2.2 and Fig 3d-e): distance of a corner to
// the rounded boundary of another block, normal, facing edge, contact type. No allocation.
#include <algorithm>
#include <cmath>

#include "contact/contact_geometry.hpp"

namespace archdem::contact {

namespace {

inline Index ring_at(const Model& m, Index b, Index k) {
  const Index n = m.blocks.ring_size(b);
  k %= n;
  if (k < 0) k += n;
  return m.blocks.ring_gp[m.blocks.ring_offset[b] + k];
}

// Relative tolerance of the Voronoi-region tests: points on a region border (tangent points, the
// perpendicular through a flat vertex) belong to both neighbours, so round-off cannot leave a gap.
constexpr double kRegionTol = 1e-12;

int kind_rank(Feature f) {
  // On exact ties prefer the flat part of an edge (its normal is the edge normal), then an arc.
  switch (f) {
    case Feature::Segment: return 0;
    case Feature::Arc: return 1;
    case Feature::Vertex: return 2;
    default: return 3;
  }
}

bool better(const Closest& a, const Closest& b) {
  if (a.dist != b.dist) return a.dist < b.dist;
  if (kind_rank(a.kind) != kind_rank(b.kind)) return kind_rank(a.kind) < kind_rank(b.kind);
  return a.k < b.k;
}

void offer(Closest& best, const Closest& cand, double max_dist) {
  if (cand.dist <= max_dist && better(cand, best)) best = cand;
}

void consider_vertex(const Model& m, Index b, Index k, double px, double py, double d, double max_dist,
                     Closest& best) {
  const Vertex v = vertex_rounding(m, b, k, d);
  const Index n = m.blocks.ring_size(b);
  Closest c;
  c.k = ((k % n) + n) % n;
  if (v.rounded) {
    // Arc: region is the sector between the two edge normals as seen from the centre.
    const double wx = px - v.cx, wy = py - v.cy;
    const double scale = std::max(v.r, v.dt) + std::abs(wx) + std::abs(wy);
    const double tol = kRegionTol * scale;
    const double c0 = v.n0x * wy - v.n0y * wx;   // n0 x w
    const double c1 = wx * v.n1y - wy * v.n1x;   // w x n1
    if (c0 < -tol || c1 < -tol) return;
    const double rho = std::hypot(wx, wy);
    c.kind = Feature::Arc;
    c.gap = rho - v.r;
    c.dist = std::abs(c.gap);
    if (rho > 1e-14 * scale) {
      c.nx = wx / rho;
      c.ny = wy / rho;
    } else {
      c.nx = v.nx;
      c.ny = v.ny;
    }
    c.cx = v.cx;
    c.cy = v.cy;
    c.r = v.r;
  } else {
    // Flat or reflex vertex (or unrounded convex one): the point itself, vertex normal.
    c.kind = Feature::Vertex;
    c.dist = std::hypot(px - v.x, py - v.y);
    c.gap = (px - v.x) * v.nx + (py - v.y) * v.ny;
    c.nx = v.nx;
    c.ny = v.ny;
    c.cx = v.x;
    c.cy = v.y;
  }
  offer(best, c, max_dist);
}

}  // namespace

Vertex vertex_rounding(const Model& m, Index b, Index k, double d) {
  const auto& X = m.gp.x;
  const auto& Y = m.gp.y;
  const Index gp = ring_at(m, b, k), gprev = ring_at(m, b, k - 1), gnext = ring_at(m, b, k + 1);
  Vertex v;
  v.x = X[gp];
  v.y = Y[gp];
  const double ax = v.x - X[gprev], ay = v.y - Y[gprev];
  const double bx = X[gnext] - v.x, by = Y[gnext] - v.y;
  v.l0 = std::hypot(ax, ay);
  v.l1 = std::hypot(bx, by);
  if (v.l0 > 0) {
    v.n0x = ay / v.l0;
    v.n0y = -ax / v.l0;
  }
  if (v.l1 > 0) {
    v.n1x = by / v.l1;
    v.n1y = -bx / v.l1;
  }
  if (!(v.l0 > 0)) {
    v.n0x = v.n1x;
    v.n0y = v.n1y;
  }
  if (!(v.l1 > 0)) {
    v.n1x = v.n0x;
    v.n1y = v.n0y;
  }
  double sx = v.n0x + v.n1x, sy = v.n0y + v.n1y;
  const double sl = std::hypot(sx, sy);
  if (sl > 1e-12) {
    v.nx = sx / sl;
    v.ny = sy / sl;
  } else {  // a spike (edges fold back): no meaningful average
    v.nx = v.n0x;
    v.ny = v.n0y;
  }
  if (!(v.l0 > 0) || !(v.l1 > 0)) return v;
  // Turning angle theta = 180 deg - interior angle; > 0 at a convex vertex of a CCW ring.
  const double t0x = ax / v.l0, t0y = ay / v.l0, t1x = bx / v.l1, t1y = by / v.l1;
  const double theta = std::atan2(t0x * t1y - t0y * t1x, t0x * t1x + t0y * t1y);
  if (theta > kFlatTurn) {
    v.rounded = true;
    v.dt = std::min(d, 0.5 * std::min(v.l0, v.l1));
    // r = d' tan(alpha/2) with alpha = pi - theta, i.e. d' / tan(theta/2).
    v.r = v.dt / std::tan(0.5 * theta);
    // Centre: from the tangent point on the outgoing edge, r inwards.
    v.cx = v.x + v.dt * t1x - v.r * v.n1x;
    v.cy = v.y + v.dt * t1y - v.r * v.n1y;
  }
  return v;
}

void consider_edge(const Model& m, Index b, Index k, double px, double py, double d, double max_dist,
                   Closest& best) {
  const Index n = m.blocks.ring_size(b);
  k = ((k % n) + n) % n;
  const Index g0 = ring_at(m, b, k), g1 = ring_at(m, b, k + 1);
  const double ex = m.gp.x[g1] - m.gp.x[g0], ey = m.gp.y[g1] - m.gp.y[g0];
  const double len = std::hypot(ex, ey);
  if (len > 0) {
    const Vertex v0 = vertex_rounding(m, b, k, d);
    const Vertex v1 = vertex_rounding(m, b, k + 1, d);
    const double tx = ex / len, ty = ey / len;
    const double s = (px - m.gp.x[g0]) * tx + (py - m.gp.y[g0]) * ty;
    const double s0 = v0.rounded ? v0.dt : 0.0;
    const double s1 = len - (v1.rounded ? v1.dt : 0.0);
    const double tol = kRegionTol * len;
    if (s >= s0 - tol && s <= s1 + tol) {
      Closest c;
      c.kind = Feature::Segment;
      c.k = k;
      c.nx = ty;
      c.ny = -tx;
      c.gap = (px - m.gp.x[g0]) * c.nx + (py - m.gp.y[g0]) * c.ny;
      c.dist = std::abs(c.gap);
      offer(best, c, max_dist);
    }
  }
  consider_vertex(m, b, k, px, py, d, max_dist, best);
  consider_vertex(m, b, k + 1, px, py, d, max_dist, best);
}

Geometry contact_geometry(const Model& m, Index a, Index ka, Index b, const Closest& c, double d) {
  Geometry g;
  g.nx = c.nx;
  g.ny = c.ny;
  g.gap = c.gap;
  const Index corner = ring_at(m, a, ka);
  const double px = m.gp.x[corner], py = m.gp.y[corner];
  if (c.kind == Feature::Arc) {
    const Vertex va = vertex_rounding(m, a, ka, d);
    if (va.rounded) {
      // Corner-corner: both corners rounded, normal along the line of the arc centres.
      g.type = ContactType::CornerCorner;
      g.e0 = g.e1 = ring_at(m, b, c.k);
      g.xi = 0.0;
      const double dx = va.cx - c.cx, dy = va.cy - c.cy;
      const double dc = std::hypot(dx, dy);
      g.gap = dc - va.r - c.r;
      if (dc > 1e-14 * (va.r + c.r + std::abs(dx) + std::abs(dy))) {
        g.nx = dx / dc;
        g.ny = dy / dc;
      }
      return g;
    }
  }
  // Corner-edge: pick the facing edge of B.
  Index edge = c.k;
  if (c.kind != Feature::Segment) {
    // Near a vertex: the adjacent edge the corner lies more along.
    const Vertex vb = vertex_rounding(m, b, c.k, d);
    const double wx = px - vb.x, wy = py - vb.y;
    const double along_prev = wx * vb.n0x + wy * vb.n0y;
    const double along_next = wx * vb.n1x + wy * vb.n1y;
    edge = along_next >= along_prev ? c.k : c.k - 1;
  }
  const Index n = m.blocks.ring_size(b);
  edge = ((edge % n) + n) % n;
  g.type = ContactType::CornerEdge;
  g.e0 = ring_at(m, b, edge);
  g.e1 = ring_at(m, b, edge + 1);
  const double ex = m.gp.x[g.e1] - m.gp.x[g.e0], ey = m.gp.y[g.e1] - m.gp.y[g.e0];
  const double l2 = ex * ex + ey * ey;
  double xi = l2 > 0 ? ((px - m.gp.x[g.e0]) * ex + (py - m.gp.y[g.e0]) * ey) / l2 : 0.0;
  g.xi = std::clamp(xi, 0.0, 1.0);
  return g;
}

}  // namespace archdem::contact

namespace archdem {

void update_contact_geometry(Model& m) {
  using namespace contact;
  Contacts& c = m.contacts;
  if (c.size() == 0) return;
  if (m.blocks.ring_pos.size() != m.gp.size())
    throw RunError("update_contact_geometry: block ring index not built (call detect_contacts first)");
  const double d = m.rounding;
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Index a = c.block_a[i], b = c.block_b[i];
    const Index ka = m.blocks.ring_pos[c.corner[i]] - m.blocks.ring_offset[a];
    const Index kb = m.blocks.ring_pos[c.e0[i]] - m.blocks.ring_offset[b];
    const double px = m.gp.x[c.corner[i]], py = m.gp.y[c.corner[i]];
    const Index n = m.blocks.ring_size(b);
    Closest best;
    // Blocks move little per step: the closest feature stays on the current edge or a neighbour.
    if (n <= 5) {
      for (Index k = 0; k < n; ++k) consider_edge(m, b, k, px, py, d, inf, best);
    } else {
      for (Index k = kb - 2; k <= kb + 2; ++k) consider_edge(m, b, k, px, py, d, inf, best);
      if (best.kind == Feature::None)  // deep overlap or a jump: search the whole ring
        for (Index k = 0; k < n; ++k) consider_edge(m, b, k, px, py, d, inf, best);
    }
    if (best.kind == Feature::None) continue;  // no region contains the point: keep the last geometry
    const Geometry g = contact_geometry(m, a, ka, b, best, d);
    c.type[i] = g.type;
    c.e0[i] = g.e0;
    c.e1[i] = g.e1;
    c.xi[i] = g.xi;
    c.nx[i] = g.nx;
    c.ny[i] = g.ny;
    c.gap[i] = g.gap;
  }
}

}  // namespace archdem
