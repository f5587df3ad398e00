// Verification 8: a semicircular voussoir arch (t/R = 0.2, about twice Heyman's minimum 0.107) of stiff
// deformable blocks on fixed springings reaches equilibrium under self-weight with every joint in
// compression: no contact fails in tension or slips, and each joint's resultant is compressive.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "support.hpp"

using namespace archdem;
using namespace archdem::testing;

TEST(Verification, VoussoirArchSelfWeightEquilibrium) {
  CaseSpec c;
  Model& m = c.model;
  m.rounding = 0.004;
  m.zone_materials.push_back({ZoneLaw::Elastic, 2000.0, 4.14e9, 0.3});
  add_joint(m, 35e9, 7e9, 30.0, 0.05e6, 0.05e6, 30.0, InterfaceKind::Mortar);
  const double R = 2.0, t = 0.4, ri = R - t / 2, re = R + t / 2;
  const int n = 16;
  add_semicircular_arch(m, ri, re, n, 0, /*fix_springings=*/true);  // springings fixed under both ends
  StageSpec eq;
  eq.name = "gravity";
  eq.ratio_tolerance = 1e-5;
  eq.max_steps = 500000;
  SerialCommunicator comm;
  Solver solver(c, comm);
  const StageResult r = solver.run_stage(eq);
  ASSERT_TRUE(r.reached) << "ratio " << r.final_ratio << " after " << r.steps << " steps";
  std::map<std::pair<Index, Index>, double> joint_force;
  for (std::size_t i = 0; i < m.contacts.size(); ++i) {
    EXPECT_FALSE(m.contacts.state[i] & (kContactTension | kContactSlipPast)) << "contact " << i << " blocks " << m.contacts.block_a[i] << "-" << m.contacts.block_b[i] << " state " << int(m.contacts.state[i]) << " fn " << m.contacts.fn[i] << " fs " << m.contacts.fs[i] << " L " << m.contacts.length[i] << " gap " << m.contacts.gap[i] << " steps " << r.steps;
    const Index a = std::min(m.contacts.block_a[i], m.contacts.block_b[i]);
    const Index b = std::max(m.contacts.block_a[i], m.contacts.block_b[i]);
    joint_force[{a, b}] += m.contacts.fn[i];
  }
  EXPECT_EQ(joint_force.size(), static_cast<std::size_t>(n + 1));  // 15 mortar joints + 2 springings
  for (const auto& [pair, f] : joint_force) EXPECT_GT(f, 0.0) << pair.first << "-" << pair.second;
  // Vertical reactions carry the weight of the ring (16 straight-sided voussoirs: area
  // n/2 (re^2 - ri^2) sin(pi/n)) and of the fixed springing blocks (0.8 m x 0.4 m each).
  double ry = 0;
  for (std::size_t i = 0; i < m.gp.size(); ++i) ry += m.gp.ry[i];
  const double weight = 2000.0 * 9.81 * (n / 2.0 * (re * re - ri * ri) * std::sin(kPi / n) + 2 * 0.8 * 0.4);
  EXPECT_NEAR(ry, weight, 1e-3 * weight);
}
