// Hinge detection (find_hinges, src/solver/hinges.cpp) on a synthetic voussoir arch: the arch of
// verification 8 (16 voussoirs, semicircle R = 2 m, t = 0.4 m, on two springing blocks) with joints
// opened by rigid rotations of the blocks on one side about a point near one face of the joint. The
// rotated part moves as a rigid body, so only the chosen joints change: each must come out as a hinge
// with its joint index, the face it pivots about and the pivot's x, unless it opens less than the
// threshold.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <ostream>
#include <string>

#include "archdem/contact_detection.hpp"
#include "archdem/hinges.hpp"
#include "archdem/kernels.hpp"
#include "parallel/loading_monitor.hpp"
#include "verification/support.hpp"

using namespace archdem;
using namespace archdem::testing;

namespace {

constexpr int kVoussoirs = 16;
constexpr double kR = 2.0, kT = 0.4, kRi = kR - kT / 2, kRe = kR + kT / 2;
double joint_angle(int j) { return kPi * j / kVoussoirs; }  // joint j lies between voussoirs j-1 and j

// Blocks 0..15 voussoirs (voussoir k from angle pi k/16 to pi (k+1)/16), 16 the springing under
// voussoir 0 (x > 0), 17 the springing under voussoir 15.
Model arch() {
  Model m;
  m.rounding = 0.004;
  m.zone_materials.push_back({ZoneLaw::Elastic, 2000.0, 4.14e9, 0.3});
  add_joint(m, 35e9, 7e9, 30.0, 0.05e6, 0.05e6, 30.0, InterfaceKind::Mortar);
  add_semicircular_arch(m, kRi, kRe, kVoussoirs, 0, /*fix_springings=*/false);
  detect_contacts(m, true);
  return m;
}

// Blocks on the far side of joint j (towards the springing under voussoir 15).
bool beyond(const Model& m, Index b, int j) {
  return (m.blocks.kind[b] == BlockKind::Voussoir && b >= j) || b == kVoussoirs + 1;
}

// Rotates every gridpoint of the blocks beyond joint j by theta (counter-clockwise) about the point
// at radius r on the (current) line of joint j. theta > 0 with r near the intrados opens the joint
// at the extrados; theta < 0 with r near the extrados opens it at the intrados.
void open_joint(Model& m, int j, double r, double theta, double& px, double& py) {
  px = r * std::cos(joint_angle(j));
  py = r * std::sin(joint_angle(j));
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    if (!beyond(m, m.gp.block[i], j)) continue;
    const double dx = m.gp.x[i] - px, dy = m.gp.y[i] - py;
    m.gp.x[i] = px + std::cos(theta) * dx - std::sin(theta) * dy;
    m.gp.y[i] = py + std::sin(theta) * dx + std::cos(theta) * dy;
  }
}

// Contact geometry and forces of the moved geometry (zero velocities: the normal force is the total
// f_n = k_n (g_ref - g) L, with the tension cut-off; the shear force stays zero).
void settle_contacts(Model& m) {
  update_contact_geometry(m);
  std::fill(m.gp.fx.begin(), m.gp.fx.end(), 0.0);
  std::fill(m.gp.fy.begin(), m.gp.fy.end(), 0.0);
  contact_forces(m, 1e-6, {});
}

// Rotation angle: 1 mm of opening over the 0.38 m between the pivot and the open face.
constexpr double kDelta = 0.02;  // pivot 2 cm inside the closed face, so that face stays in compression
constexpr double kTheta = 1e-3 / (kT - kDelta);

}  // namespace

TEST(Hinges, RingJointsInOrderAlongTheRing) {
  const Model m = arch();
  const auto joints = ring_joints(m);
  ASSERT_EQ(joints.size(), static_cast<std::size_t>(kVoussoirs + 1));
  EXPECT_EQ(joints.front().block_lo, 0);                 // springing under voussoir 0
  EXPECT_EQ(joints.front().block_hi, kVoussoirs);
  for (int j = 1; j < kVoussoirs; ++j) {
    EXPECT_EQ(joints[j].block_lo, j - 1);
    EXPECT_EQ(joints[j].block_hi, j);
  }
  EXPECT_EQ(joints.back().block_lo, kVoussoirs - 1);     // springing under voussoir 15
  EXPECT_EQ(joints.back().block_hi, kVoussoirs + 1);
}

