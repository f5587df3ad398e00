// C API only: keep Open MPI's C++ bindings (and their link dependency) out.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include "parallel/parallel_file_access.hpp"

#include <hdf5.h>
#include <mpi.h>

#include "io/results_writer.hpp"
#include "parallel/mpi_communicator.hpp"

namespace archdem {

MpiFileAccess::MpiFileAccess() : id_(H5Pcreate(H5P_FILE_ACCESS)) {
  H5Pset_fapl_mpio(id_, MPI_COMM_WORLD, MPI_INFO_NULL);
}

MpiFileAccess::~MpiFileAccess() {
  if (id_ >= 0) H5Pclose(id_);
}

namespace {
// The ranks of the writers opened without a communicator: all of them, for the whole run.
MpiCommunicator& world() {
  static MpiCommunicator comm;
  return comm;
}
}  // namespace

// ResultsWriter over all MPI ranks (io/results_writer.hpp): the MPI-IO property list lives until the
// end of this full-expression, i.e. until the file is created.
ResultsWriter::ResultsWriter(const std::string& path) : ResultsWriter(path, world(), MpiFileAccess().id()) {}

}  // namespace archdem
