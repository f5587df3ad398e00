#include "parallel/loading_monitor.hpp"

#include <algorithm>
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
}  // namespace

ContactRegion contact_region(BlockKind a, BlockKind b) {
  // The same pairs as ring_joints() (src/solver/hinges.cpp): at least one voussoir, the other a
  // voussoir or a support.
  const bool va = a == BlockKind::Voussoir, vb = b == BlockKind::Voussoir;
  if ((va && vb) || (va && ring_side(b)) || (vb && ring_side(a))) return ContactRegion::Ring;
  if (fill_kind(a) && fill_kind(b)) return ContactRegion::Fill;
  return ContactRegion::Interface;
}

std::vector<double> pack_ring_contacts(const Model& m, std::span<const Index> contacts) {
  std::vector<double> out;
  const Contacts& c = m.contacts;
  for (Index i : contacts) {
    if (contact_region(m.blocks.kind[c.block_a[i]], m.blocks.kind[c.block_b[i]]) != ContactRegion::Ring) continue;
    const Index g = c.corner[i];
    out.insert(out.end(), {static_cast<double>(m.gp.gid[g]), static_cast<double>(m.blocks.gid[c.block_a[i]]),
                           static_cast<double>(m.blocks.gid[c.block_b[i]]), m.gp.x[g], m.gp.y[g], c.length[i], c.gap[i],
                           c.gap_ref[i], c.fn[i]});
  }
  return out;
}

std::vector<Hinge> hinges_from_ring_records(std::span<const double> records, std::span<const BlockKind> kinds) {
  const std::size_t n = records.size() / kRingRecordSize;
  // Key order (corner gid, block B gid): find_hinges sums over contacts in list order, so a fixed
  // order makes its answer independent of which rank sent which record.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto rec = [&](std::size_t k, int f) { return records[k * kRingRecordSize + f]; };
  std::sort(order.begin(), order.end(), [&](std::size_t p, std::size_t q) {
    return std::make_pair(rec(p, 0), rec(p, 2)) < std::make_pair(rec(q, 0), rec(q, 2));
  });
  // A compact model: the record corners as gridpoints, the whole block list (ring_joints needs the
  // kinds and the voussoir order only).
  Model cm;
  cm.blocks.kind.assign(kinds.begin(), kinds.end());
  cm.gp.resize(n);
  cm.contacts.resize(n);
  for (std::size_t j = 0; j < n; ++j) {
    const std::size_t k = order[j];
    cm.gp.gid[j] = static_cast<GlobalId>(rec(k, 0));
    cm.gp.x[j] = rec(k, 3);
    cm.gp.y[j] = rec(k, 4);
    Contacts& c = cm.contacts;
    c.corner[j] = static_cast<Index>(j);
    c.block_a[j] = static_cast<Index>(rec(k, 1));
    c.block_b[j] = static_cast<Index>(rec(k, 2));
    c.length[j] = rec(k, 5);
    c.gap[j] = rec(k, 6);
    c.gap_ref[j] = rec(k, 7);
    c.fn[j] = rec(k, 8);
  }
  return find_hinges(cm);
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
  // The same load and the same test as the solver's own peak (Solver::run_stage), at the same check.
  const double f = s.group_load_y(st.load_group);
  if (f > peak_) {
    peak_ = f;
    peak_records_ = pack_ring_contacts(d_.local().model, d_.reported_contacts());
  }
  if (first_damage_ && first_fill_) return;
  std::int64_t n[2];
  damage_counts(n);
  if (!first_damage_ && n[0] > base_ring_) first_damage_ = f;
  if (!first_fill_ && n[1] > base_fill_) first_fill_ = f;
}

std::vector<Hinge> LoadingMonitor::hinges_now() {
  const auto mine = pack_ring_contacts(d_.local().model, d_.reported_contacts());
  const auto all = comm_.allgatherv(std::span<const double>(mine));
  return hinges_from_ring_records(all, d_.global().model.blocks.kind);
}

std::vector<Hinge> LoadingMonitor::hinges_at_peak() {
  const auto all = comm_.allgatherv(std::span<const double>(peak_records_));
  return hinges_from_ring_records(all, d_.global().model.blocks.kind);
}

std::vector<double> LoadingMonitor::save() {
  const double none = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v{static_cast<double>(base_ring_), static_cast<double>(base_fill_),
                        first_damage_ ? *first_damage_ : none, first_fill_ ? *first_fill_ : none, peak_};
  const auto all = comm_.allgatherv(std::span<const double>(peak_records_));
  v.insert(v.end(), all.begin(), all.end());
  return v;
}

void LoadingMonitor::restore(const std::vector<double>& v) {
  if (v.size() < 5 || (v.size() - 5) % kRingRecordSize != 0) return;
  base_ring_ = static_cast<std::int64_t>(v[0]);
  base_fill_ = static_cast<std::int64_t>(v[1]);
  first_damage_.reset();
  first_fill_.reset();
  if (std::isfinite(v[2])) first_damage_ = v[2];
  if (std::isfinite(v[3])) first_fill_ = v[3];
  peak_ = v[4];
  // The snapshot is whole on every rank; rank 0 alone keeps it so the final gather has it once.
  peak_records_.clear();
  if (comm_.rank() == 0) peak_records_.assign(v.begin() + 5, v.end());
}

}  // namespace archdem
