#pragma once
// summary.json's end-of-run figures, and the end summary printed for a bridge engineer.
#include <optional>
#include <string>

#include "io/summary.hpp"
#include "parallel/run_output.hpp"

namespace archdem {

struct CaseSpec;
struct RunEngine;

// The summary's figures known before the decomposition: the case, its size, the ranks.
RunSummary start_summary(const CaseSpec& global, const std::string& case_path, int ranks);

// Collective: counts the contacts and fills the end-of-run figures of `sum` (counts, hinges, the peak
// when `has_loading`, overlaps, energy, timers, per-rank work); returns the counts. Warns on rank 0
// when a contact overlapped by more than the rounding length.
RunCounts complete_summary(RunEngine& e, const CaseSpec& global, bool has_loading, RunSummary& sum);

// What the end summary shows besides summary.json's figures.
struct EndSummaryFacts {
  double width = 0;                 // full width of the bridge, m
  std::optional<RunCounts> counts;  // none when the run did not get to its end counts
  std::string outdir;
  int code = 0;  // exit status
  int ranks = 1;
};
// Rank 0: the stages, peak, hinges, contacts, wall time, and a last line naming the exit status.
void print_end_summary(const RunSummary& sum, const EndSummaryFacts& facts);

}  // namespace archdem
