// Hinge detection from joint opening along the ring (summary.json "hinges", validation figures).
// The joints are measured geometrically, on the matched gridpoints of their two faces, so a joint
// that opened so far that re-detection removed the contacts of its open side is still seen open.
#include "archdem/hinges.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

namespace archdem {

namespace {

bool support_kind(BlockKind k) { return k == BlockKind::Abutment || k == BlockKind::Base; }
bool ring_kind(BlockKind k) { return k == BlockKind::Voussoir || support_kind(k); }
// The same pairs as contact_region() == Ring (src/parallel/loading_monitor.cpp).
bool ring_pair(BlockKind a, BlockKind b) {
  const bool va = a == BlockKind::Voussoir, vb = b == BlockKind::Voussoir;
  return (va && vb) || (va && support_kind(b)) || (vb && support_kind(a));
}

}  // namespace

namespace {

using JointsByPair = std::map<std::pair<Index, Index>, RingJoint>;

// Boundary gridpoints of the blocks that can form ring joints, sorted by reference x (then y, index).
std::vector<Index> ring_boundary_gridpoints(const Model& m) {
  const Gridpoints& p = m.gp;
  const Blocks& bl = m.blocks;
  std::vector<Index> bnd;
  for (std::size_t b = 0; b < bl.size(); ++b) {
    if (!ring_kind(bl.kind[b])) continue;
    for (Index r = bl.ring_offset[b]; r < bl.ring_offset[b + 1]; ++r) bnd.push_back(bl.ring_gp[r]);
  }
  std::sort(bnd.begin(), bnd.end(), [&](Index a, Index b) {
    return p.x0[a] != p.x0[b] ? p.x0[a] < p.x0[b] : (p.y0[a] != p.y0[b] ? p.y0[a] < p.y0[b] : a < b);
  });
  return bnd;
}

// Copies of one mesh point are bitwise equal (src/geometry/mesh.cpp); the tolerance, 1e-9 of the
// extent of `bnd` (not empty), only absorbs the rounding of synthetic models that compute a point twice
// (cos(pi) etc.), and is far below any mesh spacing.
double coincidence_tolerance(const Gridpoints& p, const std::vector<Index>& bnd) {
  double xmin = p.x0[bnd[0]], xmax = xmin, ymin = p.y0[bnd[0]], ymax = ymin;
  for (Index g : bnd) {
    xmin = std::min(xmin, p.x0[g]); xmax = std::max(xmax, p.x0[g]);
    ymin = std::min(ymin, p.y0[g]); ymax = std::max(ymax, p.y0[g]);
  }
  return 1e-9 * std::max(1.0, std::hypot(xmax - xmin, ymax - ymin));
}

// The joints by block pair: coincident boundary gridpoints of two blocks of a ring pair, in the order of
// `bnd`. A joint has a length: pairs with fewer than two matches are dropped.
JointsByPair match_joint_faces(const Model& m, const std::vector<Index>& bnd, double tol) {
  const Gridpoints& p = m.gp;
  const Blocks& bl = m.blocks;
  JointsByPair by_pair;
  for (std::size_t i = 0; i < bnd.size(); ++i)
    for (std::size_t k = i + 1; k < bnd.size() && p.x0[bnd[k]] - p.x0[bnd[i]] <= tol; ++k) {
      const Index g = bnd[i], h = bnd[k];
      const Index a = p.block[g], b = p.block[h];
      if (a == b || std::abs(p.y0[g] - p.y0[h]) > tol || !ring_pair(bl.kind[a], bl.kind[b])) continue;
      RingJoint& j = by_pair[{std::min(a, b), std::max(a, b)}];
      j.block_lo = std::min(a, b);
      j.block_hi = std::max(a, b);
      j.face_lo.push_back(a < b ? g : h);
      j.face_hi.push_back(a < b ? h : g);
    }
  for (auto it = by_pair.begin(); it != by_pair.end();)
    it = it->second.face_lo.size() < 2 ? by_pair.erase(it) : std::next(it);
  return by_pair;
}

struct Point {
  double x = 0, y = 0;
};

// Centre of curvature: least-squares intersection of the joint lines (joints of an arch are radial),
// so the intrados end of a joint is the end nearer the centre, whatever the arch shape. False for
// parallel joints (no ring to follow).
bool curvature_centre(const Gridpoints& p, const JointsByPair& by_pair, Point& centre) {
  double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
  for (const auto& [key, j] : by_pair) {
    double mx = 0, my = 0, sxx = 0, sxy = 0, syy = 0;
    const double n = double(j.face_lo.size());
    for (Index g : j.face_lo) { mx += p.x0[g] / n; my += p.y0[g] / n; }
    for (Index g : j.face_lo) {
      const double dx = p.x0[g] - mx, dy = p.y0[g] - my;
      sxx += dx * dx; sxy += dx * dy; syy += dy * dy;
    }
    const double th = 0.5 * std::atan2(2 * sxy, sxx - syy);  // principal direction of the points
    const double dx = std::cos(th), dy = std::sin(th);
    // Minimise the sum of squared distances to the lines: (I - d d^T)(C - P) = 0.
    const double q11 = 1 - dx * dx, q12 = -dx * dy, q22 = 1 - dy * dy;
    a11 += q11; a12 += q12; a22 += q22;
    b1 += q11 * mx + q12 * my;
    b2 += q12 * mx + q22 * my;
  }
  const double det = a11 * a22 - a12 * a12;
  if (std::abs(det) < 1e-12) return false;
  centre = {(a22 * b1 - a12 * b2) / det, (a11 * b2 - a12 * b1) / det};
  return true;
}

// A joint's pairs from the intrados (nearest the centre) to the extrados, their tributary lengths
// (half the distance to each neighbour along the joint) and the normal's orientation (towards the
// centroid of block_hi's boundary).
void orient_joint(const Model& m, Point centre, RingJoint& j) {
  const Gridpoints& p = m.gp;
  const Blocks& bl = m.blocks;
  const std::size_t n = j.face_lo.size();
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  auto r = [&](std::size_t i) { return std::hypot(p.x0[j.face_lo[i]] - centre.x, p.y0[j.face_lo[i]] - centre.y); };
  std::sort(order.begin(), order.end(), [&](std::size_t u, std::size_t v) { return r(u) < r(v); });
  std::vector<Index> lo(n), hi(n);
  for (std::size_t i = 0; i < n; ++i) { lo[i] = j.face_lo[order[i]]; hi[i] = j.face_hi[order[i]]; }
  j.face_lo = std::move(lo);
  j.face_hi = std::move(hi);
  const double x0 = p.x0[j.face_lo.front()], y0 = p.y0[j.face_lo.front()];
  double tx = p.x0[j.face_lo.back()] - x0, ty = p.y0[j.face_lo.back()] - y0;
  const double len = std::hypot(tx, ty);
  tx /= len; ty /= len;
  std::vector<double> s(n);
  for (std::size_t i = 0; i < n; ++i) s[i] = (p.x0[j.face_lo[i]] - x0) * tx + (p.y0[j.face_lo[i]] - y0) * ty;
  j.face_length.resize(n);
  for (std::size_t i = 0; i < n; ++i) j.face_length[i] = 0.5 * (s[std::min(i + 1, n - 1)] - s[i == 0 ? 0 : i - 1]);
  double hx = 0, hy = 0;
  const Index r0 = bl.ring_offset[j.block_hi], r1 = bl.ring_offset[j.block_hi + 1];
  for (Index q = r0; q < r1; ++q) { hx += p.x0[bl.ring_gp[q]]; hy += p.y0[bl.ring_gp[q]]; }
  hx = hx / (r1 - r0) - x0;
  hy = hy / (r1 - r0) - y0;
  j.normal_sign = (-ty * hx + tx * hy) >= 0 ? 1.0 : -1.0;
}

void attach_contacts(const Contacts& c, JointsByPair& by_pair) {
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto it = by_pair.find({std::min(c.block_a[i], c.block_b[i]), std::max(c.block_a[i], c.block_b[i])});
    if (it != by_pair.end()) it->second.contacts.push_back(static_cast<Index>(i));
  }
}

// Order along the ring: by the voussoir's position in block order; a springing joint takes the
// place before the first voussoir or after the last.
std::vector<RingJoint> order_along_ring(const Blocks& bl, JointsByPair& by_pair) {
  std::map<Index, int> rank;
  for (std::size_t b = 0; b < bl.size(); ++b)
    if (bl.kind[b] == BlockKind::Voussoir) rank.emplace(static_cast<Index>(b), static_cast<int>(rank.size()));
  auto place = [&](const RingJoint& j) {
    const bool lo_v = rank.count(j.block_lo), hi_v = rank.count(j.block_hi);
    if (lo_v && hi_v) return 2.0 * std::max(rank[j.block_lo], rank[j.block_hi]);
    const int q = lo_v ? rank[j.block_lo] : rank[j.block_hi];
    return q == 0 ? -1.0 : 2.0 * q + 1.0;  // left springing first, right springing last
  };
  std::vector<RingJoint> out;
  for (auto& [k, j] : by_pair) out.push_back(std::move(j));
  std::stable_sort(out.begin(), out.end(), [&](const RingJoint& u, const RingJoint& v) { return place(u) < place(v); });
  return out;
}

}  // namespace

