#pragma once
// Two meshed elastic blocks pressed together along one straight joint, for assembly-level checks of a
// joint's stiffness against closed forms: a base block (fixed, or on rollers at its bottom) and a top
// block of width L resting on it along y = 0, loaded on its top face (or along the joint row).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "support.hpp"

namespace archdem::testing {

struct JointAssemblySpec {
  double L = 1.0;              // joint length, m (top block from x = 0 to L)
  double top_height = 0.2, base_height = 0.2;  // m
  int top_nx = 8, top_ny = 2;  // zones of the top block along and across the joint
  // The base spans [-overhang, L + overhang] with base_nx zones along it (0: matched ends, corners of
  // both blocks meet at the ends of the joint).
  double overhang = 0.0;
  int base_nx = 8, base_ny = 2;
  double young = 1e11, poisson = 0.0, density = 2000.0;
  double kn = 1e9, ks = 1e9;   // Pa/m
  double rounding = 0.002;     // d, m
  bool base_fixed = true;      // false: base on rollers at its bottom, x fixed at its bottom centre
  // Second top block: the top is split at x = split (0 < split < L) into two blocks side by side, so
  // the joint has a T-junction (three blocks meet) at x = split. 0: one top block.
  double split = 0.0;
  // Lean of the blocks' sides at the ends of the joint, rad: > 0 turns both blocks' corners there
  // obtuse (90 deg + lean; 30 deg gives the 120 deg corners of a regular Voronoi junction), < 0 acute.
  double side_lean = 0.0;
};

struct JointAssembly {
  CaseSpec c;
  std::vector<Index> top_blocks;
  Index base = -1;
  std::vector<Index> top_face;    // top face of the top block(s), sorted by x
  std::vector<Index> joint_row;   // the top block(s)' gridpoints on y = 0, sorted by x
  std::vector<Index> base_row;    // the base's gridpoints on y = 0, sorted by x
};

inline void sort_by_x(const Model& m, std::vector<Index>& g) {
  std::sort(g.begin(), g.end(), [&](Index a, Index b) {
    return m.gp.x0[a] != m.gp.x0[b] ? m.gp.x0[a] < m.gp.x0[b] : a < b;
  });
}

inline JointAssembly make_joint_assembly(const JointAssemblySpec& s) {
  JointAssembly j;
  Model& m = j.c.model;
  m.gravity_y = 0.0;  // the applied loads only
  m.rounding = s.rounding;
  m.zone_materials.push_back({ZoneLaw::Elastic, s.density, s.young, s.poisson});
  // Strong bond: the joint stays elastic (no slip, no opening) under the loads of these tests.
  add_joint(m, s.kn, s.ks, 45.0, 1e12, 1e12, 45.0);
  const double top_out = s.top_height * std::tan(s.side_lean), base_out = s.base_height * std::tan(s.side_lean);
  const double b0 = -s.overhang, b1 = s.L + s.overhang;
  j.base = add_quad_block(m, {{{b0 - base_out, -s.base_height}, {b1 + base_out, -s.base_height}, {b1, 0}, {b0, 0}}},
                          s.base_nx, s.base_ny, BlockKind::Generic, 0);
  auto add_top = [&](double x0, double x1, double out0, double out1, int nx) {
    j.top_blocks.push_back(add_quad_block(m, {{{x0, 0}, {x1, 0}, {x1 + out1, s.top_height}, {x0 - out0, s.top_height}}},
                                          nx, s.top_ny, BlockKind::Generic, 0));
  };
  if (s.split > 0) {
    const int left_nx = static_cast<int>(std::lround(s.top_nx * s.split / s.L));
    add_top(0, s.split, top_out, 0, left_nx);
    add_top(s.split, s.L, 0, top_out, s.top_nx - left_nx);
  } else {
    add_top(0, s.L, top_out, top_out, s.top_nx);
  }
  const double eps = 1e-9;
  if (s.base_fixed) {
    for (Index g : block_gridpoints(m, j.base, [](double, double) { return true; })) m.gp.fix[g] = kFixXY;
  } else {
    for (Index g : block_gridpoints(m, j.base, [&](double, double y) { return y < -s.base_height + eps; }))
      m.gp.fix[g] = std::abs(m.gp.x0[g] - 0.5 * s.L) < eps ? kFixXY : kFixY;
  }
  for (Index b : j.top_blocks) {
    for (Index g : block_gridpoints(m, b, [&](double, double y) { return y > s.top_height - eps; })) j.top_face.push_back(g);
    for (Index g : block_gridpoints(m, b, [&](double, double y) { return y < eps; })) j.joint_row.push_back(g);
  }
  j.base_row = block_gridpoints(m, j.base, [&](double, double y) { return y > -eps; });
  sort_by_x(m, j.top_face);
  sort_by_x(m, j.joint_row);
  sort_by_x(m, j.base_row);
  j.c.params.damping = DampingKind::Local;  // quasi-static: the static state only is measured
  StageSpec eq;
  eq.name = "equilibrium";
  eq.ratio_tolerance = 1e-9;
  eq.max_steps = 2000000;
  j.c.stages.push_back(eq);
  return j;
}

// Consistent nodal loads of a traction (tx, ty)(x) varying linearly between gridpoints of `face`
// (sorted by x; gridpoints at the same x, the corners of two blocks side by side, share their point's
// load): fy = -p(x) with p linear, resultant N (compression) at x = xc + e; fx = t uniform.
inline void add_face_load(Model& m, const std::vector<Index>& face, double N, double e, double t) {
  const double x0 = m.gp.x0[face.front()], x1 = m.gp.x0[face.back()];
  const double L = x1 - x0, xc = 0.5 * (x0 + x1);
  auto p = [&](double x) { return N / L * (1.0 + 12.0 * e * (x - xc) / (L * L)); };
  for (std::size_t k = 0; k + 1 < face.size(); ++k) {
    const Index a = face[k], b = face[k + 1];
    const double h = m.gp.x0[b] - m.gp.x0[a];
    if (h <= 0) continue;  // two blocks' corners at one point: the segment is empty
    const double pa = p(m.gp.x0[a]), pb = p(m.gp.x0[b]);
    m.gp.fy_load[a] -= h * (2 * pa + pb) / 6.0;
    m.gp.fy_load[b] -= h * (pa + 2 * pb) / 6.0;
    m.gp.fx_load[a] += 0.5 * h * t;
    m.gp.fx_load[b] += 0.5 * h * t;
  }
}

// A uniform tangential traction t (N/m per m of joint, +x) on the gridpoints of `row` (sorted by x),
// by tributary length: a shear load along the joint line itself, which puts no moment on the joint.
inline void add_row_shear(Model& m, const std::vector<Index>& row, double t) {
  for (std::size_t k = 0; k + 1 < row.size(); ++k) {
    const double h = m.gp.x0[row[k + 1]] - m.gp.x0[row[k]];
    m.gp.fx_load[row[k]] += 0.5 * h * t;
    m.gp.fx_load[row[k + 1]] += 0.5 * h * t;
  }
}

// What the joint carries and how it moves, at the current state.
struct JointResponse {
  double normal = 0, shear = 0;    // resultant of the contact forces on the top block(s), N/m (n = +y)
  double moment = 0;               // of the normal forces about x = xm (contact at its corner gridpoint), N
  double length = 0;               // sum of the joint contacts' lengths, m
  double closure = 0;              // mean relative normal displacement across the joint, m (closing > 0)
  double slope = 0;                // least-squares slope of the relative normal displacement, rad
  double slip = 0;                 // mean relative tangential displacement (top - base), m
  double second_moment = 0;        // sum over joint contacts of length (x - xm)^2, m^3
  std::size_t contacts = 0;
};

// The base's displacement (component uy or ux) at x along its top row, linear between gridpoints.
inline double base_row_displacement(const Model& m, const std::vector<Index>& row, double x, bool vertical) {
  const auto& u = vertical ? m.gp.uy : m.gp.ux;
  for (std::size_t k = 0; k + 1 < row.size(); ++k) {
    const double xa = m.gp.x0[row[k]], xb = m.gp.x0[row[k + 1]];
    if (x >= xa - 1e-12 && x <= xb + 1e-12) {
      const double s = xb > xa ? (x - xa) / (xb - xa) : 0.0;
      return (1 - s) * u[row[k]] + s * u[row[k + 1]];
    }
  }
  ADD_FAILURE() << "x = " << x << " not over the base";
  return 0.0;
}

inline JointResponse measure_joint(const JointAssembly& j, double xm) {
  const Model& m = j.c.model;
  JointResponse r;
  for (Index b : j.top_blocks) {
    const auto f = contact_force_on_block(m, b);
    r.shear += f[0];
    r.normal += f[1];
  }
  const Contacts& c = m.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.block_a[i] != j.base && c.block_b[i] != j.base) continue;  // not on the base joint
    const double x = m.gp.x[c.corner[i]];
    r.moment += c.fn[i] * (x - xm);
    r.length += c.length[i];
    r.second_moment += c.length[i] * (x - xm) * (x - xm);
    ++r.contacts;
  }
  // Relative displacements at the top blocks' joint-row gridpoints, weighted by tributary length.
  const auto& row = j.joint_row;
  double wsum = 0, sx = 0, sxx = 0, sd = 0, sxd = 0;
  for (std::size_t k = 0; k < row.size(); ++k) {
    const double x = m.gp.x0[row[k]];
    const double left = k > 0 ? x - m.gp.x0[row[k - 1]] : 0.0;
    const double right = k + 1 < row.size() ? m.gp.x0[row[k + 1]] - x : 0.0;
    const double w = 0.5 * (left + right);
    const double dn = -(m.gp.uy[row[k]] - base_row_displacement(m, j.base_row, x, true));
    const double ds = m.gp.ux[row[k]] - base_row_displacement(m, j.base_row, x, false);
    wsum += w;
    r.closure += w * dn;
    r.slip += w * ds;
    sx += x; sxx += x * x; sd += dn; sxd += x * dn;
  }
  r.closure /= wsum;
  r.slip /= wsum;
  const double n = static_cast<double>(row.size());
  // Closing grows with x for a resultant at e > 0: the slope of the closure.
  r.slope = (n * sxd - sx * sd) / (n * sxx - sx * sx);
  return r;
}

// One line per joint contact: where it is, what it is, what it carries.
inline void print_joint_contacts(const JointAssembly& j) {
  const Model& m = j.c.model;
  const Contacts& c = m.contacts;
  std::printf("  %4s %6s %3s %3s %9s %5s %10s %11s %12s %12s %5s %6s %8s %8s %11s\n", "i", "corner", "A", "B", "x", "type",
              "length", "gap_ref", "overlap", "fn", "state", "twin", "nx", "ny", "gap");
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.block_a[i] != j.base && c.block_b[i] != j.base) continue;
    std::printf("  %4zu %6d %3d %3d %9.5f %5s %10.6f %11.3e %12.5e %12.5e %5d %6lld %8.5f %8.5f %11.4e\n", i, c.corner[i], c.block_a[i],
                c.block_b[i], m.gp.x[c.corner[i]], c.type[i] == ContactType::CornerEdge ? "CE" : "CC", c.length[i],
                c.gap_ref[i], c.gap_ref[i] - c.gap[i], c.fn[i], int(c.state[i]), static_cast<long long>(c.twin[i]), c.nx[i], c.ny[i], c.gap[i]);
  }
}

}  // namespace archdem::testing