struct OneJoint {
  int joint;
  bool open_at_intrados;
};
// Printed (and so named in ctest) by value: gtest's default prints the struct's bytes, padding
// included, which change from build to build.
void PrintTo(const OneJoint& j, std::ostream* os) {
  *os << "joint " << j.joint << (j.open_at_intrados ? " open at the intrados" : " open at the extrados");
}
class HingeAtJoint : public ::testing::TestWithParam<OneJoint> {};

TEST_P(HingeAtJoint, IndexFaceAndPosition) {
  const auto [j, open_in] = GetParam();
  Model m = arch();
  double px, py;
  open_joint(m, j, open_in ? kRe - kDelta : kRi + kDelta, open_in ? -kTheta : kTheta, px, py);
  settle_contacts(m);
  const auto hinges = find_hinges(m);
  ASSERT_EQ(hinges.size(), 1u);
  const Hinge& h = hinges[0];
  EXPECT_EQ(h.joint, j);
  EXPECT_EQ(h.face, open_in ? "extrados" : "intrados");
  // The pivot is the ring gridpoint of the closed face: x = r cos(angle) with r the face radius. The
  // gridpoint moved with the rotation by at most theta * kDelta (5e-5 m) if it is on the rotated side.
  const double r_face = open_in ? kRe : kRi;
  EXPECT_NEAR(h.x, r_face * std::cos(joint_angle(j)), kTheta * kDelta + 1e-9);
  EXPECT_NEAR(h.y, r_face * std::sin(joint_angle(j)), kTheta * kDelta + 1e-9);
  // Opening at the open face: the separation of the matched face gridpoints along the current joint
  // normal (turned by theta/2 with the mean of the two faces), exactly 2 sin(theta/2) (t - delta) =
  // 1 mm less 0.3 nm for the rigid rotation; 1e-12 m covers rounding.
  EXPECT_NEAR(h.opening, 2 * std::sin(0.5 * kTheta) * (kT - kDelta), 1e-12);
  EXPECT_GE(h.open_fraction, 0.5);
}

static std::string one_joint_name(const ::testing::TestParamInfo<OneJoint>& info) {
  const char* open = info.param.open_at_intrados ? "_open_intrados" : "_open_extrados";
  return "joint" + std::to_string(info.param.joint) + open;
}
INSTANTIATE_TEST_SUITE_P(Joints, HingeAtJoint,
                         ::testing::Values(OneJoint{0, false}, OneJoint{0, true}, OneJoint{5, true},
                                           OneJoint{5, false}, OneJoint{11, true}, OneJoint{16, false}),
                         one_joint_name);

TEST(Hinges, TwoHingesInRingOrder) {
  // Joint 3 opens at the intrados, joint 12 at the extrados: the sequence of a hinged arch.
  Model m = arch();
  double p1x, p1y, p2x, p2y;
  open_joint(m, 3, kRe - kDelta, -kTheta, p1x, p1y);
  // Second rotation about joint 12's pivot where the first rotation put it (blocks 12.. moved with it).
  const double a12 = joint_angle(12), r2 = kRi + kDelta;
  const double qx = r2 * std::cos(a12) - p1x, qy = r2 * std::sin(a12) - p1y;
  p2x = p1x + std::cos(-kTheta) * qx - std::sin(-kTheta) * qy;
  p2y = p1y + std::sin(-kTheta) * qx + std::cos(-kTheta) * qy;
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    if (!beyond(m, m.gp.block[i], 12)) continue;
    const double dx = m.gp.x[i] - p2x, dy = m.gp.y[i] - p2y;
    m.gp.x[i] = p2x + std::cos(kTheta) * dx - std::sin(kTheta) * dy;
    m.gp.y[i] = p2y + std::sin(kTheta) * dx + std::cos(kTheta) * dy;
  }
  settle_contacts(m);
  const auto hinges = find_hinges(m);
  ASSERT_EQ(hinges.size(), 2u);
  EXPECT_EQ(hinges[0].joint, 3);
  EXPECT_EQ(hinges[0].face, "extrados");
  EXPECT_EQ(hinges[1].joint, 12);
  EXPECT_EQ(hinges[1].face, "intrados");
  // Joint 12's pivot moved with the first rotation: theta * distance from joint 3's pivot (< 4.4 m).
  EXPECT_NEAR(hinges[1].x, kRi * std::cos(a12), kTheta * 2 * kRe + 1e-6);
}

