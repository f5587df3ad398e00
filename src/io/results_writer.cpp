// Parallel HDF5 writes. The ranks' agreement on a failure goes through the Communicator and the file
// is opened with the caller's file-access property list: no MPI here (src/parallel is the only MPI
// user, docs/parallel.md). The parallel hdf5.h includes <mpi.h> itself: C API only, keep Open MPI's
// C++ bindings (and their link dependency) out.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include "io/results_writer.hpp"

#include <hdf5.h>

#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "archdem/communicator.hpp"

namespace archdem {

namespace {

// Set when a write to a results file failed (disk full, I/O error): HDF5 1.10 cannot close such a
// file (H5Fclose fails, and any later close, including the one inside MPI_Finalize, crashes).
bool g_io_failed = false;

[[noreturn]] void write_failed(const std::string& what) {
  g_io_failed = true;
  throw RunError(what);
}

struct H5 {  // closes an HDF5 handle
  hid_t id;
  herr_t (*close)(hid_t);
  ~H5() {
    if (id >= 0) close(id);
  }
};

hid_t checked(hid_t id, const std::string& what) {
  if (id < 0) write_failed("HDF5: cannot " + what);
  return id;
}

// H5Lexists fails when an intermediate group is missing: test the path one component at a time.
bool exists(hid_t file, const std::string& path) {
  std::size_t pos = 0;
  while (true) {
    pos = path.find('/', pos + 1);
    const std::string part = path.substr(0, pos);
    if (!part.empty() && part != "/" && H5Lexists(file, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

hid_t link_props() {
  hid_t l = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(l, 1);
  return l;
}

// File selection: the union of the runs of consecutive ids.
void select_ids(hid_t space, const std::vector<GlobalId>& gid) {
  H5Sselect_none(space);
  std::size_t k = 0;
  while (k < gid.size()) {
    std::size_t e = k + 1;
    while (e < gid.size() && gid[e] == gid[e - 1] + 1) ++e;
    const hsize_t start = static_cast<hsize_t>(gid[k]), count = e - k;
    H5Sselect_hyperslab(space, H5S_SELECT_OR, &start, nullptr, &count, nullptr);
    k = e;
  }
}

hid_t memory_space(std::size_t n) {
  const hsize_t d = n > 0 ? n : 1;
  hid_t s = H5Screate_simple(1, &d, nullptr);
  if (n == 0) H5Sselect_none(s);
  return s;
}

hid_t open_or_create(hid_t file, const std::string& path, hid_t type, std::size_t n) {
  if (exists(file, path)) return checked(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open " + path);
  const hsize_t d = n;
  H5 space{H5Screate_simple(1, &d, nullptr), H5Sclose};
  H5 lcpl{link_props(), H5Pclose};
  return checked(H5Dcreate2(file, path.c_str(), type, space.id, lcpl.id, H5P_DEFAULT, H5P_DEFAULT), "create " + path);
}

template <class T>
void write_by_id(hid_t file, const std::string& path, hid_t type, std::size_t n, const std::vector<GlobalId>& gid,
                 const T* values) {
  H5 dset{open_or_create(file, path, type, n), H5Dclose};
  // An empty dataset (e.g. the histories of a run that failed before its first record) has nothing
  // to write; n is the same on every rank, so all of them skip the collective write together.
  if (n == 0) return;
  H5 fspace{H5Dget_space(dset.id), H5Sclose};
  select_ids(fspace.id, gid);
  H5 mspace{memory_space(gid.size()), H5Sclose};
  H5 dxpl{H5Pcreate(H5P_DATASET_XFER), H5Pclose};
  H5Pset_dxpl_mpio(dxpl.id, H5FD_MPIO_COLLECTIVE);
  if (H5Dwrite(dset.id, type, mspace.id, fspace.id, dxpl.id, values) < 0) write_failed("HDF5: cannot write " + path);
}

// Rows `gid` of a rows x cols table (runs of consecutive rows as hyperslabs).
void select_rows(hid_t space, const std::vector<GlobalId>& gid, hsize_t cols) {
  H5Sselect_none(space);
  std::size_t k = 0;
  while (k < gid.size()) {
    std::size_t e = k + 1;
    while (e < gid.size() && gid[e] == gid[e - 1] + 1) ++e;
    const hsize_t start[2] = {static_cast<hsize_t>(gid[k]), 0}, count[2] = {e - k, cols};
    H5Sselect_hyperslab(space, H5S_SELECT_OR, start, nullptr, count, nullptr);
    k = e;
  }
}

std::vector<double> read_by_id(hid_t file, const std::string& path, const std::vector<GlobalId>& gid) {
  H5 dset{checked(H5Dopen2(file, path.c_str(), H5P_DEFAULT), "open " + path), H5Dclose};
  H5 fspace{H5Dget_space(dset.id), H5Sclose};
  select_ids(fspace.id, gid);
  H5 mspace{memory_space(gid.size()), H5Sclose};
  H5 dxpl{H5Pcreate(H5P_DATASET_XFER), H5Pclose};
  H5Pset_dxpl_mpio(dxpl.id, H5FD_MPIO_COLLECTIVE);
  std::vector<double> out(gid.size() > 0 ? gid.size() : 1);
  if (H5Dread(dset.id, H5T_NATIVE_DOUBLE, mspace.id, fspace.id, dxpl.id, out.data()) < 0)
    throw RunError("HDF5: cannot read " + path);
  out.resize(gid.size());
  return out;
}

}  // namespace

ResultsWriter::ResultsWriter(const std::string& path, Communicator& comm, std::int64_t file_access) : comm_(&comm) {
  // Our messages name what failed; HDF5's own error stack (dozens of lines per failed write) is not
  // printed.
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, file_access);
  if (comm_->any(file_ < 0)) {
    if (file_ >= 0) H5Fclose(file_);
    file_ = -1;
    throw RunError("cannot create results file '" + path + "'");
  }
}

// Closes a results file, once. After a failed write the file is left open: closing it would fail
// and leave HDF5 in a state where any later close crashes; the process then ends through
// results_io_failed() (archdem-mpi) without MPI_Finalize.
static bool close_file(hid_t f) {
  if (f < 0) return true;
  if (g_io_failed) return false;
  const bool ok = H5Fclose(f) >= 0;
  if (!ok) g_io_failed = true;
  return ok;
}

bool results_io_failed() { return g_io_failed; }

ResultsWriter::~ResultsWriter() { close_file(file_); }

void ResultsWriter::flush() { H5Fflush(file_, H5F_SCOPE_GLOBAL); }

void ResultsWriter::close() {
  const bool closed = close_file(file_);
  file_ = -1;
  if (comm_->any(!closed)) throw RunError("cannot finish writing the results file (disk full or I/O error)");
}

int ResultsWriter::rank() const { return comm_->rank(); }

void ResultsWriter::write_field(const std::string& path, std::size_t n, const std::vector<GlobalId>& gid,
                                const std::vector<std::int64_t>& v) {
  if (v.size() != gid.size()) throw std::invalid_argument("write_field: ids and values differ in size");
  write_by_id(file_, path, H5T_NATIVE_INT64, n, gid, v.data());
}

void ResultsWriter::write_histories(const std::vector<History>& hs) {
  const int rank = comm_->rank();
  for (const History& h : hs) {
    const std::vector<GlobalId> none;
    std::vector<GlobalId> all;
    if (rank == 0)
      for (std::size_t i = 0; i < h.values.size(); ++i) all.push_back(static_cast<GlobalId>(i));
    write_by_id(file_, "/histories/" + h.name, H5T_NATIVE_DOUBLE, h.values.size(), rank == 0 ? all : none,
                h.values.data());
  }
}

void ResultsWriter::write_field(const std::string& path, std::size_t n, const std::vector<GlobalId>& gid,
                                const std::vector<double>& v) {
  if (v.size() != gid.size()) throw std::invalid_argument("write_field: ids and values differ in size");
  write_by_id(file_, path, H5T_NATIVE_DOUBLE, n, gid, v.data());
}

void ResultsWriter::write_field(const std::string& path, std::size_t n, const std::vector<GlobalId>& gid,
                                const std::vector<std::uint8_t>& v) {
  if (v.size() != gid.size()) throw std::invalid_argument("write_field: ids and values differ in size");
  write_by_id(file_, path, H5T_NATIVE_UINT8, n, gid, v.data());
}

void ResultsWriter::write_table(const std::string& path, std::size_t rows, std::size_t cols,
                                const std::vector<GlobalId>& gid, const std::vector<std::int64_t>& v) {
  if (v.size() != gid.size() * cols) throw std::invalid_argument("write_table: ids and values differ in size");
  const hsize_t d[2] = {rows, cols};
  H5 space{H5Screate_simple(2, d, nullptr), H5Sclose};
  H5 lcpl{link_props(), H5Pclose};
  H5 dset{checked(H5Dcreate2(file_, path.c_str(), H5T_NATIVE_INT64, space.id, lcpl.id, H5P_DEFAULT, H5P_DEFAULT),
                  "create " + path),
          H5Dclose};
  H5 fspace{H5Dget_space(dset.id), H5Sclose};
  select_rows(fspace.id, gid, cols);
  H5 mspace{memory_space(v.size()), H5Sclose};
  H5 dxpl{H5Pcreate(H5P_DATASET_XFER), H5Pclose};
  H5Pset_dxpl_mpio(dxpl.id, H5FD_MPIO_COLLECTIVE);
  if (H5Dwrite(dset.id, H5T_NATIVE_INT64, mspace.id, fspace.id, dxpl.id, v.data()) < 0)
    write_failed("HDF5: cannot write " + path);
}

std::vector<double> ResultsWriter::read_field(const std::string& path, const std::vector<GlobalId>& gid) {
  return read_by_id(file_, path, gid);
}

void ResultsWriter::set_attribute(const std::string& object, const std::string& name, double value) {
  if (!exists(file_, object)) {
    H5 lcpl{link_props(), H5Pclose};
    H5 g{H5Gcreate2(file_, object.c_str(), lcpl.id, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  }
  H5 obj{checked(H5Oopen(file_, object.c_str(), H5P_DEFAULT), "open " + object), H5Oclose};
  if (H5Aexists(obj.id, name.c_str()) > 0) H5Adelete(obj.id, name.c_str());
  H5 space{H5Screate(H5S_SCALAR), H5Sclose};
  H5 a{H5Acreate2(obj.id, name.c_str(), H5T_NATIVE_DOUBLE, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  H5Awrite(a.id, H5T_NATIVE_DOUBLE, &value);
}

void ResultsWriter::set_attribute(const std::string& object, const std::string& name, const std::string& value) {
  if (!exists(file_, object)) {
    H5 lcpl{link_props(), H5Pclose};
    H5 g{H5Gcreate2(file_, object.c_str(), lcpl.id, H5P_DEFAULT, H5P_DEFAULT), H5Gclose};
  }
  H5 obj{checked(H5Oopen(file_, object.c_str(), H5P_DEFAULT), "open " + object), H5Oclose};
  if (H5Aexists(obj.id, name.c_str()) > 0) H5Adelete(obj.id, name.c_str());
  H5 type{H5Tcopy(H5T_C_S1), H5Tclose};
  H5Tset_size(type.id, value.size() > 0 ? value.size() : 1);
  H5 space{H5Screate(H5S_SCALAR), H5Sclose};
  H5 a{H5Acreate2(obj.id, name.c_str(), type.id, space.id, H5P_DEFAULT, H5P_DEFAULT), H5Aclose};
  H5Awrite(a.id, type.id, value.c_str());
}

void write_xdmf(const std::string& path, const std::string& h5, std::size_t ngp, std::size_t nz,
                const std::vector<std::string>& groups, const std::vector<double>& times) {
  std::ofstream f(path + ".tmp");
  auto item = [&](const std::string& ds, std::size_t n, const char* type = "Float", int prec = 8) {
    f << "        <DataItem Dimensions=\"" << n << "\" NumberType=\"" << type << "\" Precision=\"" << prec
      << "\" Format=\"HDF\">" << h5 << ":" << ds << "</DataItem>\n";
  };
  f << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n"
    << "    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < groups.size(); ++k) {
    const std::string& g = groups[k];
    f << "    <Grid Name=\"" << g.substr(g.find_last_of('/') + 1) << "\" GridType=\"Uniform\">\n";
    f << "      <Time Value=\"" << (k < times.size() ? times[k] : static_cast<double>(k)) << "\"/>\n";
    f << "      <Topology TopologyType=\"Triangle\" NumberOfElements=\"" << nz << "\">\n"
      << "        <DataItem Dimensions=\"" << nz << " 3\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">" << h5
      << ":/mesh/zones</DataItem>\n      </Topology>\n";
    f << "      <Geometry GeometryType=\"X_Y\">\n";
    item(g + "/gridpoints/x", ngp);
    item(g + "/gridpoints/y", ngp);
    f << "      </Geometry>\n";
    for (const char* a : {"ux", "uy", "vx", "vy"}) {
      f << "      <Attribute Name=\"" << a << "\" AttributeType=\"Scalar\" Center=\"Node\">\n";
      item(g + "/gridpoints/" + a, ngp);
      f << "      </Attribute>\n";
    }
    for (const char* a : {"sxx", "syy", "sxy", "szz"}) {
      f << "      <Attribute Name=\"" << a << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
      item(g + "/zones/" + a, nz);
      f << "      </Attribute>\n";
    }
    f << "      <Attribute Name=\"state\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
    item(g + "/zones/state", nz, "UChar", 1);
    f << "      </Attribute>\n    </Grid>\n";
  }
  f << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  f.close();
  if (!f || std::rename((path + ".tmp").c_str(), path.c_str()) != 0) throw RunError("cannot write '" + path + "'");
}

std::vector<double> read_field_collective(const std::string& file, std::int64_t file_access, const std::string& path,
                                          const std::vector<GlobalId>& gid) {
  H5 f{H5Fopen(file.c_str(), H5F_ACC_RDONLY, file_access), H5Fclose};
  if (f.id < 0) throw RunError("cannot open '" + file + "'");
  return read_by_id(f.id, path, gid);
}

}  // namespace archdem
