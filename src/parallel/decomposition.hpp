#pragma once
// Domain decomposition: from the global case, the local case of one rank (owned and ghost entities,
// sorted by global id so that local order is global order), the solver hooks that keep ghosts exact,
// and the rebuild of the local case when blocks move close to blocks a rank does not hold.
// Design and proofs of bitwise reproducibility in docs/parallel.md.
#include <cstdint>
#include <iosfwd>
#include <span>
#include <vector>

#include "archdem/case.hpp"
#include "archdem/solver.hpp"
#include "parallel/halo_exchange.hpp"
#include "parallel/partition.hpp"

namespace archdem {

class MpiCommunicator;

struct DecompositionOptions {
  // A rank holds every block within (2 + hold_margin) * rounding of a block it owns a gridpoint of
  // (detection reaches 2 * rounding):
  // the margin is what blocks may move before the local model has to be rebuilt.
  double hold_margin = 4.0;
  // Rank of each zone, to impose a partition (tests); empty = METIS.
  std::vector<int> zone_part;
};

class Decomposition {
 public:
  // Collective. Every rank passes the same global case (gid == index). Prints the partition quality on
  // rank 0 to `log` when not null.
  // `carry`: contacts with their state (global indices, key order) to start from, for a restart.
  Decomposition(const CaseSpec& global, MpiCommunicator& comm, std::ostream* log = nullptr,
                DecompositionOptions opt = {}, const Contacts* carry = nullptr);
  ~Decomposition();

  CaseSpec& local() { return local_; }
  SolverHooks hooks();
  const Partition& partition() const { return part_; }

  bool owns_gridpoint(Index local_gp) const { return local_gp >= 0 && owned_[local_gp] != 0; }
  // Entities this rank reports (each entity is reported by exactly one rank), local indices in gid order.
  std::vector<Index> reported_gridpoints() const;
  std::vector<Index> reported_zones() const;    // zones whose lowest-gid gridpoint this rank owns
  std::vector<Index> reported_contacts() const; // contacts whose corner this rank owns
  std::size_t global_gridpoints() const { return global_.model.gp.size(); }
  std::size_t global_zones() const { return global_.model.zones.size(); }
  std::size_t ghosts() const { return halo_.ghosts(); }
  int rebuilds() const { return rebuilds_; }

  // Collective: the whole current state by gid into global() (gridpoints, zones), the contacts with
  // global indices in key order, and per-gridpoint / per-block local arrays as global arrays.
  struct GlobalState {
    Contacts contacts;
    std::vector<std::vector<double>> gp_arrays, block_arrays;
  };
  GlobalState gather(const Model& m, std::span<const std::vector<double>* const> gp_arrays,
                     std::span<const std::vector<double>* const> block_arrays);
  const CaseSpec& global() const { return global_; }
  // Global (by gid) to local arrays.
  std::vector<double> gridpoint_array_to_local(const std::vector<double>& global) const;
  std::vector<double> block_array_to_local(const std::vector<double>& global) const;

  // The hook bodies (public for tests).
  void halo_forward(Model& m) { halo_.forward(m); }
  void after_detect(Model& m);
  bool before_detect(Model& m, std::span<std::vector<double>* const> gp_arrays);
  // Is every block that may touch this rank's gridpoints at the next detection held? (collective)
  bool held_set_sufficient();

 private:
  struct Box { double xmin, xmax, ymin, ymax; };
  std::vector<Box> block_boxes(const Model& m) const;
  // Builds local_ from global_ (state), part_ and the current positions, keeping `carry` contacts
  // (global indices) whose gridpoints are all local.
  void build_local(const Contacts& carry);

  CaseSpec global_;   // topology of the whole case; its state is current only right after a rebuild
  CaseSpec local_;
  MpiCommunicator& comm_;
  DecompositionOptions opt_;
  Partition part_;
  std::vector<int> zone_reporter_;      // per global zone: rank that reports it
  std::vector<int> block_reporter_;     // per global block: rank that reports its bounding box
  std::vector<Index> gp_local_;         // global gridpoint -> local index or -1
  std::vector<Index> block_local_;      // global block -> local index or -1
  std::vector<std::uint8_t> owned_;     // per local gridpoint
  std::vector<Index> ring_pos_;         // per local gridpoint: position in its block's ring, or -1
  HaloExchange halo_;
  int rebuilds_ = 0;
};

}  // namespace archdem