// Rotates the blocks beyond joint j about the point at radius r on joint j's line as it lies now:
// the reference point moved with the earlier rotations, so it is taken from joint j's intrados corner
// gridpoint direction (the line through the current positions of the two face gridpoints of voussoir j).
void open_joint_now(Model& m, int j, double r, double theta) {
  // Voussoir j's corners on joint j: the gridpoints of block j nearest the reference face points.
  auto current = [&](double rr) {
    const double x0 = rr * std::cos(joint_angle(j)), y0 = rr * std::sin(joint_angle(j));
    Index best = -1;
    double dbest = 1e30;
    for (std::size_t i = 0; i < m.gp.size(); ++i) {
      if (m.gp.block[i] != j) continue;
      const double d = std::hypot(m.gp.x0[i] - x0, m.gp.y0[i] - y0);
      if (d < dbest) { dbest = d; best = static_cast<Index>(i); }
    }
    return std::array<double, 2>{m.gp.x[best], m.gp.y[best]};
  };
  const auto pi = current(kRi), pe = current(kRe);
  const double s = (r - kRi) / kT;
  const double px = pi[0] + s * (pe[0] - pi[0]), py = pi[1] + s * (pe[1] - pi[1]);
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    if (!beyond(m, m.gp.block[i], j)) continue;
    const double dx = m.gp.x[i] - px, dy = m.gp.y[i] - py;
    m.gp.x[i] = px + std::cos(theta) * dx - std::sin(theta) * dy;
    m.gp.y[i] = py + std::sin(theta) * dx + std::cos(theta) * dy;
  }
}

// Three joints open by `opening` at alternating faces (2 and 13 at the intrados, 8 at the extrados),
// except joint 8 by `opening_8`; rotations about pivots kDelta inside the closed face.
Model arch_with_openings(double opening, double opening_8) {
  Model m = arch();
  auto theta = [](double w) { return w / (kT - kDelta); };  // opening 2 sin(theta/2)(t - delta), 1e-7 less
  open_joint_now(m, 2, kRe - kDelta, -theta(opening));
  open_joint_now(m, 8, kRi + kDelta, theta(opening_8));
  open_joint_now(m, 13, kRe - kDelta, -theta(opening));
  settle_contacts(m);
  return m;
}

TEST(Hinges, OnlyOpeningsAboveTheThresholdAreHinges) {
  // The default min_opening is 0.1 mm. Openings of 0.09 mm: each joint is open over more than half
  // its length (a hinge by its shape, as the lowered threshold shows) but opens less than the
  // threshold, so the arch has none. Opening joint 8 to 0.11 mm gives exactly that hinge. The
  // openings are exact to 1e-12 m for the rigid rotations (IndexFaceAndPosition), so 10 % either side
  // of the threshold is decided by the threshold alone.
  constexpr double kMinOpening = 1e-4;  // find_hinges' default
  Model untouched = arch();
  settle_contacts(untouched);
  EXPECT_TRUE(find_hinges(untouched).empty());

  const Model below = arch_with_openings(0.9 * kMinOpening, 0.9 * kMinOpening);
  EXPECT_TRUE(find_hinges(below).empty());
  const auto by_shape = find_hinges(below, 0.5, 0.5 * kMinOpening);
  ASSERT_EQ(by_shape.size(), 3u);
  EXPECT_EQ(by_shape[0].joint, 2);
  EXPECT_EQ(by_shape[1].joint, 8);
  EXPECT_EQ(by_shape[2].joint, 13);

  const Model one_above = arch_with_openings(0.9 * kMinOpening, 1.1 * kMinOpening);
  const auto hinges = find_hinges(one_above);
  ASSERT_EQ(hinges.size(), 1u);
  EXPECT_EQ(hinges[0].joint, 8);
  EXPECT_EQ(hinges[0].face, "intrados");
  const double theta_8 = 1.1 * kMinOpening / (kT - kDelta);
  EXPECT_NEAR(hinges[0].opening, 2 * std::sin(0.5 * theta_8) * (kT - kDelta), 1e-12);
}

