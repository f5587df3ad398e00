// Verification 9: the stiffness of one joint between two meshed elastic blocks, on the full engine
// (detection, contact lengths, twins, rounded corners, the Coulomb-slip law, dynamic relaxation),
// against closed forms: normal stiffness kn L, shear stiffness ks L, and under an eccentric load the
// linear pressure of a Winkler joint (resultant N at eccentricity e, rotation N e / (kn I)).
// The blocks are made stiff (E = 1e11 Pa against kn = 1e9 Pa/m: a 0.2 m block is 5e2 times stiffer
// than the joint) and the displacements are read on both sides of the joint (the top block's
// gridpoints on y = 0 against the base's), so the blocks' own strain is not in the measurement.
// Tolerance 1 % throughout (the accuracy asked of the joint model); the equilibrium stages stop at an
// unbalanced-force ratio of 1e-9, and each test checks that the contact forces balance the applied
// load to 1e-4, so the residual of the relaxation is below 0.01 % of what is measured.
#include <gtest/gtest.h>

#include <string>

#include "joint_assembly.hpp"

using namespace archdem;
using namespace archdem::testing;

namespace {

struct Config {
  std::string name;
  JointAssemblySpec spec;
};

// Matched and non-matching meshes, one to sixteen zones along the joint, ends matched (a twin pair of
// rounded corners at each end) or the top block's corners on the base's flat face, a T-junction, and a
// rounding d from 1 % of the joint to 40 % of a zone edge.
std::vector<Config> joint_configs() {
  auto cfg = [](std::string name, int top_nx, int base_nx, double overhang, double d, double split = 0.0) {
    JointAssemblySpec s;
    s.top_nx = top_nx;
    s.base_nx = base_nx;
    s.overhang = overhang;
    s.rounding = d;
    s.split = split;
    return Config{std::move(name), s};
  };
  return {cfg("matched, 1 zone", 1, 1, 0, 0.002),
          cfg("matched, 2 zones", 2, 2, 0, 0.002),
          cfg("matched, 8 zones", 8, 8, 0, 0.002),
          cfg("matched, 16 zones", 16, 16, 0, 0.002),
          cfg("matched, 8 zones, d = 0.4 edge", 8, 8, 0, 0.05),
          cfg("non-matching 8 / 7", 8, 7, 0, 0.002),
          cfg("non-matching 8 / 5", 8, 5, 0, 0.002),
          cfg("corners on the base's face, 8 / 12", 8, 12, 0.25, 0.002),
          cfg("corners on the base's face, 8 / 11", 8, 11, 0.2, 0.002),
          cfg("T-junction, 8 zones", 8, 8, 0, 0.002, 0.5),
          cfg("T-junction, 2 zones, d = 0.2 edge", 2, 2, 0, 0.05, 0.5)};
}

struct Outcome {
  JointResponse r;
  StageResult stage;
};

// Builds the assembly, lets `load` put the loads on it, runs it to equilibrium and measures the joint
// about its centre.
template <class Load>
Outcome run_to_equilibrium(const JointAssemblySpec& s, Load&& load) {
  JointAssembly j = make_joint_assembly(s);
  load(j);
  SerialCommunicator comm;
  Solver solver(j.c, comm);
  Outcome o;
  o.stage = solver.run_stage(j.c.stages[0]);
  o.r = measure_joint(j, 0.5 * s.L);
  return o;
}

constexpr double kn = 1e9, ks = 1e9, L = 1.0;
constexpr double N = 1e4;  // N/m: a closure of 1e-5 m, 0.5 % of the smallest rounding length

}  // namespace

// Uniform pressure on the top face: the joint closes by N / (kn L) wherever its contacts are, and the
// contact lengths add up to L once.
TEST(Verification, JointNormalStiffnessIsKnTimesLength) {
  for (const Config& c : joint_configs()) {
    SCOPED_TRACE(c.name);
    ASSERT_EQ(c.spec.kn, kn);
    const Outcome o = run_to_equilibrium(c.spec, [](JointAssembly& j) { add_face_load(j.c.model, j.top_face, N, 0, 0); });
    ASSERT_TRUE(o.stage.reached) << "ratio " << o.stage.final_ratio;
    EXPECT_NEAR(o.r.length, L, 1e-9 * L);
    EXPECT_NEAR(o.r.normal, N, 1e-4 * N);
    const double stiffness = o.r.normal / o.r.closure;
    EXPECT_NEAR(stiffness, kn * L, 0.01 * kn * L);
    std::printf("%-36s %2zu contacts, %6lld steps: K / (kn L) = %.6f\n", c.name.c_str(), o.r.contacts,
                static_cast<long long>(o.stage.steps), stiffness / (kn * L));
  }
}

