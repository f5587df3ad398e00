#pragma once
// Checkpoints: the complete state of a run by global id, independent of the rank count, so a run can
// continue on any number of ranks with the same bits (docs/parallel.md, "Checkpoint / restart").
// The file is written by one rank with serial HDF5, atomically (temporary name, then rename).
#include <cstdint>
#include <string>
#include <vector>

#include "archdem/case.hpp"
#include "archdem/solver.hpp"

namespace archdem {

constexpr int kCheckpointFormatVersion = 2;  // 2: no previous-force arrays (servo damping)

struct Checkpoint {
  std::size_t gridpoints = 0, zones = 0, blocks = 0;  // size of the case it belongs to
  Gridpoints gp;        // state by gid (x, y, ux, uy, vx, vy, mass, loads, fixity, reactions)
  Zones zones_state;    // sxx, syy, sxy, szz, state by gid
  Contacts contacts;    // global indices, key order
  SolverState solver;   // arrays by gridpoint / block gid
  std::int64_t stage_index = 0;  // stage to continue
  std::int64_t stage_step = 0;   // steps of that stage already done
  std::vector<StageResult> done_stages;
  // Opaque state of the run's LoadingMonitor (src/parallel/loading_monitor.hpp); optional in the
  // file (absent in older checkpoints: empty).
  std::vector<double> monitor;
};

// Copies the state of `m` (a global model, gid == index) into `ck`.
void checkpoint_from_model(const Model& m, Checkpoint& ck);
// Puts the checkpoint's state into the global model of the case it belongs to; throws InputError
// when the sizes differ.
void checkpoint_to_model(const Checkpoint& ck, Model& m);

void write_checkpoint(const Checkpoint& ck, const std::string& path);
Checkpoint read_checkpoint(const std::string& path);

}  // namespace archdem
