// Hinge detection from joint opening along the ring (summary.json "hinges", validation figures).
#include "archdem/hinges.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace archdem {

std::vector<RingJoint> ring_joints(const Model& m) {
  std::map<std::pair<Index, Index>, RingJoint> by_pair;
  const Contacts& c = m.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Index a = c.block_a[i], b = c.block_b[i];
    const bool va = m.blocks.kind[a] == BlockKind::Voussoir, vb = m.blocks.kind[b] == BlockKind::Voussoir;
    if (!va && !vb) continue;
    const bool ring_pair = (va && vb) || (va && (m.blocks.kind[b] == BlockKind::Abutment || m.blocks.kind[b] == BlockKind::Base)) ||
                           (vb && (m.blocks.kind[a] == BlockKind::Abutment || m.blocks.kind[a] == BlockKind::Base));
    if (!ring_pair) continue;
    const auto key = std::make_pair(std::min(a, b), std::max(a, b));
    RingJoint& j = by_pair[key];
    j.block_lo = key.first;
    j.block_hi = key.second;
    j.contacts.push_back(static_cast<Index>(i));
  }
  // Order along the ring: by the voussoir's position in block order; a springing joint takes the
  // place before the first voussoir or after the last.
  std::vector<Index> vous;
  for (std::size_t b = 0; b < m.blocks.size(); ++b)
    if (m.blocks.kind[b] == BlockKind::Voussoir) vous.push_back(static_cast<Index>(b));
  std::map<Index, int> rank;
  for (std::size_t k = 0; k < vous.size(); ++k) rank[vous[k]] = static_cast<int>(k);
  auto order = [&](const RingJoint& j) {
    const bool lo_v = rank.count(j.block_lo), hi_v = rank.count(j.block_hi);
    if (lo_v && hi_v) return 2.0 * std::max(rank[j.block_lo], rank[j.block_hi]);
    const int r = lo_v ? rank[j.block_lo] : rank[j.block_hi];
    return r == 0 ? -1.0 : 2.0 * r + 1.0;  // left springing first, right springing last
  };
  std::vector<RingJoint> out;
  for (auto& [k, j] : by_pair) out.push_back(std::move(j));
  std::stable_sort(out.begin(), out.end(), [&](const RingJoint& p, const RingJoint& q) { return order(p) < order(q); });
  return out;
}

std::vector<Hinge> find_hinges(const Model& m, double min_open_fraction, double min_opening, int merge_within) {
  const std::vector<RingJoint> joints = ring_joints(m);
  const Contacts& c = m.contacts;
  const Gridpoints& p = m.gp;
  if (joints.size() < 2) return {};
  // Centre of curvature: least-squares intersection of the joint lines (joints of an arch are radial),
  // so the intrados end of a joint is the end nearer the centre, whatever the arch shape.
  std::vector<std::array<double, 4>> lines;  // point + unit direction along the joint
  for (const RingJoint& j : joints) {
    double mx = 0, my = 0, sxx = 0, sxy = 0, syy = 0;
    const double n = double(j.contacts.size());
    for (Index i : j.contacts) { mx += p.x[c.corner[i]] / n; my += p.y[c.corner[i]] / n; }
    for (Index i : j.contacts) {
      const double dx = p.x[c.corner[i]] - mx, dy = p.y[c.corner[i]] - my;
      sxx += dx * dx; sxy += dx * dy; syy += dy * dy;
    }
    const double th = 0.5 * std::atan2(2 * sxy, sxx - syy);  // principal direction of the points
    lines.push_back({mx, my, std::cos(th), std::sin(th)});
  }
  double a11 = 0, a12 = 0, a22 = 0, b1 = 0, b2 = 0;
  for (const auto& l : lines) {  // minimise sum of squared distances to the lines: (I - d d^T)(C - P) = 0
    const double q11 = 1 - l[2] * l[2], q12 = -l[2] * l[3], q22 = 1 - l[3] * l[3];
    a11 += q11; a12 += q12; a22 += q22;
    b1 += q11 * l[0] + q12 * l[1];
    b2 += q12 * l[0] + q22 * l[1];
  }
  const double det = a11 * a22 - a12 * a12;
  if (std::abs(det) < 1e-12) return {};
  const double cx = (a22 * b1 - a12 * b2) / det, cy = (a11 * b2 - a12 * b1) / det;

  std::vector<Hinge> raw;
  for (std::size_t k = 0; k < joints.size(); ++k) {
    const RingJoint& j = joints[k];
    struct Pt { double r, len, x, y, opening; bool closed; };
    std::vector<Pt> pts;
    double total = 0;
    for (Index i : j.contacts) {
      const double x = p.x[c.corner[i]], y = p.y[c.corner[i]];
      pts.push_back({std::hypot(x - cx, y - cy), c.length[i], x, y, c.gap[i] - c.gap_ref[i], c.fn[i] > 0});
      total += c.length[i];
    }
    std::sort(pts.begin(), pts.end(), [](const Pt& a, const Pt& b) { return a.r < b.r; });
    // Open length from each face, up to the first contact in compression.
    auto open_from = [&](bool from_intrados, double& open_len, double& opening, const Pt*& pivot) {
      open_len = 0; opening = 0; pivot = nullptr;
      const int n = static_cast<int>(pts.size());
      for (int s = 0; s < n; ++s) {
        const Pt& q = pts[from_intrados ? s : n - 1 - s];
        if (q.closed) { pivot = &q; break; }
        open_len += q.len;
        opening = std::max(opening, q.opening);
      }
    };
    double ol_in, op_in, ol_ex, op_ex;
    const Pt *pv_in, *pv_ex;
    open_from(true, ol_in, op_in, pv_in);    // open at the intrados: pivots about the extrados
    open_from(false, ol_ex, op_ex, pv_ex);   // open at the extrados: pivots about the intrados
    const bool from_in = ol_in >= ol_ex;
    const double ol = from_in ? ol_in : ol_ex, op = from_in ? op_in : op_ex;
    if (total <= 0 || ol / total < min_open_fraction || op < min_opening) continue;
    // The pivot: the closed end, i.e. the last contact in compression at the other face.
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

}  // namespace archdem