// Deformable blocks in series with the joint: the top face of the top block goes down by
// sigma ((h_top + h_base) (1 - nu^2) / E + 1 / kn) (plane strain, uniaxial stress: both blocks have
// the width L and the same stress, so they expand sideways alike and the shear springs stay unloaded;
// the base stands on rollers, x fixed at its bottom centre). The blocks take half the compliance here
// (E / (1 - nu^2) = kn (h_top + h_base)), so this checks the joint in an assembly whose blocks count.
TEST(Verification, JointInSeriesWithDeformableBlocks) {
  JointAssemblySpec s;
  s.poisson = 0.25;
  s.young = kn * (s.top_height + s.base_height) * (1 - s.poisson * s.poisson);
  s.base_fixed = false;
  const auto top_face_uy = [&](const JointAssembly& j) {
    double u = 0;
    for (Index g : j.top_face) u += j.c.model.gp.uy[g];
    return u / static_cast<double>(j.top_face.size());
  };
  JointAssembly j = make_joint_assembly(s);
  add_face_load(j.c.model, j.top_face, N, 0, 0);
  SerialCommunicator comm;
  Solver solver(j.c, comm);
  ASSERT_TRUE(solver.run_stage(j.c.stages[0]).reached);
  const JointResponse r = measure_joint(j, 0.5 * L);
  const double sigma = N / L, blocks = sigma * (s.top_height + s.base_height) * (1 - s.poisson * s.poisson) / s.young;
  const double expected = blocks + sigma / kn;
  // Constant-strain zones represent uniaxial stress exactly: 1 % is the joint's share of the tolerance.
  EXPECT_NEAR(-top_face_uy(j), expected, 0.01 * expected);
  EXPECT_NEAR(r.normal / (-top_face_uy(j) - blocks), kn * L, 0.01 * kn * L);
  EXPECT_NEAR(r.normal / r.closure, kn * L, 0.01 * kn * L);
  std::printf("top face %.9e m, closed form %.9e m; joint K / (kn L) = %.6f (from the top face less the blocks), "
              "%.6f (across the joint)\n",
              -top_face_uy(j), expected, r.normal / (-top_face_uy(j) - blocks) / (kn * L), r.normal / r.closure / (kn * L));
}

// A shear load along the joint line under a normal preload (friction and cohesion far above it: no
// slip): the joint slides by T / (ks L). With the load along the joint row there is no moment on it.
TEST(Verification, JointShearStiffnessIsKsTimesLength) {
  const double T = 0.2 * N;
  for (const Config& c : joint_configs()) {
    SCOPED_TRACE(c.name);
    ASSERT_EQ(c.spec.ks, ks);
    const Outcome o = run_to_equilibrium(c.spec, [&](JointAssembly& j) {
      add_face_load(j.c.model, j.top_face, N, 0, 0);
      add_row_shear(j.c.model, j.joint_row, T);
    });
    ASSERT_TRUE(o.stage.reached) << "ratio " << o.stage.final_ratio;
    EXPECT_NEAR(-o.r.shear, T, 1e-4 * T);  // the contacts hold the top block back
    const double stiffness = -o.r.shear / o.r.slip;
    EXPECT_NEAR(stiffness, ks * L, 0.01 * ks * L);
    std::printf("%-36s Ks / (ks L) = %.6f\n", c.name.c_str(), stiffness / (ks * L));
  }
}

// The eccentric load within the kern (e = 0.1 L < L / 6): the joint stays closed throughout and its
// pressure is linear. The contact forces (each at its corner gridpoint) have resultant N and moment
// N e about the joint's centre, and the joint turns by N e / (kn I), I = sum of length (x - L/2)^2 over
// its point contacts: the discrete Winkler joint. Rounding d = 0.002 (1 % of a zone edge and less):
// with a rounding comparable to the zone edge the end contacts act inside the joint's ends and the
// joint turns more (4 % at d = 0.4 of the zone edge, 9 % for the T-junction at d = 0.2 of it).
TEST(Verification, JointUnderEccentricLoadTurnsAsAWinklerJoint) {
  const double e = 0.1 * L;
  for (const Config& c : joint_configs()) {
    if (c.spec.rounding > 0.01) continue;
    SCOPED_TRACE(c.name);
    ASSERT_EQ(c.spec.kn, kn);
    const Outcome o = run_to_equilibrium(c.spec, [&](JointAssembly& j) { add_face_load(j.c.model, j.top_face, N, e, 0); });
    ASSERT_TRUE(o.stage.reached) << "ratio " << o.stage.final_ratio;
    EXPECT_NEAR(o.r.normal, N, 1e-4 * N);
    // The moment of the shear forces (lever arm: the closure, 1e-5 m) is far below 1e-3 N e.
    EXPECT_NEAR(o.r.moment, N * e, 1e-3 * N * e);
    const double expected = N * e / (kn * o.r.second_moment);
    EXPECT_NEAR(o.r.slope, expected, 0.01 * expected);
    std::printf("%-36s rotation / (N e / (kn I)) = %.6f, I / (L^3 / 12) = %.6f\n", c.name.c_str(), o.r.slope / expected,
                o.r.second_moment * 12 / (L * L * L));
  }
}

