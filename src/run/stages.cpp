#include "run/stages.hpp"

#include <cstdio>
#include <numbers>

#include "io/summary.hpp"
#include "run/checkpointing.hpp"
#include "run/engine.hpp"
#include "run/field_output.hpp"
#include "run/progress.hpp"
#include "run/run_options.hpp"

namespace archdem {

StageSummary stage_summary(const StageResult& r) {
  return {r.name, r.steps, r.reached, r.final_ratio, r.stop_reason};
}

namespace {

void print_stage_end(const StageSpec& st, const StageResult& r, const Solver& s) {
  std::printf("stage %s: %lld steps, %s, ratio %.3e\n", r.name.c_str(), static_cast<long long>(r.steps),
              r.stop_reason.c_str(), r.final_ratio);
  if (s.alpha_cap() > 0 && st.kind == StageKind::Equilibrium)
    std::printf("damping: adaptive alpha bounded by 2 omega_1 = %.4g 1/s (omega_1 = %.4g rad/s, f_1 = %.3g Hz, "
                "Rayleigh estimate from the self-weight deflection)\n", s.alpha_cap(), 0.5 * s.alpha_cap(),
                0.25 * s.alpha_cap() / std::numbers::pi);
}

// Stage `k` from stage step `first`. False ends the loop (failure or interruption).
bool run_one_stage(std::size_t k, const StageSpec& st, std::int64_t budget, std::int64_t first,
                   const RunOptions& opt, StageLoopParts parts, std::vector<StageSummary>& summary_stages,
                   StagesOutcome& out) {
  Solver& s = parts.engine.solver;
  if (st.kind == StageKind::Loading && first == 1) parts.engine.monitor.start_loading_stage();
  // A loading stage that has begun reports its peak, however it ends (done, failed, interrupted).
  out.has_loading = out.has_loading || st.kind == StageKind::Loading;
  StageResult r;
  try {
    r = s.run_stage(st, budget, first);
  } catch (const RunError& e) {
    // The solver's guards agree over ranks (Communicator::any), so every rank is here. Keep the
    // last good checkpoint (no new one of a broken state) and still write the histories.
    out.run_failure = e.what();
    return false;
  }
  if (parts.checks.interrupted()) {
    out.code = 5;
    out.status = "interrupted by signal " + std::to_string(stop_signal()) + " at step " + std::to_string(s.steps()) +
                 "; checkpoint " + opt.checkpoint_path;
    return false;
  }
  if (parts.engine.root()) {
    parts.line.end_line();
    print_stage_end(st, r, s);
  }
  parts.position.done.push_back(r);
  summary_stages.push_back(stage_summary(r));
  parts.fields.write_stage_end(k, st);
  if (out.code == 0) {
    std::string spent = spent_budget_status(st, r, opt.max_steps, s.steps());
    if (!spent.empty()) {
      out.code = 3;
      out.status = std::move(spent);
    }
  }
  return true;
}

}  // namespace

std::int64_t run_step_budget(std::int64_t max_steps, std::int64_t steps_done) {
  return max_steps >= 0 ? max_steps - steps_done : -1;
}

std::int64_t first_stage_step(std::size_t k, ResumePoint resume) {
  return k == resume.stage ? resume.stage_steps_done + 1 : 1;
}

std::string spent_budget_status(const StageSpec& st, const StageResult& r, std::int64_t max_steps,
                                std::int64_t steps_done) {
  const bool truncated = max_steps >= 0 && steps_done >= max_steps && !r.reached;
  const bool criterion = st.kind == StageKind::Equilibrium || st.max_displacement > 0 || st.load_drop > 0;
  if (!criterion || r.reached || truncated) return {};
  return "stage '" + st.name + "' used its whole step budget (" + std::to_string(st.max_steps) + " steps) without " +
         (st.kind == StageKind::Equilibrium ? "reaching equilibrium (ratio " : "meeting its stop criterion (ratio ") +
         std::to_string(r.final_ratio) + ")";
}

void connect_solver_callbacks(StageLoopParts parts) {
  RunChecks& checks = parts.checks;
  parts.engine.solver.at_check = [&checks](const StageSpec&, std::int64_t k) { return checks.at_check(k); };
  FieldOutput& fields = parts.fields;
  LoadingMonitor& monitor = parts.engine.monitor;
  Solver& solver = parts.engine.solver;
  ProgressLine& line = parts.line;
  solver.progress = [&fields, &monitor, &solver, &line](const StageSpec& st, const Solver& s) {
    fields.at_check(st, s);
    monitor.at_check(solver, st);
    line.at_check(st, s);
  };
}

StagesOutcome run_stages(const std::vector<StageSpec>& stages, const RunOptions& opt, ResumePoint resume,
                         StageLoopParts parts, std::vector<StageSummary>& summary_stages) {
  StagesOutcome out;
  for (std::size_t k = 0; k < resume.stage; ++k)
    out.has_loading = out.has_loading || stages[k].kind == StageKind::Loading;
  const Solver& s = parts.engine.solver;
  for (std::size_t k = resume.stage; k < stages.size(); ++k) {
    parts.position.stage_index = k;
    const std::int64_t budget = run_step_budget(opt.max_steps, s.steps());
    if (budget == 0) break;
    if (!run_one_stage(k, stages[k], budget, first_stage_step(k, resume), opt, parts, summary_stages, out)) break;
  }
  return out;
}

}  // namespace archdem
