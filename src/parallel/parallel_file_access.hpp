#pragma once
// The MPI side of the collective HDF5 files (results.h5): the MPI-IO file-access property list over
// all ranks. io/results_writer takes it as a plain hid_t, with a Communicator for the ranks' agreement
// on failures, so that io itself never calls MPI. This header does not include <mpi.h> or <hdf5.h>.
#include <cstdint>

namespace archdem {

// An HDF5 file-access property list (H5P_FILE_ACCESS) that opens a file on every rank of
// MPI_COMM_WORLD through MPI-IO, for the lifetime of the object. MPI must be initialised.
class MpiFileAccess {
 public:
  MpiFileAccess();
  ~MpiFileAccess();
  MpiFileAccess(const MpiFileAccess&) = delete;
  MpiFileAccess& operator=(const MpiFileAccess&) = delete;
  std::int64_t id() const { return id_; }  // hid_t

 private:
  std::int64_t id_ = -1;
};

}  // namespace archdem
