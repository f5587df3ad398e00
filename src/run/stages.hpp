#pragma once
// The stage loop of a run: each stage of the case from the start (or the restart point) until the
// step budget, a failure or an interruption, with the fields at each stage's end.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace archdem {

class FieldOutput;
class ProgressLine;
class RunChecks;
struct RunEngine;
struct RunOptions;
struct StagePosition;
struct StageResult;
struct StageSpec;
struct StageSummary;

// Where the loop starts: stage 0, or the checkpoint's stage and its steps already done.
struct ResumePoint {
  std::size_t stage = 0;
  std::int64_t stage_steps_done = 0;
};

// The parts of a run the loop drives (the solver's callbacks are connected to them).
struct StageLoopParts {
  RunEngine& engine;
  RunChecks& checks;
  FieldOutput& fields;
  ProgressLine& line;
  StagePosition& position;  // updated as stages finish
};

struct StagesOutcome {
  bool has_loading = false;  // a loading stage has begun: the summary reports its peak
  int code = 0;              // 3 a stage used its step budget, 5 interrupted
  std::string status;        // why, for codes 3 and 5
  std::string run_failure;   // a RunError met by every rank at once (instability, NaN)
};

// The rules of the loop, apart so that they can be tested without a solver.
// The steps left of the run's --max-steps after `steps_done` (0 ends the loop), -1 = no limit.
std::int64_t run_step_budget(std::int64_t max_steps, std::int64_t steps_done);
// The first stage step of stage `k`: after the checkpoint's steps in the stage it resumes, else 1.
std::int64_t first_stage_step(std::size_t k, ResumePoint resume);
// The summary.json entry of a finished stage.
StageSummary stage_summary(const StageResult& r);

// Why a finished stage gives exit status 3: a stage with a criterion (equilibrium, displacement
// limit, load drop) spent its own step budget without meeting it; not when the run's --max-steps
// cut it short. Empty when it does not.
std::string spent_budget_status(const StageSpec& st, const StageResult& r, std::int64_t max_steps,
                                std::int64_t steps_done);

// Connects Solver::at_check and Solver::progress to the checks, the fields, the loading monitor and
// the progress line, in that order at each check.
void connect_solver_callbacks(StageLoopParts parts);

// Runs the stages from `resume`; appends each finished stage to `summary_stages`.
StagesOutcome run_stages(const std::vector<StageSpec>& stages, const RunOptions& opt, ResumePoint resume,
                         StageLoopParts parts, std::vector<StageSummary>& summary_stages);

}  // namespace archdem
