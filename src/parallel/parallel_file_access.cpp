// C API only: keep Open MPI's C++ bindings (and their link dependency) out.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include "parallel/parallel_file_access.hpp"

#include <hdf5.h>
#include <mpi.h>


namespace archdem {

MpiFileAccess::MpiFileAccess() : id_(H5Pcreate(H5P_FILE_ACCESS)) {
  H5Pset_fapl_mpio(id_, MPI_COMM_WORLD, MPI_INFO_NULL);
}

MpiFileAccess::~MpiFileAccess() {
  if (id_ >= 0) H5Pclose(id_);
}

}  // namespace archdem
