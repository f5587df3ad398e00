#include "parallel/loading_monitor.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <cmath>
#include <limits>
#include <numeric>

#include "archdem/solver.hpp"
#include "parallel/decomposition.hpp"
#include "parallel/mpi_communicator.hpp"

namespace archdem {

namespace {
bool ring_side(BlockKind k) { return k == BlockKind::Abutment || k == BlockKind::Base; }
bool fill_kind(BlockKind k) { return k == BlockKind::Fill || k == BlockKind::Cell; }
constexpr std::uint8_t kContactDamage = kContactTension | kContactSlipPast;
constexpr std::uint8_t kZoneDamage = kZoneShearPast | kZoneTensionPast;
// Marks the peak snapshot of save() as face records (kFaceRecordSize doubles): gids are never negative,
// so a checkpoint written with the former ring-contact records (a gid at this place) is recognised.
constexpr double kSnapshotTag = -static_cast<double>(kFaceRecordSize);
}  // namespace

ContactRegion contact_region(BlockKind a, BlockKind b) {
  // The same pairs as ring_joints() (src/solver/hinges.cpp): at least one voussoir, the other a
  // voussoir or a support.
  const bool va = a == BlockKind::Voussoir, vb = b == BlockKind::Voussoir;
  if ((va && vb) || (va && ring_side(b)) || (vb && ring_side(a))) return ContactRegion::Ring;
  if (fill_kind(a) && fill_kind(b)) return ContactRegion::Fill;
  return ContactRegion::Interface;
}

std::vector<double> pack_joint_faces(const Model& m, std::span<const RingJoint> joints,
                                     std::span<const Index> gridpoints, std::span<const Index> contacts) {
  std::vector<GlobalId> faces;  // gids of the face gridpoints, sorted
  for (const RingJoint& j : joints) {
    faces.insert(faces.end(), j.face_lo.begin(), j.face_lo.end());
    faces.insert(faces.end(), j.face_hi.begin(), j.face_hi.end());
  }
  std::sort(faces.begin(), faces.end());
  auto is_face = [&](GlobalId g) { return std::binary_search(faces.begin(), faces.end(), g); };
  std::vector<double> out;
  for (Index g : gridpoints)
    if (is_face(m.gp.gid[g])) out.insert(out.end(), {static_cast<double>(m.gp.gid[g]), -1.0, m.gp.x[g], m.gp.y[g]});
  const Contacts& c = m.contacts;
  for (Index i : contacts) {
    if (contact_region(m.blocks.kind[c.block_a[i]], m.blocks.kind[c.block_b[i]]) != ContactRegion::Ring) continue;
    const GlobalId g = m.gp.gid[c.corner[i]];
    if (is_face(g)) out.insert(out.end(), {static_cast<double>(g), static_cast<double>(m.blocks.gid[c.block_b[i]]), c.fn[i], 0.0});
  }
  return out;
}

std::vector<Hinge> hinges_from_face_records(std::span<const double> records, std::span<const RingJoint> joints) {
  // By key, so the order of the records (which rank sent what) does not matter: each value is looked
  // up, never summed across records.
  std::map<GlobalId, std::array<double, 2>> position;
  std::map<std::pair<GlobalId, GlobalId>, double> fn;  // (corner gid, block B gid) -> fn
  for (std::size_t k = 0; k + kFaceRecordSize <= records.size(); k += kFaceRecordSize) {
    const auto g = static_cast<GlobalId>(records[k]);
    const double other = records[k + 1];
    if (other < 0) position[g] = {records[k + 2], records[k + 3]};
    else fn[{g, static_cast<GlobalId>(other)}] = records[k + 2];
  }
  std::vector<JointFaceState> faces;
  for (const RingJoint& j : joints)
    for (std::size_t i = 0; i < j.face_lo.size(); ++i) {
      const GlobalId a = j.face_lo[i], b = j.face_hi[i];
      const auto pa = position.find(a), pb = position.find(b);
      if (pa == position.end() || pb == position.end())
        throw std::logic_error("hinges: no position record of ring-joint face gridpoint " +
                               std::to_string(pa == position.end() ? a : b));
      JointFaceState f{pa->second[0], pa->second[1], pb->second[0], pb->second[1], -1};
      // The pair's contacts: corner a against block hi, corner b against block lo (twins merged).
      for (const auto& key : {std::make_pair(a, static_cast<GlobalId>(j.block_hi)),
                             std::make_pair(b, static_cast<GlobalId>(j.block_lo))}) {
        const auto it = fn.find(key);
        if (it != fn.end()) f.compression = std::max(f.compression, it->second > 0 ? 1 : 0);
      }
      faces.push_back(f);
    }
  return find_hinges(joints, faces);
}

LoadingMonitor::LoadingMonitor(Decomposition& d, MpiCommunicator& comm)
    : d_(d), comm_(comm), joints_(ring_joints(d.global().model)) {}

std::vector<double> LoadingMonitor::face_records() {
  return pack_joint_faces(d_.local().model, joints_, d_.reported_gridpoints(), d_.reported_contacts());
}

void LoadingMonitor::damage_counts(std::int64_t out[2]) {
  const Model& m = d_.local().model;
  out[0] = out[1] = 0;
  const Contacts& c = m.contacts;
  for (Index i : d_.reported_contacts()) {
    if (!(c.state[i] & kContactDamage)) continue;
    const ContactRegion r = contact_region(m.blocks.kind[c.block_a[i]], m.blocks.kind[c.block_b[i]]);
    if (r == ContactRegion::Ring) ++out[0];
    else if (r == ContactRegion::Fill) ++out[1];
  }
  for (Index e : d_.reported_zones())
    if ((m.zones.state[e] & kZoneDamage) && fill_kind(m.blocks.kind[m.zones.block[e]])) ++out[1];
  comm_.sum(std::span<std::int64_t>(out, 2));
}

void LoadingMonitor::start_loading_stage() {
  std::int64_t n[2];
  damage_counts(n);
  base_ring_ = n[0];
  base_fill_ = n[1];
  first_damage_.reset();
  first_fill_.reset();
  peak_ = 0;
  peak_records_.clear();
}

void LoadingMonitor::at_check(Solver& s, const StageSpec& st) {
  if (st.kind != StageKind::Loading) return;
  // The same load and the same test as the solver's own peak (Solver::run_stage), at the same check:
  // the smoothed load. First damage is read at the load of that instant.
  if (s.smoothed_load() > peak_) {
    peak_ = s.smoothed_load();
    peak_records_ = face_records();
  }
  const double f = s.load();  // the solver sampled it at this check (no second collective sum)
  if (first_damage_ && first_fill_) return;
  std::int64_t n[2];
  damage_counts(n);
  if (!first_damage_ && n[0] > base_ring_) first_damage_ = f;
  if (!first_fill_ && n[1] > base_fill_) first_fill_ = f;
}

std::vector<Hinge> LoadingMonitor::hinges_now() {
  const auto mine = face_records();
  const auto all = comm_.allgatherv(std::span<const double>(mine));
  return hinges_from_face_records(all, joints_);
}

std::vector<Hinge> LoadingMonitor::hinges_at_peak() {
  const auto all = comm_.allgatherv(std::span<const double>(peak_records_));
  // Before any loading check there is no snapshot: no hinges at the peak.
  if (all.empty()) return {};
  return hinges_from_face_records(all, joints_);
}

std::vector<double> LoadingMonitor::save() {
  const double none = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v{static_cast<double>(base_ring_), static_cast<double>(base_fill_),
                        first_damage_ ? *first_damage_ : none, first_fill_ ? *first_fill_ : none, peak_,
                        kSnapshotTag};
  const auto all = comm_.allgatherv(std::span<const double>(peak_records_));
  v.insert(v.end(), all.begin(), all.end());
  return v;
}

void LoadingMonitor::restore(const std::vector<double>& v) {
  if (v.size() < 5) return;
  base_ring_ = static_cast<std::int64_t>(v[0]);
  base_fill_ = static_cast<std::int64_t>(v[1]);
  first_damage_.reset();
  first_fill_.reset();
  if (std::isfinite(v[2])) first_damage_ = v[2];
  if (std::isfinite(v[3])) first_fill_ = v[3];
  peak_ = v[4];
  // The snapshot is whole on every rank; rank 0 alone keeps it so the final gather has it once. A
  // checkpoint from before the face records (ring-contact records, no tag) has no usable snapshot.
  peak_records_.clear();
  const bool tagged = v.size() >= 6 && v[5] == kSnapshotTag && (v.size() - 6) % kFaceRecordSize == 0;
  if (tagged && comm_.rank() == 0) peak_records_.assign(v.begin() + 6, v.end());
}

}  // namespace archdem
