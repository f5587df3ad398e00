#pragma once
// summary.json of a run (keys documented in docs/parallel.md, "Outputs"). Written by rank 0 only.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace archdem {

struct StageSummary {
  std::string name;
  std::int64_t steps = 0;
  bool equilibrium_reached = false;  // the stage's criterion met (equilibrium, or the loading stop)
  double final_ratio = 0;
  std::string stop_reason;
};

struct HingeSummary {
  int joint = -1;          // ring joint index (archdem::Hinge::joint: 0 = springing next to the first voussoir)
  double x_m = 0, y_m = 0; // pivot position, m
  std::string face;        // "intrados" or "extrados": the face the joint pivots about
  double opening_mm = 0;   // largest opening at the other face, mm
};

// Contact failure counts of one region (src/parallel/loading_monitor.hpp, ContactRegion).
struct RegionCounts {
  std::int64_t contacts = 0, cracked = 0, slipped = 0;
};

struct RunSummary {
  std::string case_name;
  int ranks = 1;
  std::int64_t steps = 0;
  double wall_time_s = 0;
  std::vector<StageSummary> stages;
  std::optional<double> peak_load_kN;            // full width; none without a loading stage
  std::optional<double> peak_load_raw_kN;        // largest raw load sample (the peak is of the smoothed load)
  std::optional<double> displacement_at_peak_mm;
  std::optional<double> max_displacement_mm;
  std::vector<HingeSummary> hinges;          // at the end of the run
  std::vector<HingeSummary> hinges_at_peak;  // at the ratio check with the peak load
  std::optional<double> first_damage_load_kN;       // first ring joint cracked or slipped in loading
  std::optional<double> first_fill_damage_load_kN;  // first fill zone yielded or cell joint failed
  std::optional<std::int64_t> cracked_contacts, slipped_contacts;
  RegionCounts ring, fill, interfaces;
  std::int64_t gridpoints = 0, zones = 0, contacts = 0;
  // Parallel run facts.
  std::int64_t remaps = 0, rebuilds = 0, edge_cut = 0;
  double rounding_m = 0;  // m, the rounding length d the overlaps below are measured against
  // Deepest contact overlap at the re-detections over the rounding length d (Solver::max_overlap);
  // above 1 the contact geometry is outside its assumptions (docs/theory-contacts.md section 4).
  double max_overlap_over_rounding = 0;
  std::optional<double> max_overlap_at_peak_over_rounding;  // the same up to the peak (loading runs)
  std::int64_t max_overlap_step = -1;
  std::int64_t damping_resums = 0;  // Solver::damping_resums
  // The energy budget at the end of the run, J/m per unit width (docs/theory.md, "Energy"): name
  // (the history's without "energy_") and value, counted from step energy_from_step.
  std::vector<std::pair<std::string, double>> energy;
  std::int64_t energy_from_step = 0;
  double imbalance = 1;
  std::vector<std::pair<std::string, double>> phase_seconds;  // rank 0's timers
  // Per rank, in rank order (the load balance of a parallel run): the zones and contacts each rank
  // computes at the end of the run (owned and ghost: a rank computes every zone and contact of its
  // local model) and its own phase timers, s. Empty on one rank.
  std::vector<std::int64_t> zones_by_rank, contacts_by_rank;
  std::vector<std::pair<std::string, std::vector<double>>> phase_seconds_by_rank;
  std::string status = "ok";  // "ok", or what went wrong
};

std::string summary_json(const RunSummary& s);
// Writes atomically (temporary file, then rename). Throws RunError when it cannot.
void write_summary(const RunSummary& s, const std::string& path);

}  // namespace archdem
