// The run driver's rules that need no solver: archdem-mpi's command line (values, defaults, the
// errors that exit 2), the stage loop's budgets and exit status 3, the progress line's durations.
#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <vector>

#include "archdem/case.hpp"
#include "archdem/solver.hpp"
#include "run/progress.hpp"
#include "run/run_options.hpp"
#include "run/stages.hpp"

namespace archdem {
namespace {

// Parses `args` (the program name first) without printing anything.
ParsedRunOptions parse(std::vector<std::string> args) {
  args.insert(args.begin(), "archdem-mpi");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  return parse_run_options(static_cast<int>(argv.size()), argv.data(), false);
}

void expect_usage_error(std::vector<std::string> args) {
  const ParsedRunOptions p = parse(args);
  EXPECT_FALSE(p.options.has_value());
  EXPECT_EQ(p.exit_code, 2);
}

TEST(RunOptions, CaseAloneTakesTheDefaults) {
  const ParsedRunOptions p = parse({"cases/bridge.h5"});
  ASSERT_TRUE(p.options.has_value());
  const RunOptions& o = *p.options;
  EXPECT_EQ(o.case_path, "cases/bridge.h5");
  EXPECT_EQ(o.outdir, "cases/bridge");  // the case name beside the case file
  EXPECT_EQ(o.checkpoint_path, "cases/bridge/checkpoint.h5");
  EXPECT_EQ(o.max_steps, -1);
  EXPECT_EQ(o.checkpoint_every, 100000);
  EXPECT_EQ(o.stop_after, -1);
  EXPECT_EQ(o.inject_nan, -1);
  EXPECT_TRUE(o.restart.empty());
  EXPECT_FALSE(o.quiet);
}

TEST(RunOptions, ValuesAreRead) {
  const ParsedRunOptions p =
      parse({"--max-steps", "600", "-o", "out", "c.h5", "--checkpoint-every", "0", "--stop-after-steps", "250",
             "--test-inject-nan", "7", "--restart", "ck.h5", "--progress", "line"});
  ASSERT_TRUE(p.options.has_value());
  const RunOptions& o = *p.options;
  EXPECT_EQ(o.case_path, "c.h5");
  EXPECT_EQ(o.outdir, "out");
  EXPECT_EQ(o.checkpoint_path, "out/checkpoint.h5");  // follows -o
  EXPECT_EQ(o.max_steps, 600);
  EXPECT_EQ(o.checkpoint_every, 0);
  EXPECT_EQ(o.stop_after, 250);
  EXPECT_EQ(o.inject_nan, 7);
  EXPECT_EQ(o.restart, "ck.h5");
  EXPECT_TRUE(o.progress_line);
  EXPECT_FALSE(o.quiet);
}

TEST(RunOptions, ProgressModes) {
  EXPECT_TRUE(parse({"c.h5", "--quiet"}).options->quiet);
  EXPECT_TRUE(parse({"c.h5", "--progress", "none"}).options->quiet);
  EXPECT_FALSE(parse({"c.h5", "--progress", "log"}).options->progress_line);
  EXPECT_TRUE(parse({"c.h5", "--progress", "line", "--checkpoint", "x/ck.h5"}).options->progress_line);
  EXPECT_EQ(parse({"c.h5", "--checkpoint", "x/ck.h5"}).options->checkpoint_path, "x/ck.h5");
}

TEST(RunOptions, HelpAndVersionAskForNoRun) {
  for (const char* a : {"-h", "--help", "--version"}) {
    const ParsedRunOptions p = parse({"c.h5", a, "--no-such-option"});  // stops at the first
    EXPECT_FALSE(p.options.has_value()) << a;
    EXPECT_EQ(p.exit_code, 0) << a;
  }
}

TEST(RunOptions, ErrorsExit2) {
  expect_usage_error({});                                   // no case file
  expect_usage_error({"--max-steps", "10"});                // still no case file
  expect_usage_error({"a.h5", "b.h5"});                     // two case files
  expect_usage_error({"c.h5", "--frobnicate"});             // unknown option
  expect_usage_error({"c.h5", "-o"});                       // a value missing
  expect_usage_error({"c.h5", "--max-steps", "-1"});        // negative count
  expect_usage_error({"c.h5", "--max-steps", "12x"});       // trailing characters
  expect_usage_error({"c.h5", "--checkpoint-every", "a"});
  expect_usage_error({"c.h5", "--stop-after-steps", "-3"});
  expect_usage_error({"c.h5", "--test-inject-nan", "x"});
  expect_usage_error({"c.h5", "--progress", "loud"});
}

TEST(StageLoop, StepBudgetOfTheRun) {
  EXPECT_EQ(run_step_budget(-1, 12345), -1);  // no --max-steps: the stages' own budgets
  EXPECT_EQ(run_step_budget(600, 0), 600);
  EXPECT_EQ(run_step_budget(600, 450), 150);
  EXPECT_EQ(run_step_budget(600, 600), 0);  // spent: the loop ends before the next stage
}

TEST(StageLoop, ResumedStageStartsAfterTheCheckpointsSteps) {
  const ResumePoint fresh;
  EXPECT_EQ(first_stage_step(0, fresh), 1);
  EXPECT_EQ(first_stage_step(1, fresh), 1);
  const ResumePoint restart{1, 200};
  EXPECT_EQ(first_stage_step(1, restart), 201);
  EXPECT_EQ(first_stage_step(2, restart), 1);  // the stages after it start from their first step
}

StageResult result(const std::string& name, std::int64_t steps, bool reached) {
  StageResult r;
  r.name = name;
  r.steps = steps;
  r.reached = reached;
  r.final_ratio = 0.5;
  r.stop_reason = reached ? "equilibrium" : "step limit";
  return r;
}

TEST(StageLoop, SpentBudgetOfAStageWithACriterionIsExit3) {
  StageSpec gravity;
  gravity.name = "gravity";
  gravity.max_steps = 1000;
  EXPECT_EQ(spent_budget_status(gravity, result("gravity", 1000, false), -1, 1000),
            "stage 'gravity' used its whole step budget (1000 steps) without reaching equilibrium (ratio 0.500000)");
  EXPECT_EQ(spent_budget_status(gravity, result("gravity", 400, true), -1, 400), "");
  // --max-steps cut the stage short: not the stage's own budget.
  EXPECT_EQ(spent_budget_status(gravity, result("gravity", 600, false), 600, 600), "");
  // --max-steps beyond the stage's budget does not excuse it.
  EXPECT_NE(spent_budget_status(gravity, result("gravity", 1000, false), 5000, 1000), "");

  StageSpec platen;
  platen.name = "platen";
  platen.kind = StageKind::Loading;
  platen.max_steps = 300;
  // A loading stage without a criterion just runs its steps.
  EXPECT_EQ(spent_budget_status(platen, result("platen", 300, false), -1, 1300), "");
  platen.load_drop = 0.2;
  EXPECT_EQ(spent_budget_status(platen, result("platen", 300, false), -1, 1300),
            "stage 'platen' used its whole step budget (300 steps) without meeting its stop criterion (ratio "
            "0.500000)");
  platen.load_drop = 0;
  platen.max_displacement = 0.01;
  EXPECT_NE(spent_budget_status(platen, result("platen", 300, false), -1, 1300), "");
}

TEST(ProgressLine, Durations) {
  EXPECT_EQ(format_duration(0), "0s");
  EXPECT_EQ(format_duration(42.4), "42s");
  EXPECT_EQ(format_duration(59.6), "1m00s");  // rounded to the second first
  EXPECT_EQ(format_duration(200), "3m20s");
  EXPECT_EQ(format_duration(3900), "1h05m");
  EXPECT_EQ(format_duration(-1), "?");
  EXPECT_EQ(format_duration(2e7), "?");
  EXPECT_EQ(format_duration(std::numeric_limits<double>::quiet_NaN()), "?");
}

}  // namespace
}  // namespace archdem
