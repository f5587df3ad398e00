#pragma once
// The MPI side of Communicator, plus the few collectives the decomposition needs. This header does not
// include <mpi.h> (only src/parallel/*.cpp do), so the thin apps and the tests stay MPI-free.
#include <cstdint>
#include <span>
#include <vector>

#include "archdem/communicator.hpp"

namespace archdem {

// MPI_Init / MPI_Finalize for the lifetime of the object. Works without mpirun (one rank, "singleton").
// Chooses the ROMIO MPI-IO component unless the user set OMPI_MCA_io: Open MPI 4.1's OMPIO with
// HDF5 1.10 collective writes is known to hang (docs/parallel.md).
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

// Communicator over MPI_COMM_WORLD.
class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator();
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void max(std::span<double> v) override;
  void min(std::span<double> v) override;
  void sum(std::span<std::int64_t> v) override;
  void barrier() override;
  bool any(bool flag) override;

  // Concatenation over ranks in rank order (MPI_Allgatherv).
  std::vector<double> allgatherv(std::span<const double> local);
  std::vector<std::int64_t> allgatherv(std::span<const std::int64_t> local);
  // Rank 0's values to all ranks.
  void broadcast(std::span<std::int32_t> v);
  // Personalised all-to-all of int64 lists: out[q] is what rank q sent to this rank.
  std::vector<std::vector<std::int64_t>> alltoallv(const std::vector<std::vector<std::int64_t>>& to);
  // Ends every rank (MPI_Abort): for an error on one rank while the others may wait in a collective.
  [[noreturn]] void abort(int code);

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace archdem
