// Rounded-corner geometry (Itasca-style rounding, paper 2.2 and Fig 3d-e): distance of a corner to
// the rounded boundary of another block, normal, facing edge, contact type. No allocation.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "archdem/contact_law.hpp"
#include "archdem/kernels.hpp"
#include "contact/contact_geometry.hpp"

namespace archdem::contact {

namespace {

// k mod n for any k; callers step at most a few edges around the ring, so one add or subtract almost
// always does it (an integer division costs tens of cycles and this runs several times per contact).
inline Index wrap(Index k, Index n) {
  if (k >= 0 && k < n) return k;
  if (k < 0 && k >= -n) return k + n;
  if (k >= n && k < 2 * n) return k - n;
  return ((k % n) + n) % n;
}

inline Index ring_at(const Model& m, Index b, Index k) {
  return m.blocks.ring_gp[m.blocks.ring_offset[b] + wrap(k, m.blocks.ring_size(b))];
}

// Relative tolerance of the Voronoi-region tests: points on a region border (tangent points, the
// perpendicular through a flat vertex) belong to both neighbours, so round-off cannot leave a gap.
constexpr double kRegionTol = 1e-12;


[[gnu::always_inline]] inline int kind_rank(Feature f) {
  // On exact ties prefer the flat part of an edge (its normal is the edge normal), then an arc.
  switch (f) {
    case Feature::Segment: return 0;
    case Feature::Arc: return 1;
    case Feature::Vertex: return 2;
    default: return 3;
  }
}

[[gnu::always_inline]] inline bool better(const Closest& a, const Closest& b) {
  if (a.dist != b.dist) return a.dist < b.dist;
  if (kind_rank(a.kind) != kind_rank(b.kind)) return kind_rank(a.kind) < kind_rank(b.kind);
  return a.k < b.k;
}

// Vertex normal: normalised n0 + n1 (the outward normals of the incoming and outgoing edge); at a
// spike (the edges fold back) there is no meaningful average and n0 is taken.
inline void vertex_normal(double n0x, double n0y, double n1x, double n1y, double& nx, double& ny) {
  const double sx = n0x + n1x, sy = n0y + n1y;
  const double sl = std::sqrt(sx * sx + sy * sy);
  if (sl > 1e-12) {
    const double inv = 1.0 / sl;
    nx = sx * inv;
    ny = sy * inv;
  } else {
    nx = n0x;
    ny = n0y;
  }
}

[[gnu::always_inline]] inline void offer(Closest& best, const Closest& cand, double max_dist) {
  if (cand.dist <= max_dist && better(cand, best)) best = cand;
}

// Vertex k (already reduced mod ring size) with its rounding v. The candidate is built only once the
// region and distance tests pass (most vertices of a window fail them).
// Inlined: called 6 times per contact per step, argument passing cost as much as the tests.
[[gnu::always_inline]] inline void consider_vertex(const Vertex& v, Index k, double px, double py, double max_dist,
                                                  Closest& best) {
  if (v.rounded) {
    // Arc: region is the sector between the two edge normals as seen from the centre.
    const double wx = px - v.cx, wy = py - v.cy;
    const double scale = std::max(v.r, v.dt) + std::abs(wx) + std::abs(wy);
    const double tol = kRegionTol * scale;
    const double c0 = v.n0x * wy - v.n0y * wx;   // n0 x w
    const double c1 = wx * v.n1y - wy * v.n1x;   // w x n1
    if (c0 < -tol || c1 < -tol) return;
    const double w2 = wx * wx + wy * wy;
    // Farther from the arc than the best so far for certain (|rho - r| > best.dist; the 1e-14 margins
    // cover the rounding of the squares, of sqrt and of rho - r): skip the square root and the offer.
    const double far = best.dist;
    if (far < std::numeric_limits<double>::infinity()) {
      const double hi = v.r + far;
      if (w2 > hi * hi * (1.0 + 1e-14)) return;
      if (far < 0.9 * v.r) {
        const double lo = v.r - far;
        if (w2 < lo * lo * (1.0 - 1e-14)) return;
      }
    }
    const double rho = std::sqrt(w2);
    Closest c;
    c.k = k;
    c.kind = Feature::Arc;
    c.gap = rho - v.r;
    c.dist = std::abs(c.gap);
    if (rho > 1e-14 * scale) {
      c.nx = wx / rho;
      c.ny = wy / rho;
    } else {
      vertex_normal(v.n0x, v.n0y, v.n1x, v.n1y, c.nx, c.ny);  // not stored (Vertex)
    }
    c.cx = v.cx;
    c.cy = v.cy;
    c.r = v.r;
    offer(best, c, max_dist);
  } else {
    // Flat or reflex vertex (or unrounded convex one): the point itself, vertex normal.
    const double qx = px - v.x, qy = py - v.y;
    const double q2 = qx * qx + qy * qy;
    // Farther than the best so far for certain (the margin covers the rounding of both squares and of
    // sqrt): the square root and the offer could not change `best`.
    if (q2 > best.dist * best.dist * (1.0 + 1e-14)) return;
    Closest c;
    c.k = k;
    c.kind = Feature::Vertex;
    c.dist = std::sqrt(q2);
    // The vertex normal only here, past the distance test: most unrounded vertices (the flat ones
    // along a mesh edge) never get this far, and its square root and division were a fifth of the
    // roundings' time.
    vertex_normal(v.n0x, v.n0y, v.n1x, v.n1y, c.nx, c.ny);
    c.gap = (px - v.x) * c.nx + (py - v.y) * c.ny;
    c.cx = v.x;
    c.cy = v.y;
    offer(best, c, max_dist);
  }
}

}  // namespace

namespace {

// Length and unit direction of a ring edge (e = end - start): one square root and one division
// (then products: a division costs several multiplications). Zero direction for a zero-length edge.
struct EdgeDir {
  double l = 0, tx = 0, ty = 0;
};
[[gnu::always_inline]] inline EdgeDir edge_dir(double ex, double ey) {
  EdgeDir e;
  e.l = std::sqrt(ex * ex + ey * ey);
  if (e.l > 0) {
    const double inv = 1.0 / e.l;
    e.tx = ex * inv;
    e.ty = ey * inv;
  }
  return e;
}

// Rounding of the vertex at (x, y) between its incoming and outgoing edges into v; every field is
// written (v may hold an older rounding: the per-step cache reuses its slots). Computed in locals and
// stored once at the end: v may alias nothing the compiler can prove, so every store to it would
// otherwise force reloads.
[[gnu::always_inline]] inline void finish_vertex(double x, double y, const EdgeDir& in, const EdgeDir& out, double d,
                                                 Vertex& v) {
  const double l0 = in.l, l1 = out.l;
  // Outward normals of a counter-clockwise ring: the direction turned clockwise.
  double n0x = in.ty, n0y = -in.tx;
  const double t1x = out.tx, t1y = out.ty;
  double n1x = t1y, n1y = -t1x;
  if (!(l0 > 0)) {
    n0x = n1x;
    n0y = n1y;
  }
  if (!(l1 > 0)) {
    n1x = n0x;
    n1y = n0y;
  }
  bool rounded = false;
  double dt = 0.0, cx = 0.0, cy = 0.0, r = 0.0;
  if (l0 > 0 && l1 > 0) {
    // Turning angle theta = 180 deg - interior angle, in (0, pi) at a convex vertex of a CCW ring:
    // sin(theta) = t0 x t1, cos(theta) = t0 . t1; theta > eps <=> cos(theta) < cos(eps). No trig
    // calls: this runs for every contact every step.
    const double t0x = -n0y, t0y = n0x;
    const double sin_t = t0x * t1y - t0y * t1x, cos_t = t0x * t1x + t0y * t1y;
    if (sharp_turn(sin_t, cos_t) > 0) {
      rounded = true;
      dt = std::min(d, 0.5 * std::min(l0, l1));
      // r = d' tan(alpha/2) with alpha = pi - theta, i.e. d' / tan(theta/2) = d' (1 + cos) / sin.
      r = dt * (1.0 + cos_t) / sin_t;
      // Centre: from the tangent point on the outgoing edge, r inwards.
      cx = x + dt * t1x - r * n1x;
      cy = y + dt * t1y - r * n1y;
    }
  }
  // The vertex normal (of an unrounded vertex, or of the centre of a degenerate arc) is not stored:
  // consider_vertex computes it from n0 and n1 for the few candidates that need it.
  v.x = x;
  v.y = y;
  v.n0x = n0x;
  v.n0y = n0y;
  v.n1x = n1x;
  v.n1y = n1y;
  v.l1 = l1;
  v.rounded = rounded;
  v.dt = dt;
  v.cx = cx;
  v.cy = cy;
  v.r = r;
}

// Rounding of vertex k (0 <= k < ring size) of block b into v.
void round_vertex(const Model& m, Index b, Index k, double d, Vertex& v) {
  const double* X = m.gp.x.data();
  const double* Y = m.gp.y.data();
  const Index off = m.blocks.ring_offset[b], n = m.blocks.ring_offset[b + 1] - off;
  const Index* ring = m.blocks.ring_gp.data() + off;
  const Index gp = ring[k], gprev = ring[k == 0 ? n - 1 : k - 1], gnext = ring[k + 1 == n ? 0 : k + 1];
  const double x = X[gp], y = Y[gp];
  finish_vertex(x, y, edge_dir(x - X[gprev], y - Y[gprev]), edge_dir(X[gnext] - x, Y[gnext] - y), d, v);
}

// Roundings of every vertex of block b's ring into out[0 .. n): each edge's length and direction
// once (round_vertex computes each edge twice, for both its end vertices), the vertices after; the same
// operations on the same numbers as round_vertex, so the same bits.
bool round_ring(const Model& m, Index b, double d, Vertex* out) {
  const double* X = m.gp.x.data();
  const double* Y = m.gp.y.data();
  const Index off = m.blocks.ring_offset[b], n = m.blocks.ring_offset[b + 1] - off;
  const Index* ring = m.blocks.ring_gp.data() + off;
  static thread_local std::vector<EdgeDir> edge;  // grows to the longest ring, then no allocation
  if (edge.size() < static_cast<std::size_t>(n)) edge.resize(static_cast<std::size_t>(n));
  for (Index k = 0; k < n; ++k) {
    const Index g0 = ring[k], g1 = ring[k + 1 == n ? 0 : k + 1];
    edge[k] = edge_dir(X[g1] - X[g0], Y[g1] - Y[g0]);
  }
  bool convex = true;
  for (Index k = 0; k < n; ++k) {
    finish_vertex(X[ring[k]], Y[ring[k]], edge[k == 0 ? n - 1 : k - 1], edge[k], d, out[k]);
    convex = convex && !sharp_reflex(out[k]);
  }
  return convex;
}

}  // namespace

Vertex vertex_rounding(const Model& m, Index b, Index k, double d) {
  Vertex v;
  round_vertex(m, b, wrap(k, m.blocks.ring_size(b)), d, v);
  return v;
}

bool rounded_at_rest(const Model& m, Index b, Index k) {
  const Index off = m.blocks.ring_offset[b], n = m.blocks.ring_offset[b + 1] - off;
  const Index* ring = m.blocks.ring_gp.data() + off;
  k = wrap(k, n);
  const Index g = ring[k], g0 = ring[k == 0 ? n - 1 : k - 1], g1 = ring[k + 1 == n ? 0 : k + 1];
  const double* X = m.gp.x0.data();
  const double* Y = m.gp.y0.data();
  const EdgeDir in = edge_dir(X[g] - X[g0], Y[g] - Y[g0]), out = edge_dir(X[g1] - X[g], Y[g1] - Y[g]);
  if (!(in.l > 0 && out.l > 0)) return false;
  return sharp_turn(in.tx * out.ty - in.ty * out.tx, in.tx * out.tx + in.ty * out.ty) > 0;
}

namespace {

// Flat part of edge k (reduced) between vertices with roundings v0 (start) and v1 (end).
[[gnu::always_inline]] inline void consider_segment(const Vertex& v0, const Vertex& v1, Index k, double px, double py,
                                                   double max_dist, Closest& best) {
  // v0's outgoing edge is this edge: its length and tangent are the bits a recomputation would give.
  const double len = v0.l1;
  if (!(len > 0)) return;
  const double tx = -v0.n1y, ty = v0.n1x;  // exactly the unit direction (n1 = (t1y, -t1x))
  const double s = (px - v0.x) * tx + (py - v0.y) * ty;
  const double s0 = v0.rounded ? v0.dt : 0.0;
  const double s1 = len - (v1.rounded ? v1.dt : 0.0);
  const double tol = kRegionTol * len;
  if (s < s0 - tol || s > s1 + tol) return;
  Closest c;
  c.kind = Feature::Segment;
  c.k = k;
  c.nx = ty;
  c.ny = -tx;
  c.gap = (px - v0.x) * c.nx + (py - v0.y) * c.ny;
  c.dist = std::abs(c.gap);
  offer(best, c, max_dist);
}

inline Index reduce(Index k, Index n) { return wrap(k, n); }

}  // namespace

void consider_edge(const Model& m, Index b, Index k, double px, double py, double d, double max_dist,
                   Closest& best) {
  const Index n = m.blocks.ring_size(b);
  k = reduce(k, n);
  const Vertex v0 = vertex_rounding(m, b, k, d);
  const Vertex v1 = vertex_rounding(m, b, k + 1, d);
  consider_segment(v0, v1, k, px, py, max_dist, best);
  consider_vertex(v0, k, px, py, max_dist, best);
  consider_vertex(v1, reduce(k + 1, n), px, py, max_dist, best);
}


namespace {

// B's closest feature to corner P of A, and how it was measured: from A's rounded corner's arc
// (ra = its radius, or 0 from a tangent point; measured = true) or from P itself. Takes A's rounding
// va at P and B's search `closest(x, y)`; fills r, default-constructed (an out-parameter: returned
// by value, the struct cost the per-step update extra moves), with c.kind == Feature::None only when no feature's region
// holds P. A rounded corner is measured from its arc while B's point nearest the arc lies within 3d
// of P, so the gap is continuous wherever the corner goes.
struct CornerMeasure {
  Closest c;
  double ra = 0.0;
  bool measured = false;
};

template <class ClosestTo>
[[gnu::always_inline]] inline void measure_corner(const Vertex& va, double px, double py, double d,
                                                  ClosestTo&& closest, CornerMeasure& r) {
  if (va.rounded) {
    // The point of A's circle nearest B is Ca - ra n, n = B's outward normal at B's point nearest Ca.
    // It lies on A's arc when -n is inside the arc's sector [n0, n1]; else the arc's nearest point is
    // its end on that side, the tangent point, taken as a point. Both agree on the sector's border, so
    // the gap stays continuous.
    double qx = va.cx, qy = va.cy;
    r.c = closest(qx, qy);
    if (r.c.kind != Feature::None) {
      const double wx = -r.c.nx, wy = -r.c.ny;
      const double c0 = va.n0x * wy - va.n0y * wx;  // n0 x w
      const double c1 = wx * va.n1y - wy * va.n1x;  // w x n1
      if (c0 >= -kRegionTol && c1 >= -kRegionTol) {
        r.ra = va.r;
      } else {
        // Tangent point on the incoming edge (P - d' t0, t0 = (-n0y, n0x)) or on the outgoing one.
        const bool incoming = c0 < c1;
        qx = incoming ? px + va.dt * va.n0y : px - va.dt * va.n1y;  // t1 = (-n1y, n1x)
        qy = incoming ? py - va.dt * va.n0x : py + va.dt * va.n1x;
        r.c = closest(qx, qy);
      }
      // B's point nearest the arc, q - gap_q n, must be near the corner: the arc of a nearly flat
      // vertex has its centre up to 115 d' away, and from there B's nearest feature may be anywhere.
      // Farther than 3d from P (no part of B within d of the arc, or an overlap deeper than 2d, which is
      // not a state of the model) the corner is measured as a point.
      if (r.c.kind != Feature::None) {
        const double bx = qx - r.c.gap * r.c.nx - px, by = qy - r.c.gap * r.c.ny - py;
        r.measured = bx * bx + by * by <= 9.0 * d * d;
      }
    }
  }
  if (!r.measured) {
    r.ra = 0.0;
    r.c = closest(px, py);
  }
}

// Where B's reaction to a corner on the flat part of B's edge k goes: P's projection on the edge
// (the normal is the edge's, so the line of action through P meets the edge there). Sets g's e0, e1
// and xi in [0, 1].
[[gnu::always_inline]] inline void reaction_on_segment(const Model& m, const Index* ring_b, Index n, Index k,
                                                       double px, double py, Geometry& g) {
  g.e0 = ring_b[k];
  g.e1 = ring_b[k + 1 == n ? 0 : k + 1];
  const double ex = m.gp.x[g.e1] - m.gp.x[g.e0], ey = m.gp.y[g.e1] - m.gp.y[g.e0];
  const double l2 = ex * ex + ey * ey;
  double xi = l2 > 0 ? ((px - m.gp.x[g.e0]) * ex + (py - m.gp.y[g.e0]) * ey) / l2 : 0.0;
  g.xi = std::clamp(xi, 0.0, 1.0);
}

// The line of action of a contact near B's vertex V: through P along n, and how far from P its
// crossing with V's edges may lie (reach) within V's rounding zone (zone).
struct LineOfAction {
  double px, py, nx, ny, reach, zone;
};

// Where a line of action meets one of V's edges: edge gridpoints g0 -> g1, parameter t on the edge,
// squared distance of that point from P, and whether the crossing is in reach.
struct Crossing {
  Index g0 = -1, g1 = -1;
  double t = 0, dist2 = 0;
  bool in_reach = false;
};

// Crossing of `line` with B's edge g0 -> g1, V at t = 0 (V's outgoing edge, v_at_start) or at t = 1 (its
// incoming one). Not in reach (parallel, off the edge or too far): the point of the edge's zone nearest
// P, t clamped into the zone next to V.
[[gnu::always_inline]] inline Crossing crossing(const Model& m, Index g0, Index g1, bool v_at_start,
                                                const LineOfAction& line) {
  Crossing r;
  r.g0 = g0;
  r.g1 = g1;
  const double px = line.px, py = line.py;
  const double x0 = m.gp.x[r.g0], y0 = m.gp.y[r.g0];
  const double ex = m.gp.x[r.g1] - x0, ey = m.gp.y[r.g1] - y0;
  const double l2 = ex * ex + ey * ey;
  if (!(l2 > 0)) {
    r.t = v_at_start ? 0.0 : 1.0;
    r.dist2 = std::numeric_limits<double>::infinity();
    return r;
  }
  auto dist2_at = [&](double t) {
    const double qx = x0 + t * ex - px, qy = y0 + t * ey - py;
    return qx * qx + qy * qy;
  };
  const double l = std::sqrt(l2);
  const double den = ex * line.ny - ey * line.nx;  // e x n
  if (std::abs(den) > 1e-6 * l) {
    // The line P + s n meets the edge's line at t.
    const double t = ((px - x0) * line.ny - (py - y0) * line.nx) / den;
    r.t = std::clamp(t, 0.0, 1.0);
    r.dist2 = dist2_at(r.t);
    r.in_reach = t >= -1e-9 && t <= 1.0 + 1e-9 && r.dist2 <= line.reach * line.reach * (1.0 + 1e-9);
  }
  if (!r.in_reach) {
    const double dz = std::min(1.0, line.zone / l);
    const double lo = v_at_start ? 0.0 : 1.0 - dz, hi = v_at_start ? dz : 1.0;
    r.t = std::clamp(((px - x0) * ex + (py - y0) * ey) / l2, lo, hi);
    r.dist2 = dist2_at(r.t);
  }
  return r;
}

// Where B's reaction goes for a corner near B's vertex V = vertex k (its arc, or an unrounded vertex),
// with g's normal and gap set and vb V's rounding. The normal is not the edge's, so the reaction goes
// where the line of action through P along n crosses one of V's two edges, not to V itself or to P's
// projection: then the forces on A (at P) and on B are collinear and make no couple. Applied at V, a
// corner-corner pair whose corners had slid apart by s made a couple fn * s (s up to ~2d): a
// non-conservative force that can feed a self-excited oscillation of the pair (the 17 000 rad/s corner
// pairs of the 10 cm case, docs/validation.md section 5). Sets g's e0, e1 and xi in [0, 1].
[[gnu::always_inline]] inline void reaction_near_vertex(const Model& m, const Index* ring_b, Index n, Index k,
                                                        const Vertex& vb, double dta, double px, double py,
                                                        Geometry& g) {
  const Index kprev = k == 0 ? n - 1 : k - 1;
  // The line of action meets B's boundary under the contact within its reach of P: |gap| (the
  // overlap, or the gap) plus the rounding zone of V (d' of the arc, d for an unrounded vertex) plus,
  // when the gap is measured from A's arc, A's own tangent distance d'_A (dta; no point of that arc is
  // farther than d'_A from P; without it the crossing of a sharp corner at a vertex of B with short
  // edges, d'_B < d'_A, fell out of reach and the reaction left the line of action). A
  // crossing farther from P is not under the contact: where the line of action is nearly parallel to
  // one of V's edges, its crossing with that edge's line runs off along the edge and flips with
  // round-off; taken as it was (any crossing not beyond V), it sent B's reaction to the far gridpoint
  // of a 1.8 cm edge and back from step to step, a self-excited oscillation of a 5 cm cell's corner
  // pair that held the damping servo at its upper bound and kept the gravity stage from converging
  // (docs/theory-contacts.md section 2).
  const double zone = vb.rounded ? vb.dt : m.rounding;
  const LineOfAction line{px, py, g.nx, g.ny, std::abs(g.gap) + zone + dta, zone};
  // Of V's two edges the crossing in reach, the one nearer P if both are (a second crossing lies
  // behind P, through B); else the zone point nearer P. Ties: V's outgoing edge.
  const Crossing next = crossing(m, ring_b[k], ring_b[k + 1 == n ? 0 : k + 1], true, line);
  const Crossing prev = crossing(m, ring_b[kprev], ring_b[kprev + 1 == n ? 0 : kprev + 1], false, line);
  const bool take_prev = prev.in_reach != next.in_reach ? prev.in_reach : prev.dist2 < next.dist2;
  const Crossing& x = take_prev ? prev : next;
  g.e0 = x.g0;
  g.e1 = x.g1;
  g.xi = x.t;  // in [0, 1] by construction (both branches clamp into the edge)
}

// Contact geometry of corner ka of block a against block b, with the roundings taken from
// `vertex(block, local ring index)` and B's closest rounded-boundary feature to a point from
// `closest(x, y)` (a Closest; Feature::None when no feature's region holds the point: then false and
// g untouched). docs/theory-contacts.md, "Contact geometry": a rounded corner is measured from its
// arc, i.e. the gap is the distance between A's rounded corner and B's rounded boundary, continuous
// wherever the corner goes; an unrounded one from the point itself.
template <class ClosestTo, class VertexOf>
bool corner_geometry(const Model& m, Index a, Index ka, Index b, ClosestTo&& closest, VertexOf&& vertex,
                     Geometry& g) {
  const Index corner = ring_at(m, a, ka);
  const double px = m.gp.x[corner], py = m.gp.y[corner];
  const Vertex& va = vertex(a, ka);
  CornerMeasure cm;
  measure_corner(va, px, py, m.rounding, closest, cm);
  const Closest& c = cm.c;
  if (c.kind == Feature::None) return false;
  g.nx = c.nx;
  g.ny = c.ny;
  g.gap = c.gap - cm.ra;
  g.corner_rounded = va.rounded;
  g.from_arc = cm.measured;
  const Index* ring_b = m.blocks.ring_gp.data() + m.blocks.ring_offset[b];
  const Index n = m.blocks.ring_size(b);
  // Corner-corner when A's rounded corner meets B's rounded corner (for two arcs |Ca - Cb| - ra - rb,
  // along the line of the centres), corner-edge otherwise. Either way B's reaction goes to the two
  // gridpoints of one edge of B at xi.
  g.type = c.kind == Feature::Arc && va.rounded ? ContactType::CornerCorner : ContactType::CornerEdge;
  if (c.kind == Feature::Segment) {
    reaction_on_segment(m, ring_b, n, c.k, px, py, g);
    return true;
  }
  const Vertex& vb = vertex(b, c.k);
  // Read after vertex(b, ...): corner_geometry_among's vertex() fills one slot, so in detection va is
  // now vb and the reach adds B's d' where the per-step update (cached roundings) adds A's.
  const double dta = cm.measured ? va.dt : 0.0;
  reaction_near_vertex(m, ring_b, n, c.k, vb, dta, px, py, g);
  return true;
}

}  // namespace

namespace {

// Whole ring of block b (n edges): every feature.
template <class VertexAt>
void search_whole_ring(Index n, double px, double py, VertexAt&& vertex_at, Closest& best) {
  const double inf = std::numeric_limits<double>::infinity();
  for (Index k = 0; k < n; ++k) {
    const Vertex& v0 = vertex_at(k);
    const Vertex& v1 = vertex_at(k + 1 == n ? 0 : k + 1);
    consider_segment(v0, v1, k, px, py, inf, best);
    consider_vertex(v0, k, px, py, inf, best);
    consider_vertex(v1, k + 1 == n ? 0 : k + 1, px, py, inf, best);
  }
}

// The reference search (the per-step search before the feature-first one, kept for the tests): the
// window of edges kb-2 .. kb+2 (five flat parts, six vertices), the whole ring when the ring has at
// most five edges or no feature of the window has the point in its region. vertex_at(k) gives the
// rounding of vertex k (0 <= k < n).
template <class VertexAt>
Closest search_window(Index n, Index kb, double px, double py, VertexAt&& vertex_at) {
  const double inf = std::numeric_limits<double>::infinity();
  Closest best;
  if (n <= 5) {
    search_whole_ring(n, px, py, vertex_at, best);
    return best;
  }
  // Segments first, then the vertices (the order of the offers does not change the choice, but an
  // early close segment lets far vertices skip their square root).
  constexpr Index kWindow = 5;
  const Vertex* v[kWindow + 1];
  Index kk[kWindow + 1];
  kk[0] = wrap(kb - 2, n);
  for (Index j = 1; j <= kWindow; ++j) kk[j] = kk[j - 1] + 1 == n ? 0 : kk[j - 1] + 1;
  for (Index j = 0; j <= kWindow; ++j) v[j] = &vertex_at(kk[j]);
  for (Index j = 0; j < kWindow; ++j) consider_segment(*v[j], *v[j + 1], kk[j], px, py, inf, best);
  for (Index j = 0; j <= kWindow; ++j) consider_vertex(*v[j], kk[j], px, py, inf, best);
  if (best.kind == Feature::None) search_whole_ring(n, px, py, vertex_at, best);
  return best;
}

// Whether the best of the current edge's three features (flat part of edge v0 -> v1, the arcs or
// points at its ends) is B's closest feature to the point without looking further, on a block B with no
// sharp reflex vertex (docs/theory-contacts.md, "Per-step geometry update"). Outside a convex body a
// feature whose region holds the point is the closest: the supporting line there has the whole body
// behind it. Within B (an overlap) that holds down to the depth where the inward normals of two
// features cross: an arc's sector reaches its centre; a flat part's strip meets the next strip at the
// end's arc centre (depth r) or, at an unrounded end turning by theta, wherever the point lies within
// |gap| tan(theta) of the end (on the outside too, if the end is a flat reflex vertex). An unrounded
// vertex as the best (its region is the whole plane) is not settled.
[[gnu::always_inline]] inline bool settled(const Closest& best, const Vertex& v0, const Vertex& v1, double px,
                                           double py) {
  if (best.kind == Feature::Arc) return true;
  if (best.kind != Feature::Segment) return false;
  const double h = best.dist * (1.0 + 1e-9);
  const double s = (px - v0.x) * -v0.n1y + (py - v0.y) * v0.n1x;  // along the edge from v0
  auto end_holds = [&](const Vertex& v, double e) {
    if (v.rounded) return best.gap >= -v.r;
    const double sin_t = v.n0x * v.n1y - v.n0y * v.n1x, cos_t = v.n0x * v.n1x + v.n0y * v.n1y;
    return cos_t > 0.5 && e * cos_t > h * std::abs(sin_t) + 1e-12 * (v0.l1 + h);
  };
  return end_holds(v0, s) && end_holds(v1, v0.l1 - s);
}

// Features beyond the neighbouring edges. Outside B they cannot beat a settled feature, B being
// convex: its boundary lies behind the supporting line there. Where a flat vertex is reflex (a turn
// below kFlatTurn, as strain leaves the vertices along a straight cell edge), a chain beyond the
// neighbours could come nearer, by at most h (1 - cos phi), phi the sum of its reflex turns: below
// 1e-3 h, and zero as the gap closes. Inside B (an overlap of depth h) a feature beyond the neighbours
// is nearer only where B is thinner than 2 h away from its rounded corners. We take blocks to be no
// thinner than d/2 there (an assumption, not checked per step: the rounding rule gives d = 2.2 mm for
// the 5 and 10 cm Prestwood cells, a small fraction of their size), so up to d/4 the feature is
// settled; deeper, the bounds of the full search decide from the positions of the window's outer
// vertices.
[[gnu::always_inline]] inline bool settled_beyond(const Closest& best, double d) {
  return best.gap >= 0 || best.dist <= 0.25 * d;
}

// Lower bounds of the feature-first search (search_feature_first, below): a window feature farther
// than `t` from the point cannot beat the best of the current edge (nor, a fortiori, a better best
// found meanwhile: t is not lowered, which only skips less); an arc or point of a vertex lies within d
// of the vertex, hence `t_vertex` = t + d for the vertex's own position. Distances in the maximum norm,
// which is at most the Euclidean one, so the bounds stay lower bounds and cost no multiplication.
struct SkipBound {
  double t, t_vertex;
};

[[gnu::always_inline]] inline SkipBound skip_bound(const Closest& best, double px, double py, double d) {
  const double t = best.dist * (1.0 + 1e-9) + 1e-9 * (std::abs(px) + std::abs(py) + 200.0 * d);
  return {t, t + d};
}

// Offset of a window vertex from the point, its maximum norm and its 1-norm (for the margins).
struct Offset {
  double ax, ay, max, sum;
};

[[gnu::always_inline]] inline Offset offset_from(double px, double py, double gx, double gy) {
  const double ax = px - gx, ay = py - gy;
  const double aax = std::abs(ax), aay = std::abs(ay);
  return Offset{ax, ay, std::max(aax, aay), aax + aay};
}

// Whether a vertex at offset o (its arc or point: within d of it) is farther than t_vertex.
[[gnu::always_inline]] inline bool vertex_beyond(const Offset& o, double t_vertex) {
  return o.max * (1.0 - 1e-9) > t_vertex;
}

// Whether everything within `limit - t` of the bounding box of the vertices at offsets o0, o1 is
// farther than t: the maximum-norm distance to the box (px - xmin = max(ax), xmax - px = -min(ax)) is
// beyond `limit`. limit = t: the flat part of the edge o0 -> o1; limit = t + d: that flat part and the
// arcs or points of both its end vertices.
[[gnu::always_inline]] inline bool box_beyond(const Offset& o0, const Offset& o1, double limit) {
  const double ex = std::max(std::min(o0.ax, o1.ax), -std::max(o0.ax, o1.ax));
  const double ey = std::max(std::min(o0.ay, o1.ay), -std::max(o0.ay, o1.ay));
  return std::max(ex, ey) * (1.0 - 1e-9) > limit + 1e-9 * (o0.sum + o1.sum);
}

// Ring of at most five edges (the reference searches it whole), after the current edge k0 -> k1 was
// offered: the whole ring when no feature of the current edge holds the point, else every other
// feature unless its bound puts it beyond `bound`.
template <class VertexAt, class PositionAt>
[[gnu::always_inline]] inline void offer_rest_of_small_ring(Index n, Index k0, Index k1, double px, double py,
                                                            const SkipBound& bound, VertexAt&& vertex_at,
                                                            PositionAt&& position_at, Closest& best) {
  const double inf = std::numeric_limits<double>::infinity();
  if (best.kind == Feature::None) {
    search_whole_ring(n, px, py, vertex_at, best);
    return;
  }
  Offset o[5];
  for (Index k = 0; k < n; ++k) {
    double gx, gy;
    position_at(k, gx, gy);
    o[k] = offset_from(px, py, gx, gy);
  }
  for (Index k = 0; k < n; ++k) {
    const Index kn = k + 1 == n ? 0 : k + 1;
    if (k != k0 && !box_beyond(o[k], o[kn], bound.t))
      consider_segment(vertex_at(k), vertex_at(kn), k, px, py, inf, best);
    if (k != k0 && k != k1 && !vertex_beyond(o[k], bound.t_vertex)) consider_vertex(vertex_at(k), k, px, py, inf, best);
  }
}

// The window's vertices around the current edge k0 -> k1 of a ring of n > 5 edges: offsets -2, -1
// (kk[0], kk[1]), 0, +1 (k0, k1) and +2, +3 (kk[4], kk[5]).
struct Window {
  Index kk[6];
};

[[gnu::always_inline]] inline Window window_around(Index k0, Index k1, Index n) {
  Window w;
  w.kk[2] = k0;
  w.kk[3] = k1;
  w.kk[1] = k0 == 0 ? n - 1 : k0 - 1;
  w.kk[0] = w.kk[1] == 0 ? n - 1 : w.kk[1] - 1;
  w.kk[4] = k1 + 1 == n ? 0 : k1 + 1;
  w.kk[5] = w.kk[4] + 1 == n ? 0 : w.kk[4] + 1;
  return w;
}

// Whether both outer sides of the window (flat part kb - 2 with vertices kb - 2, kb - 1; flat part
// kb + 2 with vertices kb + 2, kb + 3) lie beyond the bound. Positions from the roundings: their slots
// neighbour the current edge's in memory, so they are in cache where the gridpoint arrays are not.
template <class VertexAt>
[[gnu::always_inline]] inline bool outer_sides_beyond(const Window& w, double px, double py, const SkipBound& bound,
                                                      VertexAt&& vertex_at) {
  Offset o[4];
  const int jj[4] = {0, 1, 4, 5};
  for (int j = 0; j < 4; ++j) {
    const Vertex& r = vertex_at(w.kk[jj[j]]);
    o[j] = offset_from(px, py, r.x, r.y);
  }
  return box_beyond(o[0], o[1], bound.t_vertex) && box_beyond(o[2], o[3], bound.t_vertex);
}

// No feature of the current edge holds the point: every other feature of the window, then, if none
// holds it either, the whole ring.
template <class VertexAt>
[[gnu::always_inline]] inline void offer_rest_of_window(Index n, const Window& w, const Vertex& v0, const Vertex& v1,
                                                        double px, double py, VertexAt&& vertex_at, Closest& best) {
  const double inf = std::numeric_limits<double>::infinity();
  const Vertex& r1 = vertex_at(w.kk[1]);
  const Vertex& r4 = vertex_at(w.kk[4]);
  const Vertex& r0 = vertex_at(w.kk[0]);
  const Vertex& r5 = vertex_at(w.kk[5]);
  consider_segment(r1, v0, w.kk[1], px, py, inf, best);
  consider_segment(v1, r4, w.kk[3], px, py, inf, best);
  consider_segment(r0, r1, w.kk[0], px, py, inf, best);
  consider_segment(r4, r5, w.kk[4], px, py, inf, best);
  const Vertex* r[6] = {&r0, &r1, nullptr, nullptr, &r4, &r5};
  for (int j : {1, 4, 0, 5}) consider_vertex(*r[j], w.kk[j], px, py, inf, best);
  if (best.kind == Feature::None) search_whole_ring(n, px, py, vertex_at, best);
}

// One outer side of the window: the flat part of edge ks -> ke and its two end vertices, `inner` (the
// vertex next to the current edge, rounding r_inner: ke when inner_is_end, else ks) first. One bound
// for all three first (they lie within d of the edge's box), then each feature's own; the outer
// vertex's rounding is fetched only when one of its features is offered.
template <bool kInnerIsEnd, class VertexAt>
[[gnu::always_inline]] inline void offer_outer_side(Index ks, Index ke, const Vertex& r_inner, const Offset& os,
                                                    const Offset& oe, const SkipBound& bound, double px, double py,
                                                    VertexAt&& vertex_at, Closest& best) {
  if (box_beyond(os, oe, bound.t_vertex)) return;
  const double inf = std::numeric_limits<double>::infinity();
  const Index k_inner = kInnerIsEnd ? ke : ks, k_outer = kInnerIsEnd ? ks : ke;
  const Offset& o_inner = kInnerIsEnd ? oe : os;
  const Offset& o_outer = kInnerIsEnd ? os : oe;
  const Vertex* r_outer = nullptr;
  if (!vertex_beyond(o_inner, bound.t_vertex)) consider_vertex(r_inner, k_inner, px, py, inf, best);
  if (!box_beyond(os, oe, bound.t)) {
    r_outer = &vertex_at(k_outer);
    if constexpr (kInnerIsEnd) consider_segment(*r_outer, r_inner, ks, px, py, inf, best);
    else consider_segment(r_inner, *r_outer, ks, px, py, inf, best);
  }
  if (!vertex_beyond(o_outer, bound.t_vertex)) {
    if (!r_outer) r_outer = &vertex_at(k_outer);
    consider_vertex(*r_outer, k_outer, px, py, inf, best);
  }
}

// A feature of the current edge holds the point: the neighbouring flat parts (one of them usually
// competes: the corner sits near a vertex of B), then the two outer sides only past their bounds;
// positions of kb - 1 and kb + 2 from their roundings, of kb - 2 and kb + 3 from the gridpoints.
template <class VertexAt, class PositionAt>
[[gnu::always_inline]] inline void offer_beyond_current_edge(const Window& w, const Vertex& v0, const Vertex& v1,
                                                             double px, double py, const SkipBound& bound,
                                                             VertexAt&& vertex_at, PositionAt&& position_at,
                                                             Closest& best) {
  const double inf = std::numeric_limits<double>::infinity();
  const Vertex& r1 = vertex_at(w.kk[1]);
  const Vertex& r4 = vertex_at(w.kk[4]);
  consider_segment(r1, v0, w.kk[1], px, py, inf, best);
  consider_segment(v1, r4, w.kk[3], px, py, inf, best);
  double gx0, gy0, gx5, gy5;
  position_at(w.kk[0], gx0, gy0);
  position_at(w.kk[5], gx5, gy5);
  const Offset o0 = offset_from(px, py, gx0, gy0), o1 = offset_from(px, py, r1.x, r1.y);
  const Offset o4 = offset_from(px, py, r4.x, r4.y), o5 = offset_from(px, py, gx5, gy5);
  offer_outer_side<true>(w.kk[0], w.kk[1], r1, o0, o1, bound, px, py, vertex_at, best);
  offer_outer_side<false>(w.kk[4], w.kk[5], r4, o4, o5, bound, px, py, vertex_at, best);
}

// Feature-first search (docs/theory-contacts.md, "Per-step geometry update"). On a block B with a
// sharp reflex vertex it gives search_window's result bit for bit; on the others (convex B: Voronoi
// cells, voussoirs, the platen) it stops at the current edge when that edge's best is settled (above),
// which is search_window's feature but at exact ties, where both features give the same gap. The
// window's choice is the minimum, by the total order (dist, kind, index) of `better`, over the window
// features whose region contains the point; it does not depend on the order of the offers. So: offer
// first the three features of the current facing edge kb (its flat part and its two end vertices: the
// previous step's feature is one of them), then each other window feature only if it could still win,
// i.e. unless a lower bound on its distance, from gridpoint positions alone (no rounding), exceeds the
// best distance so far. A skipped feature has a distance > best.dist, so it could not have been
// chosen; an offered one is offered with the same numbers.
// Lower bounds: the flat part of edge j lies on the edge, so its distance (|perpendicular distance|,
// the point's projection within the flat part up to kRegionTol) is at least the distance to the
// edge's bounding box; an arc at vertex j lies within the triangle (vertex, tangent points), i.e.
// within d' <= d of the vertex, so its distance is at least |p - vertex| - d; an unrounded vertex's is
// |p - vertex|; both measured in the maximum norm (at most the Euclidean distance), which needs no
// multiplication. Flat part kb - 2 and vertices kb - 2, kb - 1 lie within d of the box of vertices
// kb - 2, kb - 1: one bound skips all three (likewise kb + 2, kb + 3, flat part kb + 2). Margins: the
// bounds are scaled by 1 - 1e-9 and the threshold carries 1e-9 of the coordinates, of 200 d (the arc
// radius is below 115 d) and, for a flat part, of the 1-norm offsets of its end points; the round-off
// of a bound and of a candidate's distance is a few ulps of those scales (1e-16 relative), the flat
// part's region tolerance 1e-12 of its length, so a skipped feature is certainly farther. The margins
// are far below the gaps between features, so they cost no skips in practice. Rings of up to five
// edges are searched whole by the reference: the same scheme over the whole ring.
template <class VertexAt, class PositionAt>
Closest search_feature_first(Index n, Index kb, double px, double py, double d, bool convex, VertexAt&& vertex_at,
                             PositionAt&& position_at) {
  const double inf = std::numeric_limits<double>::infinity();
  Closest best;
  // The current edge: its flat part and its two end vertices.
  const Index k0 = wrap(kb, n), k1 = k0 + 1 == n ? 0 : k0 + 1;
  const Vertex& v0 = vertex_at(k0);
  const Vertex& v1 = vertex_at(k1);
  consider_segment(v0, v1, k0, px, py, inf, best);
  consider_vertex(v0, k0, px, py, inf, best);
  consider_vertex(v1, k1, px, py, inf, best);
  // Settled at the current edge: the neighbouring flat parts cannot hold the point (settled), and the
  // features beyond them (flat parts kb - 2, kb + 2, vertices kb - 2, kb - 1, kb + 2, kb + 3) cannot be
  // nearer outside B or within d/4 inside it (settled_beyond); deeper, the bounds below decide.
  const bool settle = convex && settled(best, v0, v1, px, py);
  if (settle && settled_beyond(best, d)) return best;
  const SkipBound bound = skip_bound(best, px, py, d);
  if (n <= 5) {
    offer_rest_of_small_ring(n, k0, k1, px, py, bound, vertex_at, position_at, best);
    return best;
  }
  const Window w = window_around(k0, k1, n);
  if (settle && outer_sides_beyond(w, px, py, bound, vertex_at)) return best;  // settled, deeper than d/4 in B
  if (best.kind == Feature::None)
    offer_rest_of_window(n, w, v0, v1, px, py, vertex_at, best);
  else
    offer_beyond_current_edge(w, v0, v1, px, py, bound, vertex_at, position_at, best);
  return best;
}

// Uncached roundings of one ring (the tests' reference paths): one slot per ring vertex, each filled
// on first use.
struct LazyRing {
  const Model& m;
  Index b;
  double d;
  std::vector<Vertex> ring;
  std::vector<char> done;
  LazyRing(const Model& model, Index block, double rounding)
      : m(model), b(block), d(rounding), ring(static_cast<std::size_t>(model.blocks.ring_size(block))),
        done(ring.size(), 0) {}
  const Vertex& operator()(Index k) {
    if (!done[k]) {
      round_vertex(m, b, k, d, ring[k]);
      done[k] = 1;
    }
    return ring[k];
  }
};
}  // namespace

Closest closest_feature_window(const Model& m, Index b, Index kb, double px, double py, double d) {
  const Index n = m.blocks.ring_size(b);
  LazyRing lazy(m, b, d);
  auto vertex_at = [&](Index k) -> const Vertex& { return lazy(k); };
  return search_window(n, wrap(kb, n), px, py, vertex_at);
}

Closest closest_feature_first(const Model& m, Index b, Index kb, double px, double py, double d) {
  const Index n = m.blocks.ring_size(b);
  LazyRing lazy(m, b, d);
  auto vertex_at = [&](Index k) -> const Vertex& { return lazy(k); };
  auto position_at = [&](Index k, double& x, double& y) {
    const Index g = m.blocks.ring_gp[m.blocks.ring_offset[b] + k];
    x = m.gp.x[g];
    y = m.gp.y[g];
  };
  bool convex = true;
  for (Index k = 0; k < n; ++k) convex = convex && !sharp_reflex(vertex_at(k));
  return search_feature_first(n, wrap(kb, n), px, py, d, convex, vertex_at, position_at);
}

bool corner_geometry_among(const Model& m, Index a, Index ka, Index b, std::span<const Index> edges, double d,
                           Geometry& g) {
  const double inf = std::numeric_limits<double>::infinity();
  Vertex scratch;
  auto vertex = [&](Index blk, Index k) -> const Vertex& {
    scratch = vertex_rounding(m, blk, k, d);
    return scratch;
  };
  auto closest = [&](double qx, double qy) {
    Closest best;
    for (Index k : edges) consider_edge(m, b, k, qx, qy, d, inf, best);
    return best;
  };
  return corner_geometry(m, a, wrap(ka, m.blocks.ring_size(a)), b, closest, vertex, g);
}

bool corner_geometry_window(const Model& m, Index a, Index ka, Index b, Index kb, double d, Geometry& g) {
  LazyRing lazy_b(m, b, d);
  Vertex scratch;
  auto vertex = [&](Index blk, Index k) -> const Vertex& {
    if (blk == b) return lazy_b(wrap(k, m.blocks.ring_size(b)));
    scratch = vertex_rounding(m, blk, k, d);
    return scratch;
  };
  const Index n = m.blocks.ring_size(b);
  auto closest = [&](double qx, double qy) {
    return search_window(n, wrap(kb, n), qx, qy, [&](Index k) -> const Vertex& { return lazy_b(k); });
  };
  return corner_geometry(m, a, wrap(ka, m.blocks.ring_size(a)), b, closest, vertex, g);
}

}  // namespace archdem::contact

