#include "run/end_summary.hpp"

#include <cstdio>

#include "run/engine.hpp"
#include "run/progress.hpp"

namespace archdem {

namespace {

std::vector<HingeSummary> hinge_summaries(const std::vector<Hinge>& hs) {
  std::vector<HingeSummary> out;
  for (const Hinge& h : hs) out.push_back({h.joint, h.x, h.y, h.face, h.opening * 1e3});
  return out;
}

void summarise_counts(const RunCounts& counts, const Solver& s, RunSummary& sum) {
  sum.steps = s.steps();
  sum.contacts = counts.contacts;
  sum.cracked_contacts = counts.cracked;
  sum.slipped_contacts = counts.slipped;
  sum.max_displacement_mm = counts.max_displacement * 1e3;
  RegionCounts* regions[] = {&sum.ring, &sum.fill, &sum.interfaces};
  for (int r = 0; r < 3; ++r) *regions[r] = {counts.region[r][0], counts.region[r][1], counts.region[r][2]};
}

void summarise_loading(RunEngine& e, RunSummary& sum) {
  const Solver& s = e.solver;
  sum.peak_load_kN = s.peak_load() * 1e-3;
  sum.peak_load_raw_kN = s.peak_load_raw() * 1e-3;
  sum.displacement_at_peak_mm = s.displacement_at_peak() * 1e3;
  sum.hinges_at_peak = hinge_summaries(e.monitor.hinges_at_peak());
  if (e.monitor.first_damage_load()) sum.first_damage_load_kN = *e.monitor.first_damage_load() * 1e-3;
  if (e.monitor.first_fill_damage_load()) sum.first_fill_damage_load_kN = *e.monitor.first_fill_damage_load() * 1e-3;
}

void summarise_overlaps(const Solver& s, double rounding, bool has_loading, bool root, RunSummary& sum) {
  sum.max_overlap_over_rounding = s.max_overlap() / rounding;
  sum.rounding_m = rounding;
  sum.max_overlap_step = s.max_overlap_step();
  if (has_loading) sum.max_overlap_at_peak_over_rounding = s.max_overlap_at_peak() / rounding;
  if (root && sum.max_overlap_over_rounding > 1.0)
    std::printf("warning: a contact overlapped by %.3g mm at step %lld, %.2f x the rounding length d = %.3g mm: "
                "the contact geometry assumes overlaps below d (docs/theory-contacts.md section 4); "
                "stiffer joints or a larger [numerics] rounding are needed for this load\n",
                s.max_overlap() * 1e3, static_cast<long long>(s.max_overlap_step()), sum.max_overlap_over_rounding,
                rounding * 1e3);
}

// Collective (more than one rank): each rank's work and timers, to see the load balance (a rank
// that waits shows it in "reductions" and "halo-forward").
void summarise_ranks(RunEngine& e, RunSummary& sum) {
  const Model& local = e.decomposition.local().model;
  const auto& seconds = e.solver.phase_seconds();
  std::vector<double> mine{static_cast<double>(local.zones.size()), static_cast<double>(local.contacts.size())};
  for (int p = 0; p < kPhaseCount; ++p) mine.push_back(seconds[p]);
  const std::vector<double> all = e.comm.allgatherv(mine);
  const std::size_t w = mine.size();
  for (std::size_t r = 0; r * w < all.size(); ++r) {
    sum.zones_by_rank.push_back(static_cast<std::int64_t>(all[r * w]));
    sum.contacts_by_rank.push_back(static_cast<std::int64_t>(all[r * w + 1]));
  }
  for (int p = 0; p < kPhaseCount; ++p) {
    std::vector<double> v;
    for (std::size_t r = 0; r * w < all.size(); ++r) v.push_back(all[r * w + 2 + p]);
    sum.phase_seconds_by_rank.emplace_back(phase_name(p), std::move(v));
  }
}

void print_counts(const RunCounts& c) {
  std::printf("contacts        %lld: cracked %lld (ring %lld, ring-fill %lld, fill %lld), slipped %lld (ring %lld, "
              "ring-fill %lld, fill %lld)\n",
              static_cast<long long>(c.contacts), static_cast<long long>(c.cracked),
              static_cast<long long>(c.cracked_by_interface[0]), static_cast<long long>(c.cracked_by_interface[1]),
              static_cast<long long>(c.cracked_by_interface[2]), static_cast<long long>(c.slipped),
              static_cast<long long>(c.slipped_by_interface[0]), static_cast<long long>(c.slipped_by_interface[1]),
              static_cast<long long>(c.slipped_by_interface[2]));
  std::printf("max displacement %.3f mm\n", c.max_displacement * 1e3);
}

// The last line names the exit status (see --help): an interruption (5) left a checkpoint to
// resume from, a spent step budget (3) is not a failure of the run.
const char* outcome_word(int code) {
  return code == 0   ? "done"
         : code == 5 ? "INTERRUPTED (checkpoint written)"
         : code == 3 ? "STOPPED (step budget used before the criterion)"
                     : "FAILED";
}

}  // namespace

RunSummary start_summary(const CaseSpec& global, const std::string& case_path, int ranks) {
  RunSummary sum;
  sum.case_name = global.model.name.empty() ? case_path : global.model.name;
  sum.ranks = ranks;
  sum.gridpoints = static_cast<std::int64_t>(global.model.gp.size());
  sum.zones = static_cast<std::int64_t>(global.model.zones.size());
  return sum;
}

RunCounts complete_summary(RunEngine& e, const CaseSpec& global, bool has_loading, RunSummary& sum) {
  const Solver& s = e.solver;
  const RunCounts counts = count_run(e.decomposition, e.comm);
  summarise_counts(counts, s, sum);
  sum.hinges = hinge_summaries(e.monitor.hinges_now());
  if (has_loading) summarise_loading(e, sum);
  sum.remaps = s.remaps();
  if (global.model.rounding > 0) summarise_overlaps(s, global.model.rounding, has_loading, e.root(), sum);
  sum.rebuilds = e.decomposition.rebuilds();
  sum.damping_resums = s.damping_resums();
  sum.energy = s.energy_budget();
  sum.energy_from_step = s.energy_from_step();
  for (int p = 0; p < kPhaseCount; ++p) sum.phase_seconds.emplace_back(phase_name(p), s.phase_seconds()[p]);
  if (e.comm.size() > 1) summarise_ranks(e, sum);
  return counts;
}

void print_end_summary(const RunSummary& sum, const EndSummaryFacts& facts) {
  std::printf("\n---- summary ----\n");
  for (const auto& st : sum.stages)
    std::printf("stage %-12s %9lld steps  %s\n", st.name.c_str(), static_cast<long long>(st.steps), st.stop_reason.c_str());
  if (sum.peak_load_kN)
    std::printf("peak load       %.1f kN (full width %.3g m) at platen displacement %.2f mm\n", *sum.peak_load_kN,
                facts.width, sum.displacement_at_peak_mm.value_or(0));
  if (!sum.hinges.empty()) {
    std::printf("hinges         ");
    for (const auto& h : sum.hinges) std::printf(" joint %d at x = %.3f m (%s);", h.joint, h.x_m, h.face.c_str());
    std::printf("\n");
  }
  if (facts.counts) print_counts(*facts.counts);
  std::printf("wall time       %s (%.2f s)\n", format_duration(sum.wall_time_s).c_str(), sum.wall_time_s);
  if (facts.counts) std::printf("results         %s/results.h5, results.xdmf, summary.json\n", facts.outdir.c_str());
  std::printf("%s: %lld steps in %.2f s on %d rank(s)\n", outcome_word(facts.code),
              static_cast<long long>(sum.steps), sum.wall_time_s, facts.ranks);
}

}  // namespace archdem
