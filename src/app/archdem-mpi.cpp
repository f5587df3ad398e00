// archdem-mpi: runs a case file on any number of ranks. Parses the command line and hands it to the
// run driver in src/run (docs/parallel.md).
#include <cstdlib>

#include "parallel/mpi_communicator.hpp"
#include "run/run.hpp"
#include "run/run_options.hpp"

int main(int argc, char** argv) {
  archdem::MpiSession session(&argc, &argv);
  archdem::MpiCommunicator comm;
  const archdem::ParsedRunOptions parsed = archdem::parse_run_options(argc, argv, comm.rank() == 0);
  if (!parsed.options) return parsed.exit_code;
  const archdem::RunExit end = archdem::run_case(*parsed.options, comm);
  // Without MPI_Finalize: HDF5 cannot shut down after a failed results write (run.hpp).
  if (end.skip_finalize) std::_Exit(end.code);
  return end.code;
}