TEST(Hinges, SameFaceJointsCloseTogetherAreOneHinge) {
  // Joints 5 and 7 both open at the intrados (1 mm and 1.5 mm), with no hinge about the other face
  // between them: one hinge spread over three joints, reported at the joint opening most (7). With
  // merge_within = 1 (only consecutive joints merge) they are two hinges.
  Model m = arch();
  open_joint_now(m, 5, kRe - kDelta, -kTheta);
  open_joint_now(m, 7, kRe - kDelta, -1.5 * kTheta);
  settle_contacts(m);
  const auto merged = find_hinges(m);
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].joint, 7);
  EXPECT_EQ(merged[0].face, "extrados");
  // As in IndexFaceAndPosition: 2 sin(theta/2) (t - delta) with theta = 1.5 kTheta.
  EXPECT_NEAR(merged[0].opening, 2 * std::sin(0.75 * kTheta) * (kT - kDelta), 1e-12);
  const auto apart = find_hinges(m, 0.5, 1e-4, 1);
  ASSERT_EQ(apart.size(), 2u);
  EXPECT_EQ(apart[0].joint, 5);
  EXPECT_EQ(apart[1].joint, 7);
  // Joints 4 apart are two hinges with the default merge_within = 3.
  Model far = arch();
  open_joint_now(far, 3, kRe - kDelta, -kTheta);
  open_joint_now(far, 7, kRe - kDelta, -kTheta);
  settle_contacts(far);
  EXPECT_EQ(find_hinges(far).size(), 2u);
}

TEST(Hinges, RecordsFromAnyRankSplitGiveTheSameHinges) {
  // summary.json evaluates find_hinges on face records (positions of the face gridpoints, contacts at
  // them) gathered from all ranks: the records arrive in rank order, not gid order. Any split must
  // give the serial answer bit for bit.
  Model m = arch();
  double px, py;
  open_joint(m, 7, kRe - kDelta, -kTheta, px, py);
  settle_contacts(m);
  const auto direct = find_hinges(m);
  ASSERT_EQ(direct.size(), 1u);
  const auto joints = ring_joints(m);
  auto reversed = [](std::size_t n) {
    std::vector<Index> v(n);
    std::iota(v.rbegin(), v.rend(), 0);
    return v;
  };
  const auto gps = reversed(m.gp.size()), contacts = reversed(m.contacts.size());
  // Two "ranks": odd entities first, then even ones, each in reverse order.
  std::vector<double> records;
  for (int parity : {1, 0}) {
    std::vector<Index> g, c;
    for (Index i : gps) if (i % 2 == parity) g.push_back(i);
    for (Index i : contacts) if (i % 2 == parity) c.push_back(i);
    const auto part = pack_joint_faces(m, joints, g, c);
    records.insert(records.end(), part.begin(), part.end());
  }
  // One position record per face gridpoint (two per pair) and one per contact at a face gridpoint
  // (here every ring contact: the arch's boundary points facing another block are all matched).
  std::size_t pairs = 0;
  for (const auto& j : joints) pairs += j.face_lo.size();
  EXPECT_EQ(records.size(), (2 * pairs + m.contacts.size()) * kFaceRecordSize);
  const auto via_records = hinges_from_face_records(records, joints);
  ASSERT_EQ(via_records.size(), 1u);
  EXPECT_EQ(via_records[0].joint, direct[0].joint);
  EXPECT_EQ(via_records[0].face, direct[0].face);
  EXPECT_EQ(via_records[0].x, direct[0].x);
  EXPECT_EQ(via_records[0].opening, direct[0].opening);
  EXPECT_EQ(via_records[0].open_fraction, direct[0].open_fraction);
  // A face gridpoint without a position record is a defect of the gather, not "no hinge".
  const std::vector<double> missing(records.begin() + kFaceRecordSize, records.end());
  EXPECT_THROW(hinges_from_face_records(missing, joints), std::logic_error);
}

// Keeps only the contacts for which keep(i) is true.
template <class Keep>
void filter_contacts(Model& m, Keep keep) {
  Contacts out;
  std::size_t n = 0;
  for (std::size_t i = 0; i < m.contacts.size(); ++i) n += keep(i) ? 1 : 0;
  out.resize(n);
  for_each_contact_member([&](const char*, auto member, FieldRole) {
    std::size_t k = 0;
    for (std::size_t i = 0; i < m.contacts.size(); ++i)
      if (keep(i)) (out.*member)[k++] = (m.contacts.*member)[i];
  });
  m.contacts = std::move(out);
}