// The discrete joint of n equal zones along it has I = L^3 / 12 (1 + 2 / n^2) (the trapezoidal rule of
// the integral of x^2: point contacts at the gridpoints, the end ones with half a zone edge), so it turns
// by 12 N e / (kn L^3) / (1 + 2 / n^2): the continuum's rotation within 1 % from n = 16 (0.8 %), and a
// joint with no gridpoint between its ends (n = 1, a Voronoi cell edge shorter than the zone size) three
// times stiffer in rotation than the continuous joint of the same kn. 1 % as asked.
TEST(Verification, JointRotationalStiffnessFollowsTheTrapezoidalRule) {
  const double e = 0.1 * L;
  for (int n : {1, 2, 4, 8, 16, 32}) {
    SCOPED_TRACE("zones along the joint: " + std::to_string(n));
    JointAssemblySpec s;
    s.top_nx = s.base_nx = n;
    const Outcome o = run_to_equilibrium(s, [&](JointAssembly& j) { add_face_load(j.c.model, j.top_face, N, e, 0); });
    ASSERT_TRUE(o.stage.reached) << "ratio " << o.stage.final_ratio;
    const double continuum = 12 * N * e / (kn * L * L * L);
    const double discrete = continuum / (1 + 2.0 / (n * n));
    EXPECT_NEAR(o.r.slope, discrete, 0.01 * discrete);
    if (n >= 16) EXPECT_NEAR(o.r.slope, continuum, 0.01 * continuum);
    std::printf("n = %2d: rotational stiffness / continuum (kn L^3 / 12) = %.5f, 1 + 2 / n^2 = %.5f\n", n,
                continuum / o.r.slope, 1 + 2.0 / (n * n));
  }
}

// Joint ends whose corners are not square, as at a Voronoi junction (60 to 140 deg on both blocks; the
// third cell of a junction left out), closed by up to 0.3 d: still kn L within 1 %. (The rounded-corner
// geometry assumes overlaps below the arc radius d tan(alpha / 2) of a corner of interior angle alpha;
// from about that closure the end contacts' normals turn to the other block's side, which this test
// stays below, and corners of 120 deg and more gain contact length with the closure, 0.1 to 0.3 d per
// end at 0.3 d.)
TEST(Verification, JointNormalStiffnessWithObliqueEnds) {
  for (double corner_deg : {60.0, 90.0, 120.0, 140.0})
    for (int n : {1, 8})
      for (double closure : {0.01, 0.3}) {
        SCOPED_TRACE(std::to_string(corner_deg) + " deg corners, " + std::to_string(n) + " zones, closure " +
                     std::to_string(closure) + " d");
        JointAssemblySpec s;
        s.top_nx = s.base_nx = n;
        s.side_lean = deg2rad(corner_deg - 90.0);
        ASSERT_EQ(s.kn, kn);
        const double load = kn * L * closure * s.rounding;
        const Outcome o = run_to_equilibrium(s, [&](JointAssembly& j) { add_face_load(j.c.model, j.top_face, load, 0, 0); });
        ASSERT_TRUE(o.stage.reached) << "ratio " << o.stage.final_ratio;
        EXPECT_NEAR(o.r.normal, load, 1e-4 * load);
        const double stiffness = o.r.normal / o.r.closure;
        EXPECT_NEAR(stiffness, kn * L, 0.01 * kn * L);
        std::printf("%5.1f deg, n = %d, closure %.3f d: K / (kn L) = %.6f, lengths / L = %.6f\n", corner_deg, n,
                    o.r.closure / s.rounding, stiffness / (kn * L), o.r.length / L);
      }
}
