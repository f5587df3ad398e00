#pragma once
// Zone-free blocks for the contact detection tests: detection reads only the blocks' boundary rings.
#include <array>
#include <cstddef>
#include <vector>

#include "archdem/model.hpp"

namespace archdem::testing {

using Pt = std::array<double, 2>;

// A model with no blocks yet, rounding d and one stiff generic joint (kn = ks = 1e9 Pa/m).
inline Model empty_model(double d) {
  Model m;
  m.rounding = d;
  JointMaterial j;
  j.kn = 1e9;
  j.ks = 1e9;
  m.joint_materials.push_back(j);
  m.interface_joint[static_cast<int>(InterfaceKind::Generic)] = 0;
  m.blocks.ring_offset.push_back(0);
  m.blocks.zone_offset.push_back(0);
  return m;
}

// Appends a block whose counter-clockwise boundary gridpoints are `ring`; gid == index.
inline Index add_block(Model& m, const std::vector<Pt>& ring, BlockKind kind = BlockKind::Generic) {
  const Index b = static_cast<Index>(m.blocks.size());
  const std::size_t n0 = m.gp.size();
  m.gp.resize(n0 + ring.size());
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const std::size_t g = n0 + i;
    m.gp.gid[g] = static_cast<GlobalId>(g);
    m.gp.x[g] = m.gp.x0[g] = ring[i][0];
    m.gp.y[g] = m.gp.y0[g] = ring[i][1];
    m.gp.block[g] = b;
    m.blocks.ring_gp.push_back(static_cast<Index>(g));
  }
  m.blocks.gid.push_back(b);
  m.blocks.kind.push_back(kind);
  m.blocks.material.push_back(0);
  m.blocks.ring_offset.push_back(static_cast<Index>(m.blocks.ring_gp.size()));
  m.blocks.zone_offset.push_back(0);
  return b;
}

}  // namespace archdem::testing