TEST(Hinges, WideOpenJointWithoutOpenSideContactsIsAHinge) {
  // Once a joint opens by more than the detection distance, re-detection deletes the contacts of its
  // open side; the joint's remaining contacts are all closed. The hinge must still be
  // found, from the separation of the joint's matched face gridpoints.
  Model m = arch();
  double px, py;
  open_joint(m, 5, kRe - kDelta, -kTheta, px, py);  // 1 mm at the intrados, pivot near the extrados
  settle_contacts(m);
  // Remove every contact of joint 5 (voussoirs 4 | 5) at its intrados and middle gridpoints (reference
  // radius below the extrados): only the contact at the extrados pair is left.
  auto open_side = [&](std::size_t i) {
    const Index g = m.contacts.corner[i];
    return std::minmax(m.contacts.block_a[i], m.contacts.block_b[i]) == std::minmax(Index{4}, Index{5}) &&
           std::hypot(m.gp.x0[g], m.gp.y0[g]) < kRe - 0.01;
  };
  const std::size_t before = m.contacts.size();
  filter_contacts(m, [&](std::size_t i) { return !open_side(i); });
  ASSERT_LT(m.contacts.size(), before);
  for (std::size_t i = 0; i < m.contacts.size(); ++i)  // what is left of joint 5 is in compression
    if (std::minmax(m.contacts.block_a[i], m.contacts.block_b[i]) == std::minmax(Index{4}, Index{5}))
      EXPECT_GT(m.contacts.fn[i], 0.0);
  const auto hinges = find_hinges(m);
  ASSERT_EQ(hinges.size(), 1u);
  EXPECT_EQ(hinges[0].joint, 5);
  EXPECT_EQ(hinges[0].face, "extrados");
  // The gridpoint separation along the current joint normal (turned by theta/2) is exactly
  // 2 sin(theta/2) (t - delta) for the rigid rotation; 1e-12 m covers rounding.
  EXPECT_NEAR(hinges[0].opening, 2 * std::sin(0.5 * kTheta) * (kT - kDelta), 1e-12);
  // Intrados and middle pairs open: (L/4 + L/2) / L of the joint.
  EXPECT_NEAR(hinges[0].open_fraction, 0.75, 1e-12);

  // The same after a real re-detection: open joint 11 by 20 mm at the extrados (the middle pair by
  // 10 mm, beyond the 2 d = 8 mm detection reach), so re-detection drops the open-side contacts.
  Model w = arch();
  open_joint(w, 11, kRi + kDelta, 20e-3 / (kT - kDelta), px, py);
  detect_contacts(w, false);
  settle_contacts(w);
  const auto wj = ring_joints(w);
  const RingJoint& j11 = wj[11];
  for (std::size_t i = 0; i < w.contacts.size(); ++i)
    if (std::minmax(w.contacts.block_a[i], w.contacts.block_b[i]) == std::minmax(Index{10}, Index{11})) {
      // Only contacts at the intrados pair may be left (the middle one's 10 mm exceed the reach).
      const Index g = w.contacts.corner[i];
      EXPECT_TRUE(g == j11.face_lo[0] || g == j11.face_hi[0]) << "contact " << i << " left on the open side";
    }
  const auto wide = find_hinges(w);
  ASSERT_EQ(wide.size(), 1u);
  EXPECT_EQ(wide[0].joint, 11);
  EXPECT_EQ(wide[0].face, "intrados");
  // Exact for the rigid rotation: 2 sin(theta/2) (t - delta) (20 mm less 2.3 um); 1e-9 m is rounding.
  const double theta_w = 20e-3 / (kT - kDelta);
  EXPECT_NEAR(wide[0].opening, 2 * std::sin(0.5 * theta_w) * (kT - kDelta), 1e-9);
}

TEST(Hinges, ContactRegions) {
  EXPECT_EQ(contact_region(BlockKind::Voussoir, BlockKind::Voussoir), ContactRegion::Ring);
  EXPECT_EQ(contact_region(BlockKind::Abutment, BlockKind::Voussoir), ContactRegion::Ring);
  EXPECT_EQ(contact_region(BlockKind::Cell, BlockKind::Cell), ContactRegion::Fill);
  EXPECT_EQ(contact_region(BlockKind::Fill, BlockKind::Cell), ContactRegion::Fill);
  EXPECT_EQ(contact_region(BlockKind::Voussoir, BlockKind::Fill), ContactRegion::Interface);
  EXPECT_EQ(contact_region(BlockKind::Platen, BlockKind::Fill), ContactRegion::Interface);
  EXPECT_EQ(contact_region(BlockKind::Abutment, BlockKind::Cell), ContactRegion::Interface);
}
