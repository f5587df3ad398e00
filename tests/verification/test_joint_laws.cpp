// Verification 3 (direct shear of a joint under constant normal stress) and 4 (tension), on the full
// engine: two deformable blocks, point contacts from detection, the Coulomb-slip law, dynamic relaxation.
#include <gtest/gtest.h>

#include "support.hpp"

using namespace archdem;
using namespace archdem::testing;

namespace {
// A 1 m x 0.2 m block on a fixed 2 m base; the bottom row of the upper block is the "shear box" group.
struct ShearBox {
  CaseSpec c;
  Index top = -1, base = -1;
  std::vector<Index> bottom_row;
};

ShearBox make_box(double sigma_n, double c_coh, double phi, double ft, double phi_res) {
  ShearBox s;
  Model& m = s.c.model;
  m.gravity_y = 0.0;  // pure joint test: the normal stress is the applied one
  m.rounding = 0.002;
  // Nearly rigid blocks (E / H = 5e12 Pa/m against kn = 1e9 Pa/m): the normal stress on the joint is
  // uniform to 1e-5, so all contacts reach their strength in the same step. With softer blocks the
  // slightly non-uniform normal stress lets some contacts slip (and lose cohesion) a few steps before
  // the others, and the peak falls short of c + sn tan(phi) by a share of the cohesion.
  m.zone_materials.push_back({ZoneLaw::Elastic, 2000.0, 1e12, 0.2});
  add_joint(m, 1e9, 1e9, phi, c_coh, ft, phi_res);
  s.base = add_rect_block(m, -0.5, -0.2, 1.5, 0.0, 16, 2, BlockKind::Generic, 0);
  s.top = add_rect_block(m, 0.0, 0.0, 1.0, 0.2, 8, 2, BlockKind::Generic, 0);
  for (Index g : block_gridpoints(m, s.base, [](double, double) { return true; })) m.gp.fix[g] = kFixXY;
  // Normal stress as nodal loads on the top face, by tributary length (h = 0.125 m).
  for (Index g : block_gridpoints(m, s.top, [](double, double y) { return y > 0.2 - 1e-9; })) {
    const double x = m.gp.x0[g];
    const double trib = (x < 1e-9 || x > 1.0 - 1e-9) ? 0.0625 : 0.125;
    m.gp.fy_load[g] = -sigma_n * trib;
  }
  s.bottom_row = block_gridpoints(m, s.top, [](double, double y) { return y < 1e-9; });
  s.c.groups.push_back(group_of("shear_box", s.bottom_row));
  s.c.params.damping = DampingKind::Local;  // quasi-static joint test
  StageSpec eq;
  eq.name = "consolidation";
  eq.ratio_tolerance = 1e-6;
  eq.max_steps = 200000;
  s.c.stages.push_back(eq);
  return s;
}

// One step of the shear box's bottom row driven at (vx, vy), m/s: the tests run it step by step and
// read the joint's forces in between.
StageSpec box_step(const char* name, double vx, double vy) {
  StageSpec st;
  st.name = name;
  st.kind = StageKind::Loading;
  st.load_group = "shear_box";
  st.velocity_x = vx;
  st.velocity_y = vy;
  st.max_steps = 1;
  return st;
}
}  // namespace

TEST(Verification, DirectShearPeakAndResidual) {
  const double sn = 100e3, c = 20e3, phi = 30.0, phi_res = 20.0;
  ShearBox box = make_box(sn, c, phi, 0.0, phi_res);
  SerialCommunicator comm;
  Solver solver(box.c, comm);
  ASSERT_TRUE(solver.run_stage(box.c.stages[0]).reached);
  // Normal force carried by the joint equals the applied load (equilibrium of the upper block).
  EXPECT_NEAR(contact_force_on_block(box.c.model, box.top)[1], sn * 1.0, 1e-4 * sn);
  const StageSpec shear = box_step("shear", 1e-3, 0.0);
  double peak = 0, last = 0;
  // Shear to 0.4 mm: peak at us = tau/ks ~ 0.08 mm, then steady residual sliding.
  const double umax = 4e-4;
  while (box.c.model.gp.ux[box.bottom_row[0]] < umax) {
    solver.run_stage(shear);
    last = -contact_force_on_block(box.c.model, box.top)[0];
    peak = std::max(peak, last);
  }
  // Tolerance 0.5%: the peak is reached within one step's shear increment (ks v dt L ~ 1e-3 of the peak).
  const double tan_phi = std::tan(deg2rad(phi)), tan_res = std::tan(deg2rad(phi_res));
  EXPECT_NEAR(peak, (c + sn * tan_phi) * 1.0, 0.005 * (c + sn * tan_phi));
  EXPECT_NEAR(last, sn * tan_res * 1.0, 0.005 * sn * tan_res);
  for (std::size_t i = 0; i < box.c.model.contacts.size(); ++i)
    if (box.c.model.contacts.fn[i] > 0) EXPECT_TRUE(box.c.model.contacts.state[i] & kContactSlipPast);
}

