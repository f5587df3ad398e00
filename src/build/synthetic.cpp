#include "archdem/synthetic.hpp"

#include <cmath>

namespace archdem {

Index add_quad_block(Model& m, const std::array<std::array<double, 2>, 4>& c, int nx, int ny,
                     BlockKind kind, Index material) {
  Gridpoints& p = m.gp;
  Zones& z = m.zones;
  Blocks& b = m.blocks;
  const Index block = static_cast<Index>(b.kind.size());
  if (b.ring_offset.empty()) b.ring_offset.push_back(0);
  if (b.zone_offset.empty()) b.zone_offset.push_back(0);
  const Index base = static_cast<Index>(p.size());
  p.resize(p.size() + static_cast<std::size_t>((nx + 1) * (ny + 1)));
  auto id = [&](int i, int j) { return base + j * (nx + 1) + i; };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double s = double(i) / nx, t = double(j) / ny;
      const double x = (1 - s) * (1 - t) * c[0][0] + s * (1 - t) * c[1][0] + s * t * c[2][0] + (1 - s) * t * c[3][0];
      const double y = (1 - s) * (1 - t) * c[0][1] + s * (1 - t) * c[1][1] + s * t * c[2][1] + (1 - s) * t * c[3][1];
      const Index g = id(i, j);
      p.gid[g] = g;
      p.x[g] = p.x0[g] = x;
      p.y[g] = p.y0[g] = y;
      p.block[g] = block;
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      // Alternate the diagonal so the mesh has no preferred direction.
      const bool flip = (i + j) % 2 == 1;
      std::array<std::array<Index, 3>, 2> tri;
      if (!flip) tri = {{{id(i, j), id(i + 1, j), id(i + 1, j + 1)}, {id(i, j), id(i + 1, j + 1), id(i, j + 1)}}};
      else tri = {{{id(i, j), id(i + 1, j), id(i, j + 1)}, {id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)}}};
      for (const auto& t : tri) {
        const Index e = static_cast<Index>(z.size());
        z.resize(z.size() + 1);
        z.gid[e] = e;
        z.gp[e] = t;
        z.material[e] = material;
        z.block[e] = block;
        const double ax = p.x[t[1]] - p.x[t[0]], ay = p.y[t[1]] - p.y[t[0]];
        const double bx = p.x[t[2]] - p.x[t[0]], by = p.y[t[2]] - p.y[t[0]];
        z.area0[e] = 0.5 * (ax * by - ay * bx);
        b.zone_list.push_back(e);
      }
    }
  // Counter-clockwise boundary ring: bottom, right, top, left.
  for (int i = 0; i < nx; ++i) b.ring_gp.push_back(id(i, 0));
  for (int j = 0; j < ny; ++j) b.ring_gp.push_back(id(nx, j));
  for (int i = nx; i > 0; --i) b.ring_gp.push_back(id(i, ny));
  for (int j = ny; j > 0; --j) b.ring_gp.push_back(id(0, j));
  b.ring_offset.push_back(static_cast<Index>(b.ring_gp.size()));
  b.zone_offset.push_back(static_cast<Index>(b.zone_list.size()));
  b.gid.push_back(block);
  b.kind.push_back(kind);
  b.material.push_back(material);
  return block;
}

void add_semicircular_arch(Model& m, double ri, double re, int n, Index material, bool fix_springings) {
  constexpr double pi = 3.14159265358979323846;
  for (int k = 0; k < n; ++k) {
    const double a0 = pi * k / n, a1 = pi * (k + 1) / n;
    add_quad_block(m, {{{ri * std::cos(a0), ri * std::sin(a0)}, {re * std::cos(a0), re * std::sin(a0)},
                        {re * std::cos(a1), re * std::sin(a1)}, {ri * std::cos(a1), ri * std::sin(a1)}}},
                   2, 2, BlockKind::Voussoir, material);
  }
  for (double sgn : {1.0, -1.0}) {
    const double x0 = sgn > 0 ? ri - 0.2 : -re - 0.2, x1 = sgn > 0 ? re + 0.2 : -ri + 0.2;
    const Index b = add_rect_block(m, x0, -0.4, x1, 0.0, 4, 2, BlockKind::Abutment, material);
    if (fix_springings)
      for (Index g : block_gridpoints(m, b, [](double, double) { return true; })) m.gp.fix[g] = kFixXY;
  }
}

void add_masonry_materials(Model& m) {
  m.zone_materials.push_back({ZoneLaw::Elastic, 2000.0, 4.14e9, 0.3});
  JointMaterial mortar;
  mortar.kn = 35e9; mortar.ks = 7e9; mortar.friction_deg = 30; mortar.cohesion = 0.05e6;
  mortar.tension = 0.05e6; mortar.friction_res_deg = 30;
  m.joint_materials.push_back(mortar);
  m.interface_joint[static_cast<int>(InterfaceKind::Mortar)] = static_cast<Index>(m.joint_materials.size() - 1);
}

CaseSpec brick_wall_case(int nx, int ny, int mx, int my) {
  CaseSpec c;
  Model& m = c.model;
  m.name = "brick-wall";
  const double bw = 0.215, bh = 0.065;  // brick, m
  add_masonry_materials(m);
  m.rounding = 0.005;
  const double wall = nx * bw;
  const Index base = add_rect_block(m, -0.2, -0.2, wall + 0.2, 0.0, 2 * mx, my, BlockKind::Base, 0);
  for (Index g : block_gridpoints(m, base, [](double, double) { return true; })) m.gp.fix[g] = kFixXY;
  for (int j = 0; j < ny; ++j) {
    const double off = (j % 2) ? -0.5 * bw : 0.0;
    for (int i = 0; i < nx + (j % 2); ++i) {
      const double x0 = std::max(0.0, off + i * bw), x1 = std::min(wall, off + (i + 1) * bw);
      if (x1 - x0 < 0.25 * bw) continue;
      add_rect_block(m, x0, j * bh, x1, (j + 1) * bh, mx, my, BlockKind::Voussoir, 0);
    }
  }
  StageSpec g;
  g.name = "gravity";
  g.max_steps = 1000000;
  c.stages.push_back(g);
  return c;
}

}  // namespace archdem