std::vector<RingJoint> ring_joints(const Model& m) {
  const std::vector<Index> bnd = ring_boundary_gridpoints(m);
  if (bnd.empty()) return {};
  JointsByPair by_pair = match_joint_faces(m, bnd, coincidence_tolerance(m.gp, bnd));
  if (by_pair.size() < 2) return {};
  Point centre;
  if (!curvature_centre(m.gp, by_pair, centre)) return {};
  for (auto& entry : by_pair) orient_joint(m, centre, entry.second);
  attach_contacts(m.contacts, by_pair);
  return order_along_ring(m.blocks, by_pair);
}

std::vector<JointFaceState> joint_face_states(const Model& m, std::span<const RingJoint> joints) {
  const Gridpoints& p = m.gp;
  const Contacts& c = m.contacts;
  std::vector<JointFaceState> out;
  for (const RingJoint& j : joints) {
    const std::size_t first = out.size();
    std::map<Index, std::size_t> pair_of;  // face gridpoint -> its pair
    for (std::size_t i = 0; i < j.face_lo.size(); ++i) {
      const Index a = j.face_lo[i], b = j.face_hi[i];
      out.push_back({p.x[a], p.y[a], p.x[b], p.y[b], -1});
      pair_of[a] = pair_of[b] = first + i;
    }
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (std::minmax(c.block_a[i], c.block_b[i]) != std::minmax(j.block_lo, j.block_hi)) continue;
      const auto it = pair_of.find(c.corner[i]);
      if (it == pair_of.end()) continue;
      int& s = out[it->second].compression;
      s = std::max(s, c.fn[i] > 0 ? 1 : 0);
    }
  }
  return out;
}

