#include "run/checkpointing.hpp"

#include <csignal>
#include <cstdio>
#include <exception>
#include <limits>

#include "io/checkpoint.hpp"
#include "run/engine.hpp"
#include "run/run_options.hpp"

namespace archdem {

namespace {

volatile std::sig_atomic_t g_stop_signal = 0;

extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

}  // namespace

void install_stop_signal_handlers() {
  g_stop_signal = 0;  // a run starts with no stop pending (a process may run more than one, the tests)
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGINT, on_stop_signal);
}

int stop_signal() { return static_cast<int>(g_stop_signal); }

RunChecks::RunChecks(RunEngine& e, const RunOptions& opt, const StagePosition& position)
    : e_(e),
      position_(position),
      path_(opt.checkpoint_path),
      rewrite_line_(opt.progress_line),
      every_(opt.checkpoint_every),
      stop_after_(opt.stop_after),
      inject_nan_(opt.inject_nan),
      next_checkpoint_(every_ > 0 ? next_multiple(e.solver.steps()) : -1) {}

bool RunChecks::at_check(std::int64_t stage_step) {
  const std::int64_t steps = e_.solver.steps();
  inject_nan_if_due();
  const bool simulated = stop_after_ >= 0 && steps >= stop_after_;
  if (simulated && g_stop_signal == 0) g_stop_signal = SIGTERM;
  const bool stop = e_.comm.any(g_stop_signal != 0);
  if (stop || (next_checkpoint_ > 0 && steps >= next_checkpoint_)) {
    write_checkpoint_now(stage_step);
    last_checkpoint_ = steps;
    if (every_ > 0) next_checkpoint_ = next_multiple(steps);
  }
  interrupted_ = stop;
  return stop;
}

// The velocity of gridpoint 0 becomes NaN at the first check at or past the chosen step.
void RunChecks::inject_nan_if_due() {
  if (inject_nan_ < 0 || e_.solver.steps() < inject_nan_) return;
  Gridpoints& gp = e_.decomposition.local().model.gp;
  for (std::size_t i = 0; i < gp.size(); ++i)
    if (gp.gid[i] == 0) gp.vx[i] = std::numeric_limits<double>::quiet_NaN();
  inject_nan_ = -1;
}

void RunChecks::write_checkpoint_now(std::int64_t stage_step) {
  Decomposition& d = e_.decomposition;
  SolverState st = e_.solver.state();
  const std::vector<double>* gp_arrays[] = {&st.gravity_mass, &st.inertial_mass};
  const std::vector<double>* block_arrays[] = {&st.uacc};
  auto g = d.gather(d.local().model, gp_arrays, block_arrays);
  std::vector<double> monitor_state = e_.monitor.save();
  std::string err;
  if (e_.root()) {
    try {
      Checkpoint ck;
      checkpoint_from_model(d.global().model, ck);
      ck.contacts = std::move(g.contacts);
      ck.solver = std::move(st);
      ck.solver.gravity_mass = std::move(g.gp_arrays[0]);
      ck.solver.inertial_mass = std::move(g.gp_arrays[1]);
      ck.solver.uacc = std::move(g.block_arrays[0]);
      ck.stage_index = static_cast<std::int64_t>(position_.stage_index);
      ck.stage_step = stage_step;
      ck.done_stages = position_.done;
      ck.monitor = std::move(monitor_state);
      write_checkpoint(ck, path_);
      std::printf("%scheckpoint at step %lld: %s\n", rewrite_line_ ? "\r\033[K" : "",
                  static_cast<long long>(e_.solver.steps()), path_.c_str());
      std::fflush(stdout);  // a supervisor (or the interruption test) may act on this line
    } catch (const std::exception& ex) {
      err = ex.what();
    }
  }
  if (e_.comm.any(!err.empty())) throw RunError(e_.root() ? err : "checkpoint failed on rank 0");
}

}  // namespace archdem
