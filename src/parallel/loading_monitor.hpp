#pragma once
// What a loading test reports besides the load curve (docs/validation.md, "Definitions"): the hinges
// of the ring at the end and at the peak load, the first-damage loads, and contact failure counts by
// region. Hinges are evaluated on the current positions of the ring-joint face gridpoints (and the
// contacts at them) gathered from all ranks by gid, so the answers do not depend on the number of ranks.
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

// Ring-joint face records (kFaceRecordSize doubles each), what a rank knows of the faces of the
// ring joints `joints` (ring_joints of the global model, gid == index):
//   {gridpoint gid, -1, x, y}       the current position of a face gridpoint among `gridpoints`;
//   {corner gid, block B gid, fn, 0} a contact among `contacts` whose corner is a face gridpoint.
// `gridpoints`, `contacts`: local indices into `m` (each reported by one rank only).
constexpr std::size_t kFaceRecordSize = 4;
std::vector<double> pack_joint_faces(const Model& m, std::span<const RingJoint> joints,
                                     std::span<const Index> gridpoints, std::span<const Index> contacts);
// Hinges (find_hinges) of the ring from the records of all ranks, in any order: every face gridpoint
// must have its position record. The answer does not depend on the order or on the rank count.
std::vector<Hinge> hinges_from_face_records(std::span<const double> records, std::span<const RingJoint> joints);

// Tracks a decomposed run's loading stages (collective calls, every rank the same sequence).
class LoadingMonitor {
 public:
  LoadingMonitor(Decomposition& d, MpiCommunicator& comm);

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
  std::vector<double> face_records();  // this rank's face records of the current state
  std::vector<RingJoint> joints_;      // ring joints of the whole case (from the reference geometry)
  std::vector<double> peak_records_;   // this rank's share of the face records at the peak
};

}  // namespace archdem
