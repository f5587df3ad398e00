#pragma once
// Helpers shared by the verification problems.
#include <cmath>

#include "archdem/solver.hpp"
#include "archdem/synthetic.hpp"

namespace archdem::testing {

inline Index add_joint(Model& m, double kn, double ks, double phi, double c, double ft, double phi_res,
                       InterfaceKind kind = InterfaceKind::Generic) {
  JointMaterial j;
  j.kn = kn; j.ks = ks; j.friction_deg = phi; j.cohesion = c; j.tension = ft;
  j.friction_res_deg = phi_res; j.cohesion_res = 0; j.tension_res = 0;
  m.joint_materials.push_back(j);
  const Index id = static_cast<Index>(m.joint_materials.size() - 1);
  m.interface_joint[static_cast<int>(kind)] = id;
  return id;
}

// Net force exerted on block `b` by its contacts (N/m).
inline std::array<double, 2> contact_force_on_block(const Model& m, Index b) {
  std::array<double, 2> f{0, 0};
  const Contacts& c = m.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double tx = -c.ny[i], ty = c.nx[i];
    const double fx = c.fn[i] * c.nx[i] + c.fs[i] * tx, fy = c.fn[i] * c.ny[i] + c.fs[i] * ty;
    if (c.block_a[i] == b) { f[0] += fx; f[1] += fy; }
    if (c.block_b[i] == b) { f[0] -= fx; f[1] -= fy; }
  }
  return f;
}

inline GridpointGroup group_of(const std::string& name, std::vector<Index> gp) { return {name, std::move(gp)}; }

}  // namespace archdem::testing
