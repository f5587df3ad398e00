#include "run/run.hpp"

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <optional>

#include "archdem/case_file.hpp"
#include "io/checkpoint.hpp"
#include "io/results_writer.hpp"
#include "io/summary.hpp"
#include "parallel/parallel_file_access.hpp"
#include "run/checkpointing.hpp"
#include "run/end_summary.hpp"
#include "run/engine.hpp"
#include "run/field_output.hpp"
#include "run/progress.hpp"
#include "run/stages.hpp"

namespace archdem {

namespace {

// The case of the run, with the checkpoint's state in it when the run continues one.
struct LoadedCase {
  CaseSpec global;
  std::optional<Checkpoint> restart;
  const Checkpoint* restart_point() const { return restart ? &*restart : nullptr; }
};

// How the run went on this rank, for the summary and the exit status.
struct RunRecord {
  int code = 0;
  std::string error;                // this rank's error, reported at the end
  std::string run_failure;          // a RunError met by every rank at once (instability, NaN)
  std::optional<RunCounts> counts;  // once the run got to its end counts
};

// Every collective phase ends with an agreement, so that a failure on one rank stops all of them.
// False when a rank failed: the failure is reported (every rank reads the same case, so when rank 0
// failed its message stands for all).
bool all_ranks_ok(MpiCommunicator& comm, const std::string& error) {
  if (!comm.any(!error.empty())) return true;
  const bool root = comm.rank() == 0;
  const bool root_failed = comm.any(root && !error.empty());
  if (!error.empty() && (root || !root_failed))
    std::fprintf(stderr, "archdem-mpi: error%s: %s\n", root ? "" : (" (rank " + std::to_string(comm.rank()) + ")").c_str(),
                 error.c_str());
  return false;
}

std::optional<LoadedCase> read_case_and_checkpoint(const RunOptions& opt, MpiCommunicator& comm) {
  LoadedCase c;
  std::string error;
  try {
    c.global = read_case(opt.case_path);
    if (!opt.restart.empty()) {
      c.restart = read_checkpoint(opt.restart);
      checkpoint_to_model(*c.restart, c.global.model);
      if (c.restart->stage_index < 0 || c.restart->stage_index > static_cast<std::int64_t>(c.global.stages.size()))
        throw InputError("checkpoint '" + opt.restart + "': stage index out of range for this case");
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (!all_ranks_ok(comm, error)) return std::nullopt;
  return c;
}

// Rank 0 creates the output folder and announces the run.
bool prepare_output(const RunOptions& opt, MpiCommunicator& comm, const CaseSpec& global) {
  const bool root = comm.rank() == 0;
  std::string error;
  if (root) {
    try {
      std::filesystem::create_directories(opt.outdir);
    } catch (const std::exception& e) {
      error = "cannot create output folder '" + opt.outdir + "': " + e.what();
    }
  }
  if (!all_ranks_ok(comm, error)) return false;
  if (root)
    std::printf("archdem-mpi %s: case %s (%s), %d rank(s), output %s\n", ARCHDEM_VERSION, opt.case_path.c_str(),
                global.model.name.c_str(), comm.size(), opt.outdir.c_str());
  return true;
}

// The restart point, the contact balance (held contacts per rank against the total; collective)
// and the time step.
void announce_start(RunEngine& e, const RunOptions& opt, const Checkpoint* restart) {
  const bool root = e.root();
  if (root && restart)
    std::printf("restart from %s at step %lld (stage %lld, stage step %lld)\n", opt.restart.c_str(),
                static_cast<long long>(e.solver.steps()), static_cast<long long>(restart->stage_index),
                static_cast<long long>(restart->stage_step));
  double held = static_cast<double>(e.decomposition.local().model.contacts.size());
  std::int64_t total = static_cast<std::int64_t>(e.decomposition.reported_contacts().size());
  e.comm.max(std::span<double>(&held, 1));
  e.comm.sum(std::span<std::int64_t>(&total, 1));
  if (root) std::printf("contacts: %lld, at most %.0f held by one rank\n", static_cast<long long>(total), held);
  if (root) std::printf("time step %.6g s\n", e.solver.dt());
}

std::string results_path(const RunOptions& opt) { return opt.outdir + "/results.h5"; }
// Results go to a temporary file renamed over results.h5 at the end: a run that cannot write (disk
// full, I/O error) or is killed leaves the results of an earlier run untouched.
std::string partial_results_path(const RunOptions& opt) { return opt.outdir + "/.results.h5.partial"; }

// The histories, then the rename of the finished file; RunError on every rank when either failed.
void write_results(ResultsWriter& w, const Solver& s, const RunOptions& opt, MpiCommunicator& comm) {
  w.write_histories(s.histories());
  w.close();
  std::string error;
  if (comm.rank() == 0) {
    std::error_code ec;
    std::filesystem::rename(partial_results_path(opt), results_path(opt), ec);
    if (ec) error = "cannot move " + partial_results_path(opt) + " to " + results_path(opt) + ": " + ec.message();
  }
  if (comm.any(!error.empty())) throw RunError(error.empty() ? "results not written on rank 0" : error);
}

// A run that failed in a stage (every rank at once): exit 4, and rank 0 names what is left.
void report_run_failure(const RunOptions& opt, const RunChecks& checks, bool root, RunRecord& rec) {
  rec.code = 4;
  if (!root) return;
  rec.error = rec.run_failure;
  if (checks.last_checkpoint() >= 0)
    std::fprintf(stderr, "archdem-mpi: last good checkpoint: %s (step %lld)\n", opt.checkpoint_path.c_str(),
                 static_cast<long long>(checks.last_checkpoint()));
  else if (!opt.restart.empty())
    std::fprintf(stderr, "archdem-mpi: last good checkpoint: %s (the restart point)\n", opt.restart.c_str());
  std::fprintf(stderr, "archdem-mpi: histories up to the failure written to %s\n", results_path(opt).c_str());
}

// Decomposes, runs the stages and writes the results (collective; throws on failures).
void run_decomposed(const RunOptions& opt, MpiCommunicator& comm, const LoadedCase& c, RunSummary& sum,
                    RunRecord& rec) {
  const Checkpoint* restart = c.restart_point();
  RunEngine e(c.global, comm, restart);
  sum.edge_cut = e.decomposition.partition().edge_cut;
  sum.imbalance = e.decomposition.partition().imbalance;
  announce_start(e, opt, restart);
  StagePosition position;
  if (restart) position.done = restart->done_stages;
  for (const auto& r : position.done) sum.stages.push_back(stage_summary(r));
  RunChecks checks(e, opt, position);
  ProgressLine line(e.solver, e.root() && !opt.quiet, opt.progress_line);
  const MpiFileAccess all_ranks;
  ResultsWriter w(partial_results_path(opt), comm, all_ranks.id());
  write_mesh(w, e.decomposition);
  FieldOutput fields(w, e, c.global);
  const StageLoopParts parts{e, checks, fields, line, position};
  connect_solver_callbacks(parts);
  ResumePoint resume;
  if (restart) resume = {static_cast<std::size_t>(restart->stage_index), restart->stage_step};
  const StagesOutcome out = run_stages(c.global.stages, opt, resume, parts, sum.stages);
  rec.code = out.code;
  rec.run_failure = out.run_failure;
  if (!out.status.empty()) sum.status = out.status;
  if (e.root()) line.end_line();
  write_results(w, e.solver, opt, comm);
  if (!rec.run_failure.empty()) report_run_failure(opt, checks, e.root(), rec);
  const RunCounts counts = complete_summary(e, c.global, out.has_loading, sum);
  if (e.root()) fields.write_xdmf(opt.outdir);
  rec.counts = counts;
}

// run_decomposed with its failures caught: input errors exit 2, others 4 (with what a results
// write failure means for the output folder).
RunRecord run_and_catch(const RunOptions& opt, MpiCommunicator& comm, const LoadedCase& c, RunSummary& sum) {
  RunRecord rec;
  try {
    run_decomposed(opt, comm, c, sum, rec);
  } catch (const InputError& e) {
    rec.error = e.what();
    rec.code = 2;
  } catch (const std::exception& e) {
    rec.error = e.what();
    if (results_io_failed())
      rec.error = "writing " + partial_results_path(opt) + " failed (disk full or I/O error?): " + rec.error +
                  "; results of an earlier run in " + opt.outdir + " are untouched";
    if (!rec.run_failure.empty()) rec.error = rec.run_failure + "; then: " + rec.error;
    rec.code = 4;
  }
  if (comm.rank() == 0) {
    // A failed write leaves no partial results beside the earlier ones.
    std::error_code ec;
    std::filesystem::remove(partial_results_path(opt), ec);
  }
  return rec;
}

// A failure inside the collective run is met by every rank (Solver checks agree through
// Communicator::any); one met by a single rank outside them is reported here.
void agree_on_failure(MpiCommunicator& comm, RunRecord& rec, RunSummary& sum) {
  if (!comm.any(!rec.error.empty())) return;
  if (!rec.error.empty()) std::fprintf(stderr, "\narchdem-mpi: error (rank %d): %s\n", comm.rank(), rec.error.c_str());
  if (rec.code == 0) rec.code = 4;
  sum.status = rec.error.empty() ? "failed on another rank" : rec.error;
}

// Rank 0: summary.json, the reason of a stop on stderr, the end summary.
void report_end(const RunOptions& opt, const CaseSpec& global, int ranks, const RunSummary& sum, RunRecord& rec) {
  try {
    write_summary(sum, opt.outdir + "/summary.json");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "archdem-mpi: error: %s\n", e.what());
    if (rec.code == 0) rec.code = 4;
  }
  if (rec.code == 3 || rec.code == 5) std::fprintf(stderr, "archdem-mpi: %s\n", sum.status.c_str());
  print_end_summary(sum, {global.model.width, rec.counts, opt.outdir, rec.code, ranks});
}

// The exit status agreed over ranks (the largest).
RunExit agree_exit(MpiCommunicator& comm, int code) {
  double c = code;
  comm.max(std::span<double>(&c, 1));
  if (!comm.any(results_io_failed())) return {static_cast<int>(c), false};
  std::fflush(stdout);
  std::fflush(stderr);
  comm.any(false);  // everyone has reported before anyone leaves
  return {static_cast<int>(c), true};
}

}  // namespace

RunExit run_case(const RunOptions& opt, MpiCommunicator& comm) {
  const auto t0 = std::chrono::steady_clock::now();
  install_stop_signal_handlers();
  const std::optional<LoadedCase> c = read_case_and_checkpoint(opt, comm);
  if (!c) return {2, false};
  if (!prepare_output(opt, comm, c->global)) return {2, false};
  RunSummary sum = start_summary(c->global, opt.case_path, comm.size());
  RunRecord rec = run_and_catch(opt, comm, *c, sum);
  agree_on_failure(comm, rec, sum);
  sum.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (comm.rank() == 0) report_end(opt, c->global, comm.size(), sum, rec);
  return agree_exit(comm, rec.code);
}

}  // namespace archdem
