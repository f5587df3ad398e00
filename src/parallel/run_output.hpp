#pragma once
// Field output and end-of-run counts of a decomposed run (collective).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace archdem {

class Decomposition;
class MpiCommunicator;
class ResultsWriter;
class Solver;

struct RunCounts {
  std::int64_t contacts = 0;  // contacts in the list at the end
  std::int64_t cracked = 0;   // opened in tension at some time (kContactTension)
  std::int64_t slipped = 0;   // slipped at some time (kContactSlipPast)
  double max_displacement = 0;  // largest |u| of any gridpoint, m
  // By region (ContactRegion of src/parallel/loading_monitor.hpp: ring, fill, interface):
  // contacts, cracked, slipped.
  std::int64_t region[3][3] = {};
  // Cracked and slipped counts by InterfaceKind (0 mortar = ring joints, 1 ring-backfill,
  // 2 backfill-backfill, 3 platen-backfill, 4 generic).
  std::array<std::int64_t, 5> cracked_by_interface{}, slipped_by_interface{};
};
constexpr int kInterfaceKinds = 5;

RunCounts count_run(const Decomposition& d, MpiCommunicator& comm);

// /mesh/zones (zones x 3 gridpoint gids), /mesh/x0, /mesh/y0 (reference positions), by gid.
void write_mesh(ResultsWriter& w, Decomposition& d);

// Writes, under `group`: gridpoints/{x,y,ux,uy,vx,vy} and zones/{sxx,syy,sxy,szz,state} by gid, and
// contacts/{corner,block_b,fn,fs,us,gap,nx,ny,state} in global key order (corner gid, block_b gid);
// attributes step and time.
void write_fields(ResultsWriter& w, Decomposition& d, MpiCommunicator& comm, const std::string& group,
                  const Solver& s);

// Field loads (`field_loads` of the case, N, increasing) to write at this ratio check: the indices i
// with peak_before < loads[i] <= peak_now, where peak_now is the loading stage's running peak and
// peak_before its value at the previous check (or as restored at a restart, so that a restarted run
// does not write again the loads passed before its checkpoint).
std::vector<std::size_t> crossed_field_loads(const std::vector<double>& loads, double peak_before, double peak_now);
// The field group of a field load: "/fields/load_100kN" for 1e5 N (kN, 6 significant digits).
std::string field_load_group(double load);

}  // namespace archdem
