#pragma once
// The run of a case file on every rank (archdem-mpi; docs/parallel.md, exit statuses in
// docs/robustness.md): read the case (and the checkpoint), prepare the output folder, decompose and
// make the solver, run the stages (fields, checkpoints, signals), write the results, build and
// print the summary, agree on the exit status.
#include "parallel/mpi_communicator.hpp"
#include "run/run_options.hpp"

namespace archdem {

struct RunExit {
  int code = 0;  // 0 done, 2 bad input, 3 a stage's step budget spent, 4 failure, 5 interrupted
  // A results file failed to write: HDF5 cannot shut down with it (results_io_failed), so the
  // process must end without MPI_Finalize (std::_Exit). Every rank has reported by then.
  bool skip_finalize = false;
};

// Collective: every rank calls it with the same options.
RunExit run_case(const RunOptions& opt, MpiCommunicator& comm);

}  // namespace archdem
