// C API only: keep Open MPI's C++ bindings (and their link dependency) out.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include "parallel/mpi_communicator.hpp"

#include <mpi.h>

#include <cstdlib>
#include <stdexcept>

namespace archdem {

MpiSession::MpiSession(int* argc, char*** argv) {
  // ROMIO, not OMPIO, for MPI-IO (collective HDF5 writes); a user setting wins.
  setenv("OMPI_MCA_io", "romio321", 0);
  int done = 0;
  MPI_Initialized(&done);
  if (!done) MPI_Init(argc, argv);
}

MpiSession::~MpiSession() {
  int done = 0;
  MPI_Finalized(&done);
  if (!done) MPI_Finalize();
}

MpiCommunicator::MpiCommunicator() {
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

void MpiCommunicator::max(std::span<double> v) {
  if (!v.empty()) MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
}
void MpiCommunicator::min(std::span<double> v) {
  if (!v.empty()) MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_DOUBLE, MPI_MIN, MPI_COMM_WORLD);
}
void MpiCommunicator::sum(std::span<std::int64_t> v) {
  if (!v.empty()) MPI_Allreduce(MPI_IN_PLACE, v.data(), static_cast<int>(v.size()), MPI_INT64_T, MPI_SUM, MPI_COMM_WORLD);
}
void MpiCommunicator::abort(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::abort();
}

void MpiCommunicator::barrier() { MPI_Barrier(MPI_COMM_WORLD); }
bool MpiCommunicator::any(bool flag) {
  int f = flag ? 1 : 0;
  MPI_Allreduce(MPI_IN_PLACE, &f, 1, MPI_INT, MPI_LOR, MPI_COMM_WORLD);
  return f != 0;
}

namespace {
template <class T>
std::vector<T> gatherv_all(std::span<const T> local, MPI_Datatype type, int size) {
  int n = static_cast<int>(local.size());
  std::vector<int> counts(size), displs(size + 1, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  for (int q = 0; q < size; ++q) displs[q + 1] = displs[q] + counts[q];
  std::vector<T> out(static_cast<std::size_t>(displs[size]));
  MPI_Allgatherv(local.data(), n, type, out.data(), counts.data(), displs.data(), type, MPI_COMM_WORLD);
  return out;
}
}  // namespace

std::vector<double> MpiCommunicator::allgatherv(std::span<const double> local) {
  return gatherv_all(local, MPI_DOUBLE, size_);
}
std::vector<std::int64_t> MpiCommunicator::allgatherv(std::span<const std::int64_t> local) {
  return gatherv_all(local, MPI_INT64_T, size_);
}

void MpiCommunicator::broadcast(std::span<std::int32_t> v) {
  if (!v.empty()) MPI_Bcast(v.data(), static_cast<int>(v.size()), MPI_INT32_T, 0, MPI_COMM_WORLD);
}

std::vector<std::vector<std::int64_t>> MpiCommunicator::alltoallv(const std::vector<std::vector<std::int64_t>>& to) {
  if (static_cast<int>(to.size()) != size_) throw std::invalid_argument("alltoallv: one list per rank");
  std::vector<int> scount(size_), rcount(size_), sdisp(size_ + 1, 0), rdisp(size_ + 1, 0);
  for (int q = 0; q < size_; ++q) scount[q] = static_cast<int>(to[q].size());
  MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD);
  for (int q = 0; q < size_; ++q) {
    sdisp[q + 1] = sdisp[q] + scount[q];
    rdisp[q + 1] = rdisp[q] + rcount[q];
  }
  std::vector<std::int64_t> sbuf(static_cast<std::size_t>(sdisp[size_])), rbuf(static_cast<std::size_t>(rdisp[size_]));
  for (int q = 0; q < size_; ++q) std::copy(to[q].begin(), to[q].end(), sbuf.begin() + sdisp[q]);
  MPI_Alltoallv(sbuf.data(), scount.data(), sdisp.data(), MPI_INT64_T, rbuf.data(), rcount.data(), rdisp.data(),
                MPI_INT64_T, MPI_COMM_WORLD);
  std::vector<std::vector<std::int64_t>> out(size_);
  for (int q = 0; q < size_; ++q) out[q].assign(rbuf.begin() + rdisp[q], rbuf.begin() + rdisp[q + 1]);
  return out;
}

}  // namespace archdem