TEST(Verification, TensionOpensAtStrengthAndCarriesNothingAfter) {
  const double ft = 50e3;
  ShearBox box = make_box(0.0, 1e6, 30.0, ft, 30.0);
  SerialCommunicator comm;
  Solver solver(box.c, comm);
  const StageSpec pull = box_step("pull", 0.0, 1e-3);
  double peak = 0, last = 1;
  while (box.c.model.gp.uy[box.bottom_row[0]] < 2e-4) {  // elastic limit at ft / kn = 5e-5 m
    solver.run_stage(pull);
    last = -contact_force_on_block(box.c.model, box.top)[1];
    peak = std::max(peak, last);
  }
  // The peak tensile force is ft * joint length, within one step's increment (kn v dt L << 0.5%).
  EXPECT_NEAR(peak, ft * 1.0, 0.005 * ft);
  EXPECT_NEAR(last, 0.0, 1e-9 * ft);
  std::size_t opened = 0;
  for (std::size_t i = 0; i < box.c.model.contacts.size(); ++i) {
    EXPECT_EQ(box.c.model.contacts.fn[i], 0.0);
    opened += (box.c.model.contacts.state[i] & kContactTension) ? 1 : 0;
  }
  EXPECT_GT(opened, 0u);
}

// The energy budget of the joint (docs/theory.md, "Energy") in steady residual sliding: over a further
// slip du, Coulomb friction dissipates sigma_n tan(phi_res) L du, all of it supplied by the prescribed
// velocity of the shear box (the boundary work). Tolerance 0.5 % of that, as for the forces above (one
// step's shear increment). Between re-detections the contacts' budget closes, work absorbed = change of
// stored energy + slip, to 1e-6 of the dissipation: every contact slides throughout, and the law's
// trapezoidal dissipation is the work its force does. (A re-detection changes contact lengths and so
// the stored energy without work: the budget's "generated" energy, reported, not asserted here.)
TEST(Verification, DirectShearSlipDissipatesFrictionTimesSlip) {
  const double sn = 100e3, c = 20e3, phi = 30.0, phi_res = 20.0;
  ShearBox box = make_box(sn, c, phi, 0.0, phi_res);
  SerialCommunicator comm;
  Solver solver(box.c, comm);
  ASSERT_TRUE(solver.run_stage(box.c.stages[0]).reached);
  const StageSpec shear = box_step("shear", 1e-3, 0.0);
  struct Budget {
    double u, slip, release, boundary, work, stored;
    std::int64_t remaps;
  };
  auto budget = [&] {
    solver.flush_energy();
    double stored = 0;
    for (std::size_t i = 0; i < box.c.model.contacts.size(); ++i) stored += contact_strain_energy(box.c.model, i);
    return Budget{box.c.model.gp.ux[box.bottom_row[0]], solver.energy_total(kEnergyContactSlip),
                  solver.energy_total(kEnergyContactRelease),
                  solver.energy_total(kEnergyBoundaryWork), solver.energy_total(kEnergyContactWork), stored,
                  solver.remaps()};
  };
  auto generated = [](const Budget& x, const Budget& y) {
    return (y.stored - x.stored) + (y.slip - x.slip) + (y.release - x.release) - (y.work - x.work);
  };
  while (box.c.model.gp.ux[box.bottom_row[0]] < 2e-4) solver.run_stage(shear);
  const Budget a = budget();
  Budget last = a, before_remap = a;
  while (box.c.model.gp.ux[box.bottom_row[0]] < 4e-4) {
    solver.run_stage(shear);
    const Budget now = budget();
    if (now.remaps == a.remaps) before_remap = now;
    last = now;
  }
  const double friction = sn * std::tan(deg2rad(phi_res)) * 1.0;
  const double expected = friction * (last.u - a.u);
  EXPECT_NEAR(last.slip - a.slip, expected, 0.005 * expected);
  EXPECT_NEAR(last.boundary - a.boundary, expected, 0.005 * expected);
  ASSERT_GT(before_remap.u - a.u, 0.25 * (last.u - a.u));  // a stretch without re-detection to check on
  EXPECT_NEAR(generated(a, before_remap), 0.0, 1e-6 * friction * (before_remap.u - a.u));
  std::printf("re-detections %lld; slip %.9g (expected %.9g), boundary work %.9g; generated %.3g before the "
              "re-detection, %.3g over the whole stretch\n",
              static_cast<long long>(last.remaps - a.remaps), last.slip - a.slip, expected,
              last.boundary - a.boundary, generated(a, before_remap), generated(a, last));
}
