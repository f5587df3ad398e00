// Contact lengths (docs/theory-contacts.md section 3), the contact_lengths stage of detection. A corner
// P of A carries, of each of its two edges, the half next to it: the part of that half-edge that lies
// over B ("in contact": over an edge of B that looks back at it, with B's face between kCoverOverlap d
// inside A and d outside), less half of the part that B's corners carry too (the projection of their
// own in-contact half-edges), so that the two sides of a joint add up to its length once. Every
// measure is that of intervals whose ends move continuously with the gridpoints: a re-detection
// changes a length by little when the geometry changed by little, and a closed joint swinging across a
// threshold does not switch its stiffness (each binary test - a band edge, a neighbour's contact, a
// midpoint within d - is a place where a vibrating joint's length would double and halve and pump
// energy into it).
#include <algorithm>
#include <cmath>
#include <limits>

#include "contact/contact_lengths.hpp"

namespace archdem::contact {

namespace {

// cos of the largest angle between an edge's outward normal and the reversed normal of the block it
// faces for the edge to count in the contact length (60 deg: beyond that it is a side, not a joint).
constexpr double kFacingCos = 0.5;

// How deep (times d) the other face of a closed joint may lie inside A and still cover A's edge in the
// contact length: beyond any overlap the rounded-corner geometry represents.
constexpr double kCoverOverlap = 3.0;

}  // namespace

std::vector<double> band_depths(const Model& m, const Ring& ring, const std::vector<Candidate>& found,
                                const DetectionScales& s) {
  const double d = s.d;
  const Blocks& bl = m.blocks;
  std::vector<double> band_depth(2 * found.size(), kCoverOverlap * d);
  for (std::size_t i = 0; i < found.size(); ++i) {
    const Candidate& f = found[i];
    for (int side = 0; side < 2; ++side) {
      double deepest = -f.g.gap;
      const Index nbr = bl.ring_gp[side == 0 ? ring.prev(m, f.ka) : ring.next(m, f.ka)];
      if (const std::ptrdiff_t j = find_candidate(found, m.gp.gid[nbr], f.key_block); j >= 0)
        deepest = std::max(deepest, -found[j].g.gap);
      if (deepest + d > kCoverOverlap * d) band_depth[2 * i + side] = deepest + d;
    }
  }
  return band_depth;
}

namespace {

// Frame of A's half-edge from corner g toward its neighbour gn (origin, tangent, outward normal, half
// length; the rest zero). Ring order runs g -> gn when g_first, else gn -> g.
HalfEdge half_edge(const Model& m, Index g, Index gn, bool g_first) {
  HalfEdge h{};
  h.ox = m.gp.x[g];
  h.oy = m.gp.y[g];
  const double ex = m.gp.x[gn] - h.ox, ey = m.gp.y[gn] - h.oy;
  const double len = std::hypot(ex, ey);
  h.half = 0.5 * len;
  if (!(len > 0)) return h;
  h.tx = ex / len;
  h.ty = ey / len;
  // Outward = ring direction turned -90 degrees.
  const double rx = g_first ? h.tx : -h.tx, ry = g_first ? h.ty : -h.ty;
  h.nx = ry;
  h.ny = -rx;
  return h;
}

// Where a quantity linear in s (v0 at s0, v1 at s1, s0 < s1) is within [vlo, vhi]: an s range (empty
// as (inf, -inf), everything as (-inf, inf)).
Interval where_within(double s0, double s1, double v0, double v1, double vlo, double vhi) {
  const double inf = std::numeric_limits<double>::infinity();
  if (v1 == v0) return (v0 >= vlo && v0 <= vhi) ? Interval{-inf, inf} : Interval{inf, -inf};
  const double slope = (v1 - v0) / (s1 - s0);
  double a = s0 + (vlo - v0) / slope, b = s0 + (vhi - v0) / slope;
  if (a > b) std::swap(a, b);
  return {a, b};
}

}  // namespace

HalfEdge side_frame(const Model& m, const Ring& ring, const Candidate& f, int side, double depth) {
  const Blocks& bl = m.blocks;
  const Index gp = bl.ring_gp[ring.prev(m, f.ka)], gn = bl.ring_gp[ring.next(m, f.ka)];
  HalfEdge h = half_edge(m, f.corner, side == 0 ? gp : gn, side == 1);
  const HalfEdge o = half_edge(m, f.corner, side == 0 ? gn : gp, side == 0);
  h.wnx = o.nx;
  h.wny = o.ny;
  // Convex: the ring turns left at the corner (incoming prev -> corner, outgoing corner -> next).
  const double ax = m.gp.x[f.corner] - m.gp.x[gp], ay = m.gp.y[f.corner] - m.gp.y[gp];
  const double bx = m.gp.x[gn] - m.gp.x[f.corner], by = m.gp.y[gn] - m.gp.y[f.corner];
  h.convex = ax * by - ay * bx > 0;
  h.depth = depth;
  return h;
}

void clip_to_band(const HalfEdge& h, double x0, double y0, double x1, double y1, double tol, double band_out,
                  std::vector<Interval>& out) {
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
  const Interval band = where_within(s0, s1, n0, n1, -h.depth - tol, band_out);
  lo = std::max(lo, band.first);
  hi = std::min(hi, band.second);
  if (!(hi > lo)) return;
  if (h.convex) {  // cut {n < 0 and w > 0}: inside A's line but outside its other edge
    const double inf = std::numeric_limits<double>::infinity();
    const Interval in = where_within(s0, s1, n0, n1, -inf, 0.0), beyond = where_within(s0, s1, w0, w1, 0.0, inf);
    const double c0 = std::max(in.first, beyond.first), c1 = std::min(in.second, beyond.second);
    if (c1 > lo && c0 < hi) {
      if (c0 > lo) out.push_back({lo, c0});
      if (c1 < hi) out.push_back({c1, hi});
      return;
    }
  }
  out.push_back({lo, hi});
}

void merge_intervals(std::vector<Interval>& v) {
  std::sort(v.begin(), v.end());
  std::size_t w = 0;
  for (const Interval& x : v) {
    if (!(x.second > x.first)) continue;
    if (w > 0 && x.first <= v[w - 1].second) v[w - 1].second = std::max(v[w - 1].second, x.second);
    else v[w++] = x;
  }
  v.resize(w);
}

void edges_looking_back(const Model& m, const Ring& ring, const EdgeGrid& grid, const HalfEdge& h, Index a, Index b,
                        const DetectionScales& s, std::vector<std::pair<Index, Index>>& scratch,
                        std::vector<Index>& out) {
  const double d = s.d;
  const Blocks& bl = m.blocks;
  out.clear();
  const double cx = h.ox + 0.5 * h.half * h.tx, cy = h.oy + 0.5 * h.half * h.ty;
  const double beyond = h.depth > kCoverOverlap * d ? h.depth + d : (kCoverOverlap + 1.0) * d;
  query_edges(grid, ring, cx, cy, 0.5 * h.half + beyond + 2.0 * s.tol, a, scratch);
  for (const auto& [cb, cp] : scratch) {
    if (cb != b) continue;
    const Index h0 = bl.ring_gp[cp], h1 = bl.ring_gp[ring.next(m, cp)];
    const double fx = m.gp.x[h1] - m.gp.x[h0], fy = m.gp.y[h1] - m.gp.y[h0];
    const double fl = std::hypot(fx, fy);
    if (!(fl > 0)) continue;
    // B's outward normal (fy, -fx) / fl against -n of h.
    if ((fy * h.nx - fx * h.ny) / fl <= -kFacingCos) out.push_back(cp);
  }
}

InContactPieces in_contact_pieces(const Model& m, const Ring& ring, const EdgeGrid& grid,
                                  const std::vector<Candidate>& found, const std::vector<double>& band_depth,
                                  const DetectionScales& s) {
  const Blocks& bl = m.blocks;
  const double band_out = s.d + s.tol;
  InContactPieces ic;
  ic.piece_start.assign(2 * found.size() + 1, 0);
  ic.facing_start.assign(2 * found.size() + 1, 0);
  std::vector<std::pair<Index, Index>> query_scratch;
  std::vector<Index> facing;
  std::vector<Interval> scratch;
  for (std::size_t i = 0; i < found.size(); ++i) {
    const auto& f = found[i];
    for (int side = 0; side < 2; ++side) {
      const HalfEdge h = side_frame(m, ring, f, side, band_depth[2 * i + side]);
      scratch.clear();
      if (h.half > 0) {
        edges_looking_back(m, ring, grid, h, f.a, f.b, s, query_scratch, facing);
        for (Index cp : facing) {
          const Index h0 = bl.ring_gp[cp], h1 = bl.ring_gp[ring.next(m, cp)];
          clip_to_band(h, m.gp.x[h0], m.gp.y[h0], m.gp.x[h1], m.gp.y[h1], s.tol, band_out, scratch);
        }
        merge_intervals(scratch);
        ic.facing.insert(ic.facing.end(), facing.begin(), facing.end());
      }
      ic.pieces.insert(ic.pieces.end(), scratch.begin(), scratch.end());
      ic.piece_start[2 * i + side + 1] = static_cast<Index>(ic.pieces.size());
      ic.facing_start[2 * i + side + 1] = static_cast<Index>(ic.facing.size());
    }
  }
  return ic;
}

double share_weight(const Model& m, const std::vector<Candidate>& found, std::size_t j, const DetectionScales& s) {
  const double d = s.d;
  const Candidate& fj = found[j];
  double gap = fj.g.gap;
  for (Index q : {fj.g.e0, fj.g.e1}) {
    const std::ptrdiff_t k = coincident_partner(m, found, fj, q, s);
    if (k >= 0) gap = std::min(gap, found[k].g.gap);
  }
  return std::clamp((d - gap) / (0.5 * d), 0.0, 1.0);
}

namespace {

// Weighted measure of the in-contact pieces of candidate i's half-edge `side` (frame h) that B's
// corners carry too: the projection of the in-contact half-edges of B's corners that have a contact
// with A (each B edge q looking back: its first gridpoint's side 1, its second's side 0), each
// weighted by share_weight.
double shared_measure(const Model& m, const Ring& ring, const std::vector<Candidate>& found,
                      const std::vector<double>& band_depth, const InContactPieces& ic, std::size_t i, int side,
                      const HalfEdge& h, const DetectionScales& s, std::vector<Interval>& cut) {
  const Blocks& bl = m.blocks;
  const Candidate& f = found[i];
  const auto p0 = ic.pieces.begin() + ic.piece_start[2 * i + side];
  const auto p1 = ic.pieces.begin() + ic.piece_start[2 * i + side + 1];
  const double band_out = s.d + s.tol;
  double both = 0;
  for (Index k = ic.facing_start[2 * i + side]; k < ic.facing_start[2 * i + side + 1]; ++k) {
    const Index cp = ic.facing[k];
    const Index qe[2] = {bl.ring_gp[cp], bl.ring_gp[ring.next(m, cp)]};
    for (int end = 0; end < 2; ++end) {
      const std::ptrdiff_t j = find_candidate(found, m.gp.gid[qe[end]], bl.gid[f.a]);
      if (j < 0) continue;
      const double w = share_weight(m, found, static_cast<std::size_t>(j), s);
      if (!(w > 0)) continue;
      // q is the next edge of its first gridpoint (side 1) and the previous of its second (side 0).
      const int sj = end == 0 ? 1 : 0;
      const HalfEdge hq = side_frame(m, ring, found[j], sj, band_depth[2 * j + sj]);
      for (Index kp = ic.piece_start[2 * j + sj]; kp < ic.piece_start[2 * j + sj + 1]; ++kp) {
        const auto [u0, u1] = ic.pieces[kp];
        cut.clear();
        clip_to_band(h, hq.ox + u0 * hq.tx, hq.oy + u0 * hq.ty, hq.ox + u1 * hq.tx, hq.oy + u1 * hq.ty, s.tol,
                     band_out, cut);
        for (const auto& [c0, c1] : cut)
          for (auto it = p0; it != p1; ++it) both += w * std::max(0.0, std::min(c1, it->second) - std::max(c0, it->first));
      }
    }
  }
  return both;
}

}  // namespace

ContactLengths contact_lengths(const Model& m, const Ring& ring, const EdgeGrid& grid,
                               const std::vector<Candidate>& found, const DetectionScales& s) {
  const std::vector<double> band_depth = band_depths(m, ring, found, s);
  const InContactPieces ic = in_contact_pieces(m, ring, grid, found, band_depth, s);
  ContactLengths out;
  out.length.assign(found.size(), 0.0);
  out.lone.assign(found.size(), 0);
  std::vector<Interval> cut;
  for (std::size_t i = 0; i < found.size(); ++i) {
    double l = 0, raw = 0, len_min = std::numeric_limits<double>::infinity();
    for (int side = 0; side < 2; ++side) {
      const HalfEdge h = side_frame(m, ring, found[i], side, band_depth[2 * i + side]);
      len_min = std::min(len_min, 2.0 * h.half);
      const auto p0 = ic.pieces.begin() + ic.piece_start[2 * i + side];
      const auto p1 = ic.pieces.begin() + ic.piece_start[2 * i + side + 1];
      if (p0 == p1) continue;
      double own_len = 0;
      for (auto it = p0; it != p1; ++it) own_len += it->second - it->first;
      const double both = shared_measure(m, ring, found, band_depth, ic, i, side, h, s, cut);
      raw += own_len;
      l += own_len - 0.5 * both;
    }
    // A lone corner (little of its edges over B, e.g. a corner pressed onto a face or nearing one):
    // at least half its shorter adjacent edge, touching or not. Apart and unbonded it carries nothing
    // (no tension, gap_ref = 0); once it closes it must push at once: with length 0 it would sink into
    // B with no force until the next detection, up to the remap distance (d/4 per block), then meet the
    // whole overlap in one step (impulses of 0.5-0.9 MN/m at the ring-fill interface of the Voronoi
    // cases; docs/theory-contacts.md section 3). The top-up is continuous: it fades as the edges'
    // in-contact part grows to that length.
    const double lone_len = 0.5 * len_min;
    if (raw < lone_len) {
      l += lone_len - raw;
      out.lone[i] = 1;
    }
    out.length[i] = l;
  }
  return out;
}

}  // namespace archdem::contact
