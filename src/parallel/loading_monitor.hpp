#pragma once
// What a loading test reports besides the load curve (docs/validation.md, "Definitions"): the hinges
// of the ring at the end and at the peak load, the first-damage loads, and contact failure counts by
// region. Evaluated on the ring-joint contacts gathered from all ranks in global key order, so the
// answers do not depend on the number of ranks.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "archdem/case.hpp"
#include "archdem/hinges.hpp"

namespace archdem {

class Decomposition;
class MpiCommunicator;
class Solver;

// Which part of the bridge a contact belongs to.
enum class ContactRegion : std::uint8_t {
  Ring,       // mortar joint of the ring: voussoir against voussoir, abutment or base
  Fill,       // inside the fill: fill or Voronoi cell against fill or Voronoi cell
  Interface,  // everything else: ring / abutment against fill, platen against fill, ...
};
ContactRegion contact_region(BlockKind a, BlockKind b);

// Ring-joint contact records: corner gid, block A gid, block B gid, x, y, length, gap, gap_ref, fn
// (kRingRecordSize doubles each) of the contacts `contacts` (local indices) of `m` in a ring region.
constexpr std::size_t kRingRecordSize = 9;
std::vector<double> pack_ring_contacts(const Model& m, std::span<const Index> contacts);
// Hinges (find_hinges) of the ring described by the records of all ranks, in any order: they are
// sorted into key order first. `kinds`: block kinds of the whole model by block gid.
std::vector<Hinge> hinges_from_ring_records(std::span<const double> records, std::span<const BlockKind> kinds);

// Tracks a decomposed run's loading stages (collective calls, every rank the same sequence).
class LoadingMonitor {
 public:
  LoadingMonitor(Decomposition& d, MpiCommunicator& comm) : d_(d), comm_(comm) {}

  // Before a loading stage starts (not on resume): baselines of the damage counts, peak reset.
  void start_loading_stage();
  // At every ratio check of a loading stage (Solver::progress): load, peak snapshot, first damage.
  void at_check(Solver& s, const StageSpec& st);

  std::vector<Hinge> hinges_now();      // of the current state
  std::vector<Hinge> hinges_at_peak();  // of the state at the ratio check with the peak load
  std::optional<double> first_damage_load() const { return first_damage_; }     // N, full width
  std::optional<double> first_fill_damage_load() const { return first_fill_; }  // N, full width

  // Flat state for the checkpoint (collective; complete on rank 0) and its restore (every rank
  // passes the same vector; an empty vector leaves the monitor as constructed).
  std::vector<double> save();
  void restore(const std::vector<double>& v);

 private:
  void damage_counts(std::int64_t out[2]);  // collective: damaged ring contacts, damaged fill items

  Decomposition& d_;
  MpiCommunicator& comm_;
  std::int64_t base_ring_ = 0, base_fill_ = 0;
  std::optional<double> first_damage_, first_fill_;
  double peak_ = 0;
  std::vector<double> peak_records_;  // this rank's share of the ring contacts at the peak
};

}  // namespace archdem
