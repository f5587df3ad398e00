#include "run/progress.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

#include "archdem/solver.hpp"

namespace archdem {

std::string format_duration(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  char buf[32];
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

namespace {

// Index of the history `name` in the solver's list, -1 when the case does not record it.
int history_index(const std::vector<History>& h, const std::string& name) {
  for (std::size_t i = 0; i < h.size(); ++i)
    if (h[i].name == name) return static_cast<int>(i);
  return -1;
}

}  // namespace

ProgressLine::ProgressLine(const Solver& s, bool show, bool rewrite)
    : show_(show),
      rewrite_(rewrite),
      h_load_(history_index(s.histories(), "platen_reaction")),
      h_disp_(history_index(s.histories(), "platen_uy")),
      last_print_(std::chrono::steady_clock::now()) {
  start_.time = last_print_;
  start_.steps = s.steps();
}

double ProgressLine::last_value(const Solver& s, int history) const {
  const auto& h = s.histories();
  return history >= 0 && !h[history].values.empty() ? h[history].values.back() : 0;
}

// A loading stage with a displacement limit: from the platen's speed so far; otherwise the time to
// the stage's step budget (an upper bound: equilibrium may come sooner).
std::string ProgressLine::eta(const StageSpec& st, const Solver& s, double disp, double wall, double rate) const {
  const std::int64_t stage_step = s.steps() - start_.steps;
  if (st.kind == StageKind::Loading && st.max_displacement > 0 && h_disp_ >= 0 && wall > 1 &&
      disp != start_.displacement) {
    // The stop is on the group's displacement (reset to 0 at the stage start unless the stage
    // keeps displacements).
    const double speed = std::abs(disp - start_.displacement) / wall;
    return format_duration((st.max_displacement - std::abs(disp)) / speed);
  }
  if (!(rate > 0)) return "?";
  std::string bound = "<";  // appended, not "<" + string: GCC 12 warns falsely (-Wrestrict) on that
  bound += format_duration(static_cast<double>(st.max_steps - stage_step) / rate);
  return bound;
}

void ProgressLine::at_check(const StageSpec& st, const Solver& s) {
  if (!show_) return;
  const auto now = std::chrono::steady_clock::now();
  const double disp = last_value(s, h_disp_);
  if (start_.stage != &st) start_ = {&st, now, s.steps(), disp};
  if (std::chrono::duration<double>(now - last_print_).count() < (rewrite_ ? 0.5 : 10.0)) return;
  last_print_ = now;
  const double wall = std::chrono::duration<double>(now - start_.time).count();
  const double rate = wall > 0 ? static_cast<double>(s.steps() - start_.steps) / wall : 0;
  const double load = last_value(s, h_load_);
  char buf[256];
  std::snprintf(buf, sizeof buf, "[%s] step %lld  platen %.3f mm  load %.1f kN  ratio %.2e  %.0f steps/s  ETA %s",
                st.name.c_str(), static_cast<long long>(s.steps()), disp * 1e3, load * 1e-3, s.ratio(), rate,
                eta(st, s, disp, wall, rate).c_str());
  if (rewrite_) {
    std::printf("\r%-100s", buf);
    line_open_ = true;
  } else {
    std::printf("%s\n", buf);
  }
  std::fflush(stdout);
}

void ProgressLine::end_line() {
  if (line_open_) std::printf("\n");
  line_open_ = false;
}

}  // namespace archdem
