#pragma once
// The command line of archdem-mpi (usage text in run_options.cpp, exit statuses in docs/robustness.md).
#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>

namespace archdem {

struct RunOptions {
  std::string case_path;
  std::string outdir;           // default: the case name beside the case file
  std::string restart;          // checkpoint to continue from; empty = a fresh run
  std::string checkpoint_path;  // default: OUTDIR/checkpoint.h5
  std::int64_t max_steps = -1;  // steps in total; -1 = the stages' own budgets
  std::int64_t checkpoint_every = 100000;  // 0 = only on a stop signal
  std::int64_t stop_after = -1;  // act as if SIGTERM arrived at the first check at or past this step
  std::int64_t inject_nan = -1;  // test of the runtime guard: a NaN velocity at this step
  bool quiet = false;            // no progress line
  bool progress_line = false;    // progress as one rewritten line (a terminal), else log lines
};

// The options, or (no options) the exit status of a command line that asks for no run: 0 for
// --help and --version, 2 for an error. Only when `print` (rank 0) does it print help, version or
// the error with the usage.
struct ParsedRunOptions {
  std::optional<RunOptions> options;
  int exit_code = 0;
};
ParsedRunOptions parse_run_options(int argc, const char* const* argv, bool print);

void print_run_usage(std::FILE* out);

}  // namespace archdem
