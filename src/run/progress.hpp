#pragma once
// The progress line of a run (rank 0): on a terminal one line rewritten every 0.5 s, otherwise a
// compact log line every 10 s, with an ETA. Values from the recorded histories, so no collective
// call is needed.
#include <chrono>
#include <cstdint>
#include <string>

namespace archdem {

class Solver;
struct StageSpec;

// "1h05m", "3m20s", "42s"; "?" for a negative or absurd duration.
std::string format_duration(double seconds);

class ProgressLine {
 public:
  // `show`: print at all (rank 0 and not --quiet); `rewrite`: one rewritten line (a terminal).
  ProgressLine(const Solver& s, bool show, bool rewrite);
  // At every ratio check (Solver::progress).
  void at_check(const StageSpec& st, const Solver& s);
  // Ends a rewritten line before other output.
  void end_line();

 private:
  // The stage's start as the line first saw it: the rate and the ETA are of this stage.
  struct StageStart {
    const StageSpec* stage = nullptr;
    std::chrono::steady_clock::time_point time;
    std::int64_t steps = 0;
    double displacement = 0;  // platen displacement at the stage's first progress call
  };
  std::string eta(const StageSpec& st, const Solver& s, double displacement, double wall, double rate) const;
  double last_value(const Solver& s, int history) const;

  bool show_, rewrite_;
  int h_load_, h_disp_;  // indices of the platen histories, -1 when the case does not record them
  std::chrono::steady_clock::time_point last_print_;
  StageStart start_;
  bool line_open_ = false;
};

}  // namespace archdem
