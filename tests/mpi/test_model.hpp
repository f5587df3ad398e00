#pragma once
// A small model built in code for the MPI tests: a fixed base, a stack of three deformable blocks on it,
// a single multi-zone block beside the stack, and a block dropped onto the multi-zone block from above
// the detection distance (so its contacts form during the run).
#include <array>
#include <string>
#include <vector>

#include "archdem/case.hpp"

namespace archdem::testing {

// Adds a w x h rectangle at (x, y) meshed by nx x ny cells, each split into two counter-clockwise
// triangles; gridpoints are the block's own. Returns the block index.
inline Index add_rect_block(Model& m, double x, double y, double w, double h, int nx, int ny, BlockKind kind) {
  Gridpoints& p = m.gp;
  const Index b = static_cast<Index>(m.blocks.size());
  const Index base = static_cast<Index>(p.size());
  p.resize(p.size() + static_cast<std::size_t>((nx + 1) * (ny + 1)));
  auto id = [&](int i, int j) { return base + j * (nx + 1) + i; };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const Index g = id(i, j);
      p.gid[g] = g;
      p.x[g] = p.x0[g] = x + w * i / nx;
      p.y[g] = p.y0[g] = y + h * j / ny;
      p.block[g] = b;
    }
  if (m.blocks.ring_offset.empty()) m.blocks.ring_offset.push_back(0);
  if (m.blocks.zone_offset.empty()) m.blocks.zone_offset.push_back(0);
  m.blocks.gid.push_back(b);
  m.blocks.kind.push_back(kind);
  m.blocks.material.push_back(0);
  // Counter-clockwise ring: bottom left to right, right side up, top right to left, left side down.
  for (int i = 0; i < nx; ++i) m.blocks.ring_gp.push_back(id(i, 0));
  for (int j = 0; j < ny; ++j) m.blocks.ring_gp.push_back(id(nx, j));
  for (int i = nx; i > 0; --i) m.blocks.ring_gp.push_back(id(i, ny));
  for (int j = ny; j > 0; --j) m.blocks.ring_gp.push_back(id(0, j));
  m.blocks.ring_offset.push_back(static_cast<Index>(m.blocks.ring_gp.size()));
  Zones& z = m.zones;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::array<std::array<Index, 3>, 2> tris{{{id(i, j), id(i + 1, j), id(i + 1, j + 1)},
                                                      {id(i, j), id(i + 1, j + 1), id(i, j + 1)}}};
      for (const auto& t : tris) {
        const Index e = static_cast<Index>(z.size());
        z.resize(z.size() + 1);
        z.gid[e] = e;
        z.gp[e] = t;
        z.material[e] = 0;
        z.block[e] = b;
        z.area0[e] = 0.5 * (w / nx) * (h / ny);
        m.blocks.zone_list.push_back(e);
      }
    }
  m.blocks.zone_offset.push_back(static_cast<Index>(m.blocks.zone_list.size()));
  return b;
}

inline CaseSpec stacked_blocks_case(std::int64_t settle_steps = 2500, std::int64_t load_steps = 400) {
  CaseSpec c;
  Model& m = c.model;
  m.name = "mpi-test";
  m.rounding = 0.005;
  m.width = 2.0;
  ZoneMaterial rock;
  rock.law = ZoneLaw::Elastic;
  rock.density = 2000;
  rock.young = 5e7;
  rock.poisson = 0.2;
  m.zone_materials = {rock};
  JointMaterial j;
  j.kn = 2e9;
  j.ks = 1e9;
  j.friction_deg = 30;
  m.joint_materials = {j};
  m.interface_joint = {0, 0, 0, 0, 0};
  const Index base = add_rect_block(m, 0.0, 0.0, 3.0, 0.3, 6, 1, BlockKind::Base);
  for (int k = 0; k < 3; ++k) add_rect_block(m, 0.2, 0.3 + 0.4 * k, 0.6, 0.4, 2, 2, BlockKind::Generic);
  add_rect_block(m, 1.4, 0.3, 1.2, 0.6, 6, 3, BlockKind::Generic);           // the multi-zone block
  add_rect_block(m, 1.7, 0.3 + 0.6 + 0.012, 0.4, 0.3, 2, 1, BlockKind::Generic);  // dropped from 12 mm
  (void)base;
  GridpointGroup fixed{"base", {}}, top{"top", {}}, dropped{"dropped", {}};
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    if (m.gp.block[i] == 0 && m.gp.y[i] < 1e-12) {
      m.gp.fix[i] = kFixXY;
      fixed.gp.push_back(static_cast<Index>(i));
    }
    if (m.gp.block[i] == 3 && m.gp.y[i] > 1.5 - 1e-9) top.gp.push_back(static_cast<Index>(i));
    if (m.gp.block[i] == 5) dropped.gp.push_back(static_cast<Index>(i));
  }
  c.groups = {fixed, top, dropped};
  c.params.damping = DampingKind::Adaptive;
  StageSpec settle;
  settle.name = "settle";
  settle.kind = StageKind::Equilibrium;
  settle.ratio_tolerance = 1e-12;  // run the whole budget: the test compares fixed step counts
  settle.max_steps = settle_steps;
  StageSpec load;
  load.name = "load";
  load.kind = StageKind::Loading;
  load.load_group = "top";
  load.velocity_y = -0.02;
  load.max_steps = load_steps;
  c.stages = {settle, load};
  c.histories = {{"base_reaction_y", HistoryKind::GroupReactionY, "base", -1},
                 {"top_load_y", HistoryKind::GroupReactionY, "top", -1},
                 {"top_uy", HistoryKind::GroupDisplacementY, "top", -1},
                 {"dropped_uy", HistoryKind::GroupDisplacementY, "dropped", -1},
                 {"dropped_corner_uy", HistoryKind::GridpointUy, "", dropped.gp.front()},
                 {"ratio", HistoryKind::UnbalancedRatio, "", -1}};
  c.history_interval = 10;
  return c;
}

}  // namespace archdem::testing
