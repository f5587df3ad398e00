#pragma once
// The MPI test programs' assertion: every rank checks, rank 0 prints one line, a failure on any rank
// counts once.
#include <iostream>
#include <string>

#include "parallel/mpi_communicator.hpp"

namespace archdem::testing {

inline int mpi_failures = 0;

inline void check(MpiCommunicator& comm, bool ok, const std::string& what) {
  const bool bad = comm.any(!ok);
  if (comm.rank() == 0) std::cout << (bad ? "FAIL " : "ok   ") << what << "\n";
  if (bad) ++mpi_failures;
}

}  // namespace archdem::testing
