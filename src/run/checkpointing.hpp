#pragma once
// Checkpoints of a run and what the solver does at every ratio check besides its own criteria:
// stop signals (SIGTERM, SIGINT: checkpoint, then stop), periodic checkpoints, and the test
// injection of a NaN (docs/robustness.md).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "archdem/solver.hpp"

namespace archdem {

struct RunEngine;
struct RunOptions;

// The handlers only note the signal; the run acts on it at its next ratio check. Clears a stop
// left by an earlier run in the same process.
void install_stop_signal_handlers();
int stop_signal();  // the signal received (or simulated by --stop-after-steps), 0 when none

// Where the stage loop is: what a checkpoint records besides the state.
struct StagePosition {
  std::size_t stage_index = 0;     // the stage being run
  std::vector<StageResult> done;   // the stages finished (at a restart: those of the checkpoint too)
};

// The solver's at_check (collective, every rank at every ratio check).
class RunChecks {
 public:
  RunChecks(RunEngine& e, const RunOptions& opt, const StagePosition& position);
  // At stage step `stage_step`; true stops the stage (interrupted).
  bool at_check(std::int64_t stage_step);
  bool interrupted() const { return interrupted_; }
  // Step of the last checkpoint this run wrote, -1 when none.
  std::int64_t last_checkpoint() const { return last_checkpoint_; }

 private:
  void inject_nan_if_due();
  // Collective: the whole state by gid, written by rank 0, atomically; RunError on every rank when
  // the write fails.
  void write_checkpoint_now(std::int64_t stage_step);
  std::int64_t next_multiple(std::int64_t steps) const { return (steps / every_ + 1) * every_; }

  RunEngine& e_;
  const StagePosition& position_;
  std::string path_;
  bool rewrite_line_;          // the progress line is rewritten in place: clear it first
  std::int64_t every_;         // checkpoint interval, 0 = none
  std::int64_t stop_after_;    // simulated SIGTERM at the first check at or past this step, -1 = none
  std::int64_t inject_nan_;    // -1 = none (or done)
  std::int64_t next_checkpoint_;
  std::int64_t last_checkpoint_ = -1;
  bool interrupted_ = false;
};

}  // namespace archdem
