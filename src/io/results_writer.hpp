#pragma once
// results.h5: histories and fields of a run, written collectively with parallel HDF5 into one file
// laid out by global id, so the file does not depend on the number of ranks (docs/parallel.md).
// Every call is collective over the writer's ranks. io calls no MPI: the ranks come as a Communicator
// and the MPI-IO file access as an HDF5 property list, both made in src/parallel.
#include <cstdint>
#include <string>
#include <vector>

#include "archdem/solver.hpp"

namespace archdem {

class Communicator;

class ResultsWriter {
 public:
  // Creates (truncates) `path` on every rank of `comm`. `file_access` (an hid_t) is an HDF5 file-access
  // property list that opens a file on all of those ranks (parallel/parallel_file_access.hpp makes the
  // MPI-IO one); it is used here only, the caller keeps and closes it. `comm` must outlive the writer.
  // Throws RunError on every rank when the file cannot be created.
  ResultsWriter(const std::string& path, Communicator& comm, std::int64_t file_access);
  ~ResultsWriter();
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  // /histories/<name>, one dataset per history; every rank passes the same values (rank 0's are written).
  void write_histories(const std::vector<History>& h);
  // Dataset `path` (groups created as needed) of `global_size` values; this rank supplies `values` at the
  // global ids `gid` (ascending); every id must be supplied by exactly one rank.
  void write_field(const std::string& path, std::size_t global_size, const std::vector<GlobalId>& gid,
                   const std::vector<double>& values);
  void write_field(const std::string& path, std::size_t global_size, const std::vector<GlobalId>& gid,
                   const std::vector<std::uint8_t>& values);
  void write_field(const std::string& path, std::size_t global_size, const std::vector<GlobalId>& gid,
                   const std::vector<std::int64_t>& values);
  // Table `path` of global_rows x cols integers; this rank supplies the rows `gid` (ascending),
  // row-major in `values` (mesh connectivity for XDMF).
  void write_table(const std::string& path, std::size_t global_rows, std::size_t cols,
                   const std::vector<GlobalId>& gid, const std::vector<std::int64_t>& values);
  // Reads back the values of dataset `path` at ascending global ids `gid` (collective).
  std::vector<double> read_field(const std::string& path, const std::vector<GlobalId>& gid);
  // Numeric and text attributes on a group or dataset (created when missing).
  void set_attribute(const std::string& object, const std::string& name, double value);
  void set_attribute(const std::string& object, const std::string& name, const std::string& value);
  void flush();
  // Closes the file (collective). Throws RunError on every rank when any rank's close failed (data
  // that HDF5 held back could not be written: disk full, I/O error). The destructor closes silently.
  void close();
  // This rank among the writer's ranks (rank 0 writes what every rank holds, e.g. the histories).
  int rank() const;

 private:
  Communicator* comm_;
  std::int64_t file_ = -1;  // hid_t
};

// results.xdmf beside results.h5 (named `h5_name` relative to it): the zone mesh /mesh/zones on the
// gridpoints of each field group (positions x, y of that group), with the gridpoint and zone fields
// as attributes, one time step per group. Written by the calling rank alone (rank 0).
void write_xdmf(const std::string& path, const std::string& h5_name, std::size_t gridpoints, std::size_t zones,
                const std::vector<std::string>& groups, const std::vector<double>& times);

// True once a write to a results file failed (disk full, I/O error). HDF5 1.10 then cannot close
// the file, and its shutdown inside MPI_Finalize would crash: the caller must end the process
// without MPI_Finalize (std::_Exit) after reporting.
bool results_io_failed();

// Opens an existing results file for collective reading (tests, restart tools), with the file-access
// property list `file_access` as in ResultsWriter.
std::vector<double> read_field_collective(const std::string& file, std::int64_t file_access, const std::string& path,
                                          const std::vector<GlobalId>& gid);

}  // namespace archdem
