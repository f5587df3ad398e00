#pragma once
// The decomposed model of a run on this rank and what steps it: the decomposition, the solver on
// the local model and the loading monitor. Every rank builds one, collectively, in the same order.
#include "archdem/case.hpp"
#include "archdem/solver.hpp"
#include "io/checkpoint.hpp"
#include "parallel/decomposition.hpp"
#include "parallel/loading_monitor.hpp"
#include "parallel/mpi_communicator.hpp"

namespace archdem {

struct RunEngine {
  // `restart`: the checkpoint to continue from (its state already in `global`), or null. Prints the
  // partition quality on rank 0.
  RunEngine(const CaseSpec& global, MpiCommunicator& comm, const Checkpoint* restart);
  RunEngine(const RunEngine&) = delete;
  RunEngine& operator=(const RunEngine&) = delete;

  bool root() const { return comm.rank() == 0; }

  MpiCommunicator& comm;
  Decomposition decomposition;
  Solver solver;  // on decomposition.local()
  LoadingMonitor monitor;
};

}  // namespace archdem