namespace archdem {

namespace {

// Roundings of the boundary vertices at the current positions, computed at most once per vertex and
// per call of update_contact_geometry (a vertex is shared by the searches of all contacts near it).
// Indexed by ring position; `stamp` says in which call an entry was computed.
struct RoundingCache {
  std::vector<contact::Vertex> vertex;     // by ring position
  std::vector<std::uint64_t> block_stamp;  // call in which a block's ring was rounded
  std::vector<char> block_convex;          // no sharp reflex vertex in that rounding (round_ring)
  std::uint64_t call = 0;
};

}  // namespace

namespace {

// Travel (a bound on the largest gridpoint displacement) after which open contact i must be updated
// again; `travel` if it must be updated next step (kernels.hpp, kContactSleepLipschitz).
inline double wake_at(const Model& m, std::size_t i, const contact::Geometry& g, double travel) {
  const Contacts& c = m.contacts;
  double margin = open_margin(m.joint_materials[c.joint[i]], c.failed[i] != 0, c.gap_ref[i] - g.gap, c.dilation[i]);
  // Measured from its arc with a gap below d, a rounded corner stays so while the gap stays below 2d
  // (the margin is at most the gap); otherwise it may switch, by up to d.
  if (g.corner_rounded && !(g.from_arc && g.gap < 0.9 * m.rounding)) margin -= m.rounding;
  return margin > 0 ? travel + margin * (1.0 / kContactSleepLipschitz) : travel;
}

template <bool kSleep>
void update_geometry(Model& m, double travel) {
  using namespace contact;
  Contacts& c = m.contacts;
  if (c.size() == 0) return;
  if (m.blocks.ring_pos.size() != m.gp.size())
    throw RunError("update_contact_geometry: block ring index not built (call detect_contacts first)");
  if constexpr (!kSleep) std::fill(c.wake.begin(), c.wake.end(), 0.0);
  const double d = m.rounding;
  // One cache per thread; it grows only when a model with more boundary vertices comes along.
  static thread_local RoundingCache cache;
  const std::size_t nring = m.blocks.ring_gp.size();
  if (cache.vertex.size() < nring) cache.vertex.resize(nring);
  if (cache.block_stamp.size() < m.blocks.size()) {
    cache.block_stamp.assign(m.blocks.size(), 0);
    cache.block_convex.assign(m.blocks.size(), 0);
  }
  const std::uint64_t call = ++cache.call;
  const Index* ring_offset = m.blocks.ring_offset.data();
  const Index* ring_gp = m.blocks.ring_gp.data();
  const double* X = m.gp.x.data();
  const double* Y = m.gp.y.data();
  // A block's whole ring is rounded when a contact first needs it, in one loop of independent
  // vertices (round_ring: each edge once), rather than vertex by vertex inside the searches, where
  // every rounding's chain of square roots and divisions stalled the search. A Voronoi cell's contacts
  // surround it, so nearly every vertex of a touched ring is used; and rounded just before the
  // contact that needs it, the ring is still in cache for that contact's searches (the 5 cm cases'
  // 2 MB of roundings do not fit in L2). Same operations on the same positions: the same bits.
  auto ensure_ring = [&](Index blk) {
    if (cache.block_stamp[blk] == call) return;
    cache.block_stamp[blk] = call;
    cache.block_convex[blk] = round_ring(m, blk, d, cache.vertex.data() + ring_offset[blk]);
  };
  // Rounding of vertex kk (already reduced) of block blk, whose ring ensure_ring has rounded (every
  // look-up below is of the contact's own two blocks).
  auto vertex_at = [&](Index blk, Index kk) -> const Vertex& {
    return cache.vertex[static_cast<std::size_t>(ring_offset[blk] + kk)];
  };
  auto vertex = [&](Index blk, Index k) -> const Vertex& {
    return vertex_at(blk, wrap(k, ring_offset[blk + 1] - ring_offset[blk]));
  };
  for (std::size_t i = 0; i < c.size(); ++i) {
    if constexpr (kSleep)
      if (c.wake[i] > travel) continue;  // open, and still certainly open (no force either way)
    const Index a = c.block_a[i], b = c.block_b[i];
    ensure_ring(a);
    ensure_ring(b);
    const Index off = ring_offset[b];
    const Index ka = m.blocks.ring_pos[c.corner[i]] - ring_offset[a];
    const Index kb = m.blocks.ring_pos[c.e0[i]] - off;
    const Index n = ring_offset[b + 1] - off;
    const bool convex = cache.block_convex[b] != 0;
    auto closest = [&](double qx, double qy) {
      return search_feature_first(
          n, kb, qx, qy, d, convex, [&](Index k) -> const Vertex& { return vertex_at(b, k); },
          [&](Index k, double& x, double& y) {
            const Index gq = ring_gp[off + k];
            x = X[gq];
            y = Y[gq];
          });
    };
    Geometry g;
    if (!corner_geometry(m, a, ka, b, closest, vertex, g)) continue;  // no region holds it: keep the last geometry
    c.type[i] = g.type;
    c.e0[i] = g.e0;
    c.e1[i] = g.e1;
    c.xi[i] = g.xi;
    c.nx[i] = g.nx;
    c.ny[i] = g.ny;
    c.gap[i] = g.gap;
    if constexpr (kSleep) c.wake[i] = wake_at(m, i, g, travel);
  }
}

}  // namespace

void update_contact_geometry(Model& m) { update_geometry<false>(m, 0.0); }

void update_contact_geometry(Model& m, double travel) { update_geometry<true>(m, travel); }

}  // namespace archdem