std::vector<Hinge> find_hinges(std::span<const RingJoint> joints, std::span<const JointFaceState> faces,
                               double min_open_fraction, double min_opening, int merge_within) {
  std::vector<Hinge> raw;
  std::size_t at = 0;  // first pair of the joint in `faces`
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const RingJoint& j = joints[k];
    const std::size_t n = j.face_lo.size();
    if (n < 2 || at + n > faces.size()) break;
    const std::span<const JointFaceState> f = faces.subspan(at, n);
    at += n;
    // Current joint direction: the mean of the two faces' directions (intrados to extrados end), so
    // the normal turns with the blocks and slip along the joint does not count as opening.
    double tx = (f[n - 1].x_lo - f[0].x_lo) + (f[n - 1].x_hi - f[0].x_hi);
    double ty = (f[n - 1].y_lo - f[0].y_lo) + (f[n - 1].y_hi - f[0].y_hi);
    const double tl = std::hypot(tx, ty);
    if (!(tl > 0)) continue;
    tx /= tl; ty /= tl;
    const double nx = -j.normal_sign * ty, ny = j.normal_sign * tx;
    struct Pt { double len, x, y, opening; bool closed; };
    std::vector<Pt> pts(n);
    double total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double op = (f[i].x_hi - f[i].x_lo) * nx + (f[i].y_hi - f[i].y_lo) * ny;
      // Open beyond the threshold whatever the contacts; below it, compression decides (a contact's
      // fn, or the overlap of the faces where no contact exists).
      const bool closed = op <= min_opening && (f[i].compression == 1 || (f[i].compression < 0 && op <= 0));
      pts[i] = {j.face_length[i], 0.5 * (f[i].x_lo + f[i].x_hi), 0.5 * (f[i].y_lo + f[i].y_hi), op, closed};
      total += j.face_length[i];
    }
    // Open length from each face, up to the first pair in compression.
    auto open_from = [&](bool from_intrados, double& open_len, double& opening) {
      open_len = 0; opening = 0;
      for (std::size_t s = 0; s < n; ++s) {
        const Pt& q = pts[from_intrados ? s : n - 1 - s];
        if (q.closed) break;
        open_len += q.len;
        opening = std::max(opening, q.opening);
      }
    };
    double ol_in, op_in, ol_ex, op_ex;
    open_from(true, ol_in, op_in);    // open at the intrados: pivots about the extrados
    open_from(false, ol_ex, op_ex);   // open at the extrados: pivots about the intrados
    const bool from_in = ol_in >= ol_ex;
    const double ol = from_in ? ol_in : ol_ex, op = from_in ? op_in : op_ex;
    if (total <= 0 || ol / total < min_open_fraction || op < min_opening) continue;
    // The pivot: the closed end, the pair at the other face.
    const Pt& piv = from_in ? pts.back() : pts.front();
    raw.push_back({static_cast<int>(k), piv.x, piv.y, from_in ? "extrados" : "intrados", op, ol / total});
  }
  std::vector<Hinge> out;
  for (const Hinge& h : raw) {
    // out.back() is the last hinge found so far, so there is no hinge of the other face between the two.
    if (!out.empty() && out.back().face == h.face && h.joint - out.back().joint <= merge_within) {
      if (h.opening > out.back().opening) out.back() = h;
      continue;
    }
    out.push_back(h);
  }
  return out;
}

std::vector<Hinge> find_hinges(const Model& m, double min_open_fraction, double min_opening, int merge_within) {
  const std::vector<RingJoint> joints = ring_joints(m);
  const std::vector<JointFaceState> faces = joint_face_states(m, joints);
  return find_hinges(joints, faces, min_open_fraction, min_opening, merge_within);
}

}  // namespace archdem
