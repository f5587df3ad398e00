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
  std::string joint;
  double x_m = 0;
  std::string face;
};

struct RunSummary {
  std::string case_name;
  int ranks = 1;
  std::int64_t steps = 0;
  double wall_time_s = 0;
  std::vector<StageSummary> stages;
  std::optional<double> peak_load_kN;            // full width; none without a loading stage
  std::optional<double> displacement_at_peak_mm;
  std::optional<double> max_displacement_mm;
  std::vector<HingeSummary> hinges;
  std::optional<std::int64_t> cracked_contacts, slipped_contacts;
  std::int64_t gridpoints = 0, zones = 0, contacts = 0;
  // Parallel run facts.
  std::int64_t remaps = 0, rebuilds = 0, edge_cut = 0;
  double imbalance = 1;
  std::vector<std::pair<std::string, double>> phase_seconds;  // rank 0's timers
  std::string status = "ok";  // "ok", or what went wrong
};

std::string summary_json(const RunSummary& s);
// Writes atomically (temporary file, then rename). Throws RunError when it cannot.
void write_summary(const RunSummary& s, const std::string& path);

}  // namespace archdem
