// archdem-mpi: runs a case file on any number of ranks. Thin main: decomposition in src/parallel,
// the solver in src/solver, output in src/io (docs/parallel.md).
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <limits>
#include <numbers>
#include <set>
#include <cmath>
#include <string>
#include <unistd.h>
#include <vector>

#include "archdem/case_file.hpp"
#include "archdem/solver.hpp"
#include "io/checkpoint.hpp"
#include "io/results_writer.hpp"
#include "io/summary.hpp"
#include "parallel/decomposition.hpp"
#include "parallel/loading_monitor.hpp"
#include "parallel/mpi_communicator.hpp"
#include "parallel/run_output.hpp"

using namespace archdem;

namespace {

void usage(std::FILE* out) {
  std::fputs(
      "usage: [mpirun -np N] archdem-mpi CASE.h5 [-o OUTDIR] [--max-steps N] [--restart FILE] [options]\n"
      "\n"
      "Runs the stages of an archdem case file on N ranks (any N >= 1; without mpirun on one rank).\n"
      "Results do not depend on N (docs/parallel.md). OUTDIR (default: the case name beside the case\n"
      "file) receives results.h5, results.xdmf and summary.json.\n"
      "\n"
      "options:\n"
      "  -o, --output DIR          output folder\n"
      "      --max-steps N         stop after N steps in total (the run then exits 0 if nothing failed)\n"
      "      --restart FILE        continue from a checkpoint of this case (on any number of ranks)\n"
      "      --checkpoint FILE     checkpoint file (default OUTDIR/checkpoint.h5)\n"
      "      --checkpoint-every N  write a checkpoint every N steps (default 100000, 0 = never);\n"
      "                            SIGTERM / SIGINT always write one and stop the run\n"
      "      --stop-after-steps N  behave as if SIGTERM arrived at the first check at or past step N\n"
      "                            (checkpoint, histories, exit 5): a reproducible interruption\n"
      "      --progress MODE       auto (a live line on a terminal, else a log line every 10 s), line,\n"
      "                            log or none; under mpirun stdout is a pseudo-terminal even when\n"
      "                            mpirun's output goes to a file: use --progress log there\n"
      "      --quiet               same as --progress none\n"
      "  -h, --help                this help\n"
      "      --version             print the version\n"
      "\n"
      "exit status: 0 done; 2 bad input (case, options, checkpoint, output folder); 3 a stage used its\n"
      "step budget without meeting its criterion; 4 run failure (instability, I/O); 5 interrupted by\n"
      "a signal (checkpoint written). Details: docs/robustness.md.\n",
      out);
}

volatile std::sig_atomic_t g_stop_signal = 0;

std::string format_duration(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  char buf[32];
  const long t = static_cast<long>(s + 0.5);
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

// Index of the history `name` in the solver's list, -1 when the case does not record it.
int history_index(const std::vector<History>& h, const std::string& name) {
  for (std::size_t i = 0; i < h.size(); ++i)
    if (h[i].name == name) return static_cast<int>(i);
  return -1;
}
extern "C" void on_stop_signal(int sig) { g_stop_signal = sig; }

// Error on all ranks at once: rank 0 prints it (or the failing rank its own), every rank exits.
struct Fail {
  int code;
  std::string message;
};

}  // namespace

int main(int argc, char** argv) {
  MpiSession session(&argc, &argv);
  MpiCommunicator comm;
  const bool root = comm.rank() == 0;
  bool tty = isatty(fileno(stdout)) != 0;
  const auto t0 = std::chrono::steady_clock::now();

  std::string case_path, outdir, restart, checkpoint_path;
  std::int64_t max_steps = -1, checkpoint_every = 100000, stop_after = -1, inject_nan = -1;
  bool quiet = false;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw Fail{2, a + " needs a value"};
        return argv[++i];
      };
      if (a == "-h" || a == "--help") {
        if (root) usage(stdout);
        return 0;
      } else if (a == "--version") {
        if (root) std::printf("archdem-mpi %s (case format %d)\n", ARCHDEM_VERSION, kCaseFormatVersion);
        return 0;
      } else if (a == "-o" || a == "--output") {
        outdir = value();
      } else if (a == "--max-steps") {
        const std::string v = value();
        char* end = nullptr;
        max_steps = std::strtoll(v.c_str(), &end, 10);
        if (!end || *end || max_steps < 0) throw Fail{2, "--max-steps needs a number >= 0, got '" + v + "'"};
      } else if (a == "--stop-after-steps" || a == "--test-inject-nan") {
        // --test-inject-nan N (for the tests of the runtime guard, docs/robustness.md): at the first
        // check at or past step N the velocity of gridpoint 0 becomes NaN.
        const std::string v = value();
        char* end = nullptr;
        const long long n = std::strtoll(v.c_str(), &end, 10);
        if (!end || *end || n < 0) throw Fail{2, a + " needs a number >= 0, got '" + v + "'"};
        (a == "--stop-after-steps" ? stop_after : inject_nan) = n;
      } else if (a == "--quiet") {
        quiet = true;
      } else if (a == "--progress") {
        const std::string v = value();
        if (v == "none") quiet = true;
        else if (v == "line") tty = true;
        else if (v == "log") tty = false;
        else if (v != "auto") throw Fail{2, "--progress needs auto, line, log or none, got '" + v + "'"};
      } else if (a == "--restart") {
        restart = value();
      } else if (a == "--checkpoint") {
        checkpoint_path = value();
      } else if (a == "--checkpoint-every") {
        const std::string v = value();
        char* end = nullptr;
        checkpoint_every = std::strtoll(v.c_str(), &end, 10);
        if (!end || *end || checkpoint_every < 0) throw Fail{2, "--checkpoint-every needs a number >= 0, got '" + v + "'"};
      } else if (!a.empty() && a[0] == '-') {
        throw Fail{2, "unknown option " + a};
      } else if (case_path.empty()) {
        case_path = a;
      } else {
        throw Fail{2, "more than one case file given (" + a + ")"};
      }
    }
    if (case_path.empty()) throw Fail{2, "no case file given"};
  } catch (const Fail& f) {
    if (root) {
      std::fprintf(stderr, "archdem-mpi: error: %s\n", f.message.c_str());
      usage(stderr);
    }
    return f.code;
  }
  if (outdir.empty()) {
    const std::filesystem::path p(case_path);
    outdir = (p.parent_path() / p.stem()).string();
  }
  if (checkpoint_path.empty()) checkpoint_path = outdir + "/checkpoint.h5";
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGINT, on_stop_signal);

  // Every collective phase ends with an agreement, so that a failure on one rank stops all of them.
  std::string error;
  int code = 0;
  auto agree = [&](int fail_code) {
    const bool bad = comm.any(!error.empty());
    if (!bad) return true;
    // Every rank reads the same case: when rank 0 failed, its message stands for all.
    const bool root_failed = comm.any(root && !error.empty());
    if (!error.empty() && (root || !root_failed))
      std::fprintf(stderr, "archdem-mpi: error%s: %s\n", root ? "" : (" (rank " + std::to_string(comm.rank()) + ")").c_str(),
                   error.c_str());
    code = fail_code;
    return false;
  };

  CaseSpec global;
  Checkpoint restart_from;
  try {
    global = read_case(case_path);
    if (!restart.empty()) {
      restart_from = read_checkpoint(restart);
      checkpoint_to_model(restart_from, global.model);
      if (restart_from.stage_index < 0 || restart_from.stage_index > static_cast<std::int64_t>(global.stages.size()))
        throw InputError("checkpoint '" + restart + "': stage index out of range for this case");
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (!agree(2)) return code;
  if (root) {
    try {
      std::filesystem::create_directories(outdir);
    } catch (const std::exception& e) {
      error = "cannot create output folder '" + outdir + "': " + e.what();
    }
  }
  if (!agree(2)) return code;
  if (root)
    std::printf("archdem-mpi %s: case %s (%s), %d rank(s), output %s\n", ARCHDEM_VERSION, case_path.c_str(),
                global.model.name.c_str(), comm.size(), outdir.c_str());

  RunSummary sum;
  RunCounts by_interface;
  bool have_counts = false;
  std::string run_failure;  // a RunError met by every rank at once (instability, NaN)
  sum.case_name = global.model.name.empty() ? case_path : global.model.name;
  sum.ranks = comm.size();
  sum.gridpoints = static_cast<std::int64_t>(global.model.gp.size());
  sum.zones = static_cast<std::int64_t>(global.model.zones.size());
  try {
    const bool restarting = !restart.empty();
    Decomposition d(global, comm, root ? &std::cout : nullptr, {}, restarting ? &restart_from.contacts : nullptr);
    sum.edge_cut = d.partition().edge_cut;
    sum.imbalance = d.partition().imbalance;
    auto make_solver = [&]() {
      if (!restarting) return Solver(d.local(), comm, d.hooks());
      SolverState ls = restart_from.solver;
      ls.gravity_mass = d.gridpoint_array_to_local(restart_from.solver.gravity_mass);
      ls.inertial_mass = d.gridpoint_array_to_local(restart_from.solver.inertial_mass);
      ls.uacc = d.block_array_to_local(restart_from.solver.uacc);
      return Solver(d.local(), comm, d.hooks(), ls);
    };
    Solver s = make_solver();
    LoadingMonitor monitor(d, comm);
    if (restarting) monitor.restore(restart_from.monitor);
    if (root && restarting)
      std::printf("restart from %s at step %lld (stage %lld, stage step %lld)\n", restart.c_str(),
                  static_cast<long long>(s.steps()), static_cast<long long>(restart_from.stage_index),
                  static_cast<long long>(restart_from.stage_step));
    {
      // Contact balance: held (owned + ghost) contacts per rank against the total.
      double held = static_cast<double>(d.local().model.contacts.size());
      std::int64_t total = static_cast<std::int64_t>(d.reported_contacts().size());
      comm.max(std::span<double>(&held, 1));
      comm.sum(std::span<std::int64_t>(&total, 1));
      if (root)
        std::printf("contacts: %lld, at most %.0f held by one rank\n", static_cast<long long>(total), held);
    }
    if (root) std::printf("time step %.6g s\n", s.dt());
    std::vector<StageResult> done = restarting ? restart_from.done_stages : std::vector<StageResult>{};
    for (const auto& r : done) sum.stages.push_back({r.name, r.steps, r.reached, r.final_ratio, r.stop_reason});
    std::size_t stage_now = 0;
    std::int64_t next_checkpoint = checkpoint_every > 0 ? (s.steps() / checkpoint_every + 1) * checkpoint_every : -1;
    // Collective: the whole state by gid, written by rank 0, atomically.
    auto checkpoint = [&](std::int64_t stage_step) {
      SolverState st = s.state();
      const std::vector<double>* gp_arrays[] = {&st.gravity_mass, &st.inertial_mass};
      const std::vector<double>* block_arrays[] = {&st.uacc};
      auto g = d.gather(d.local().model, gp_arrays, block_arrays);
      std::vector<double> monitor_state = monitor.save();
      std::string err;
      if (root) {
        try {
          Checkpoint ck;
          checkpoint_from_model(d.global().model, ck);
          ck.contacts = std::move(g.contacts);
          ck.solver = std::move(st);
          ck.solver.gravity_mass = std::move(g.gp_arrays[0]);
          ck.solver.inertial_mass = std::move(g.gp_arrays[1]);
          ck.solver.uacc = std::move(g.block_arrays[0]);
          ck.stage_index = static_cast<std::int64_t>(stage_now);
          ck.stage_step = stage_step;
          ck.done_stages = done;
          ck.monitor = std::move(monitor_state);
          write_checkpoint(ck, checkpoint_path);
          std::printf("%scheckpoint at step %lld: %s\n", tty ? "\r\033[K" : "", static_cast<long long>(s.steps()),
                      checkpoint_path.c_str());
          std::fflush(stdout);  // a supervisor (or the interruption test) may act on this line
        } catch (const std::exception& e) {
          err = e.what();
        }
      }
      if (comm.any(!err.empty())) throw RunError(root ? err : "checkpoint failed on rank 0");
    };
    bool interrupted = false;
    std::int64_t last_checkpoint = -1;  // step of the last checkpoint written by this run
    s.at_check = [&](const StageSpec&, std::int64_t k) {
      if (inject_nan >= 0 && s.steps() >= inject_nan) {
        for (std::size_t i = 0; i < d.local().model.gp.size(); ++i)
          if (d.local().model.gp.gid[i] == 0) d.local().model.gp.vx[i] = std::numeric_limits<double>::quiet_NaN();
        inject_nan = -1;
      }
      const bool simulated = stop_after >= 0 && s.steps() >= stop_after;
      if (simulated && g_stop_signal == 0) g_stop_signal = SIGTERM;
      const bool stop = comm.any(g_stop_signal != 0);
      if (stop || (next_checkpoint > 0 && s.steps() >= next_checkpoint)) {
        checkpoint(k);
        last_checkpoint = s.steps();
        if (checkpoint_every > 0) next_checkpoint = (s.steps() / checkpoint_every + 1) * checkpoint_every;
      }
      interrupted = stop;
      return stop;
    };
    // Progress (rank 0): on a terminal one line rewritten every 0.5 s, otherwise a compact log line
    // every 10 s. Values from the recorded histories, so no collective call is needed here.
    const int h_load = history_index(s.histories(), "platen_reaction");
    const int h_disp = history_index(s.histories(), "platen_uy");
    auto last = std::chrono::steady_clock::now();
    auto stage_t0 = last;
    std::int64_t stage_s0 = s.steps();
    double stage_d0 = 0;  // platen displacement at the first progress call of the stage
    const StageSpec* stage_seen = nullptr;
    bool line_open = false;
    auto end_line = [&]() {
      if (line_open) std::printf("\n");
      line_open = false;
    };
    // Fields every field_interval steps (at the first ratio check past each multiple), besides the
    // end of every stage. Set before the writer exists; used only while it does.
    ResultsWriter* writer = nullptr;
    std::vector<std::string> groups;
    std::vector<double> times;
    const std::int64_t every = global.field_interval;
    std::int64_t next_field = every > 0 ? (s.steps() / every + 1) * every : -1;
    double peak_before = s.peak_load();  // the restored peak at a restart, else 0
    std::set<std::string> load_groups;
    s.progress = [&](const StageSpec& st, const Solver& sv) {
      if (writer && next_field > 0 && sv.steps() >= next_field) {
        groups.push_back("/fields/step_" + std::to_string(sv.steps()));
        times.push_back(sv.time());
        write_fields(*writer, d, comm, groups.back(), sv);
        next_field = (sv.steps() / every + 1) * every;
      }
      // Fields at chosen loads, the first time the running peak of a loading stage reaches each. The
      // peak is global, so every rank decides alike; a name already written (the same load in a later
      // loading stage) is not written again.
      if (writer && st.kind == StageKind::Loading) {
        for (std::size_t i : crossed_field_loads(global.field_loads, peak_before, sv.peak_load())) {
          const std::string g = field_load_group(global.field_loads[i]);
          if (!load_groups.insert(g).second) continue;
          groups.push_back(g);
          times.push_back(sv.time());
          write_fields(*writer, d, comm, g, sv);
        }
        peak_before = sv.peak_load();
      }
      monitor.at_check(s, st);
      if (!root || quiet) return;
      const auto now = std::chrono::steady_clock::now();
      const auto& h = sv.histories();
      const double disp = h_disp >= 0 && !h[h_disp].values.empty() ? h[h_disp].values.back() : 0;
      if (stage_seen != &st) {
        stage_seen = &st;
        stage_t0 = now;
        stage_s0 = sv.steps();
        stage_d0 = disp;
      }
      if (std::chrono::duration<double>(now - last).count() < (tty ? 0.5 : 10.0)) return;
      last = now;
      const double wall = std::chrono::duration<double>(now - stage_t0).count();
      const double rate = wall > 0 ? static_cast<double>(sv.steps() - stage_s0) / wall : 0;
      const double load = h_load >= 0 && !h[h_load].values.empty() ? h[h_load].values.back() : 0;
      // ETA: a loading stage with a displacement limit from the platen's rate; otherwise the time to
      // the stage's step budget (an upper bound: equilibrium may come sooner).
      std::string eta = "?";
      const std::int64_t stage_step = sv.steps() - stage_s0;
      if (st.kind == StageKind::Loading && st.max_displacement > 0 && h_disp >= 0 && wall > 1 && disp != stage_d0) {
        // The stop is on the group's displacement (reset to 0 at the stage start unless the stage
        // keeps displacements); its speed so far gives the time left.
        const double speed = std::abs(disp - stage_d0) / wall;
        eta = format_duration((st.max_displacement - std::abs(disp)) / speed);
      } else if (rate > 0) {
        eta = "<" + format_duration(static_cast<double>(st.max_steps - stage_step) / rate);
      }
      char buf[256];
      std::snprintf(buf, sizeof buf, "[%s] step %lld  platen %.3f mm  load %.1f kN  ratio %.2e  %.0f steps/s  ETA %s",
                    st.name.c_str(), static_cast<long long>(sv.steps()), disp * 1e3, load * 1e-3, sv.ratio(), rate,
                    eta.c_str());
      if (tty) {
        std::printf("\r%-100s", buf);
        line_open = true;
      } else {
        std::printf("%s\n", buf);
      }
      std::fflush(stdout);
    };
    // Results go to a temporary file renamed over results.h5 at the end: a run that cannot write
    // (disk full, I/O error) or is killed leaves the results of an earlier run untouched.
    const std::string results_path = outdir + "/results.h5", partial_path = outdir + "/.results.h5.partial";
    ResultsWriter w(partial_path);
    writer = &w;
    write_mesh(w, d);
    bool has_loading = false;
    const std::size_t first_stage = restarting ? static_cast<std::size_t>(restart_from.stage_index) : 0;
    for (std::size_t k = 0; k < first_stage; ++k)
      has_loading = has_loading || global.stages[k].kind == StageKind::Loading;
    for (std::size_t k = first_stage; k < global.stages.size(); ++k) {
      const StageSpec& st = global.stages[k];
      stage_now = k;
      const std::int64_t budget = max_steps >= 0 ? max_steps - s.steps() : -1;
      if (budget == 0) break;
      const std::int64_t first = (restarting && k == first_stage) ? restart_from.stage_step + 1 : 1;
      if (st.kind == StageKind::Loading && first == 1) monitor.start_loading_stage();
      // A loading stage that has begun reports its peak, however it ends (done, failed, interrupted).
      has_loading = has_loading || st.kind == StageKind::Loading;
      StageResult r;
      try {
        r = s.run_stage(st, budget, first);
      } catch (const RunError& e) {
        // The solver's guards agree over ranks (Communicator::any), so every rank is here. Keep
        // the last good checkpoint (no new one of a broken state) and still write the histories.
        run_failure = e.what();
        break;
      }
      if (interrupted) {
        code = 5;
        sum.status = "interrupted by signal " + std::to_string(static_cast<int>(g_stop_signal)) + " at step " +
                     std::to_string(s.steps()) + "; checkpoint " + checkpoint_path;
        break;
      }
      if (root) {
        end_line();
        std::printf("stage %s: %lld steps, %s, ratio %.3e\n", r.name.c_str(), static_cast<long long>(r.steps),
                    r.stop_reason.c_str(), r.final_ratio);
        if (s.alpha_cap() > 0 && st.kind == StageKind::Equilibrium)
          std::printf("damping: adaptive alpha bounded by 2 omega_1 = %.4g 1/s (omega_1 = %.4g rad/s, f_1 = %.3g Hz, "
                      "Rayleigh estimate from the self-weight deflection)\n", s.alpha_cap(), 0.5 * s.alpha_cap(),
                      0.25 * s.alpha_cap() / std::numbers::pi);
      }
      done.push_back(r);
      sum.stages.push_back({r.name, r.steps, r.reached, r.final_ratio, r.stop_reason});
      groups.push_back("/fields/" + std::to_string(k) + "_" + st.name);
      times.push_back(s.time());
      write_fields(w, d, comm, groups.back(), s);
      const bool truncated = max_steps >= 0 && s.steps() >= max_steps && !r.reached;
      const bool criterion = st.kind == StageKind::Equilibrium || st.max_displacement > 0 || st.load_drop > 0;
      if (criterion && !r.reached && !truncated && code == 0) {
        code = 3;
        sum.status = "stage '" + st.name + "' used its whole step budget (" + std::to_string(st.max_steps) +
                     " steps) without " + (st.kind == StageKind::Equilibrium ? "reaching equilibrium (ratio " : "meeting its stop criterion (ratio ") +
                     std::to_string(r.final_ratio) + ")";
      }
    }
    if (root) end_line();
    w.write_histories(s.histories());
    w.close();
    if (root) {
      std::error_code ec;
      std::filesystem::rename(partial_path, results_path, ec);
      if (ec) error = "cannot move " + partial_path + " to " + results_path + ": " + ec.message();
    }
    if (comm.any(!error.empty())) throw RunError(error.empty() ? "results not written on rank 0" : error);
    if (!run_failure.empty()) {
      code = 4;
      if (root) error = run_failure;
      if (root) {
        if (last_checkpoint >= 0)
          std::fprintf(stderr, "archdem-mpi: last good checkpoint: %s (step %lld)\n", checkpoint_path.c_str(),
                       static_cast<long long>(last_checkpoint));
        else if (restarting)
          std::fprintf(stderr, "archdem-mpi: last good checkpoint: %s (the restart point)\n", restart.c_str());
        std::fprintf(stderr, "archdem-mpi: histories up to the failure written to %s\n", results_path.c_str());
      }
    }
    const RunCounts counts = count_run(d, comm);
    sum.steps = s.steps();
    sum.contacts = counts.contacts;
    sum.cracked_contacts = counts.cracked;
    sum.slipped_contacts = counts.slipped;
    sum.max_displacement_mm = counts.max_displacement * 1e3;
    RegionCounts* regions[] = {&sum.ring, &sum.fill, &sum.interfaces};
    for (int r = 0; r < 3; ++r) *regions[r] = {counts.region[r][0], counts.region[r][1], counts.region[r][2]};
    auto to_summary = [](const std::vector<Hinge>& hs) {
      std::vector<HingeSummary> out;
      for (const Hinge& h : hs) out.push_back({h.joint, h.x, h.y, h.face, h.opening * 1e3});
      return out;
    };
    sum.hinges = to_summary(monitor.hinges_now());
    if (has_loading) {
      sum.peak_load_kN = s.peak_load() * 1e-3;
      sum.peak_load_raw_kN = s.peak_load_raw() * 1e-3;
      sum.displacement_at_peak_mm = s.displacement_at_peak() * 1e3;
      sum.hinges_at_peak = to_summary(monitor.hinges_at_peak());
      if (monitor.first_damage_load()) sum.first_damage_load_kN = *monitor.first_damage_load() * 1e-3;
      if (monitor.first_fill_damage_load()) sum.first_fill_damage_load_kN = *monitor.first_fill_damage_load() * 1e-3;
    }
    sum.remaps = s.remaps();
    if (global.model.rounding > 0) {
      sum.max_overlap_over_rounding = s.max_overlap() / global.model.rounding;
      sum.rounding_m = global.model.rounding;
      sum.max_overlap_step = s.max_overlap_step();
      if (has_loading) sum.max_overlap_at_peak_over_rounding = s.max_overlap_at_peak() / global.model.rounding;
      if (root && sum.max_overlap_over_rounding > 1.0)
        std::printf("warning: a contact overlapped by %.3g mm at step %lld, %.2f x the rounding length d = %.3g mm: "
                    "the contact geometry assumes overlaps below d (docs/theory-contacts.md section 4); "
                    "stiffer joints or a larger [numerics] rounding are needed for this load\n",
                    s.max_overlap() * 1e3, static_cast<long long>(s.max_overlap_step()), sum.max_overlap_over_rounding,
                    global.model.rounding * 1e3);
    }
    sum.rebuilds = d.rebuilds();
    sum.damping_resums = s.damping_resums();
    sum.energy = s.energy_budget();
    sum.energy_from_step = s.energy_from_step();
    for (int p = 0; p < kPhaseCount; ++p) sum.phase_seconds.emplace_back(phase_name(p), s.phase_seconds()[p]);
    if (comm.size() > 1) {
      // Each rank's work and timers, to see the load balance (a rank that waits shows it in
      // "reductions" and "halo-forward").
      std::vector<double> mine{static_cast<double>(d.local().model.zones.size()),
                               static_cast<double>(d.local().model.contacts.size())};
      for (int p = 0; p < kPhaseCount; ++p) mine.push_back(s.phase_seconds()[p]);
      const std::vector<double> all = comm.allgatherv(mine);
      const std::size_t w = mine.size();
      for (std::size_t r = 0; r * w < all.size(); ++r) {
        sum.zones_by_rank.push_back(static_cast<std::int64_t>(all[r * w]));
        sum.contacts_by_rank.push_back(static_cast<std::int64_t>(all[r * w + 1]));
      }
      for (int p = 0; p < kPhaseCount; ++p) {
        std::vector<double> v;
        for (std::size_t r = 0; r * w < all.size(); ++r) v.push_back(all[r * w + 2 + p]);
        sum.phase_seconds_by_rank.emplace_back(phase_name(p), std::move(v));
      }
    }
    if (root) write_xdmf(outdir + "/results.xdmf", "results.h5", d.global_gridpoints(), d.global_zones(), groups, times);
    by_interface = counts;
    have_counts = true;
  } catch (const InputError& e) {
    error = e.what();
    code = 2;
  } catch (const std::exception& e) {
    error = e.what();
    if (results_io_failed())
      error = "writing " + outdir + "/.results.h5.partial failed (disk full or I/O error?): " + error +
              "; results of an earlier run in " + outdir + " are untouched";
    if (!run_failure.empty()) error = run_failure + "; then: " + error;
    code = 4;
  }
  if (root) {
    // A failed write leaves no partial results beside the earlier ones.
    std::error_code ec;
    std::filesystem::remove(outdir + "/.results.h5.partial", ec);
  }
  // A failure inside the collective run is met by every rank (Solver checks agree through
  // Communicator::any); one met by a single rank outside them is reported here.
  const bool failed = comm.any(!error.empty());
  if (failed) {
    if (!error.empty()) std::fprintf(stderr, "\narchdem-mpi: error (rank %d): %s\n", comm.rank(), error.c_str());
    if (code == 0) code = 4;
    sum.status = error.empty() ? "failed on another rank" : error;
  }
  sum.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (root) {
    try {
      write_summary(sum, outdir + "/summary.json");
    } catch (const std::exception& e) {
      std::fprintf(stderr, "archdem-mpi: error: %s\n", e.what());
      if (code == 0) code = 4;
    }
    if (code == 3 || code == 5) std::fprintf(stderr, "archdem-mpi: %s\n", sum.status.c_str());
    // End summary: what a bridge engineer looks at first.
    std::printf("\n---- summary ----\n");
    for (const auto& st : sum.stages)
      std::printf("stage %-12s %9lld steps  %s\n", st.name.c_str(), static_cast<long long>(st.steps), st.stop_reason.c_str());
    if (sum.peak_load_kN)
      std::printf("peak load       %.1f kN (full width %.3g m) at platen displacement %.2f mm\n", *sum.peak_load_kN,
                  global.model.width, sum.displacement_at_peak_mm.value_or(0));
    if (!sum.hinges.empty()) {
      std::printf("hinges         ");
      for (const auto& h : sum.hinges) std::printf(" joint %d at x = %.3f m (%s);", h.joint, h.x_m, h.face.c_str());
      std::printf("\n");
    }
    if (have_counts) {
      const auto& c = by_interface;
      std::printf("contacts        %lld: cracked %lld (ring %lld, ring-fill %lld, fill %lld), slipped %lld (ring %lld, "
                  "ring-fill %lld, fill %lld)\n",
                  static_cast<long long>(c.contacts), static_cast<long long>(c.cracked),
                  static_cast<long long>(c.cracked_by_interface[0]), static_cast<long long>(c.cracked_by_interface[1]),
                  static_cast<long long>(c.cracked_by_interface[2]), static_cast<long long>(c.slipped),
                  static_cast<long long>(c.slipped_by_interface[0]), static_cast<long long>(c.slipped_by_interface[1]),
                  static_cast<long long>(c.slipped_by_interface[2]));
      std::printf("max displacement %.3f mm\n", c.max_displacement * 1e3);
    }
    std::printf("wall time       %s (%.2f s)\n", format_duration(sum.wall_time_s).c_str(), sum.wall_time_s);
    if (have_counts) std::printf("results         %s/results.h5, results.xdmf, summary.json\n", outdir.c_str());
    // The last line names the exit status (see --help): an interruption (5) left a checkpoint to
    // resume from, a spent step budget (3) is not a failure of the run.
    const char* outcome = code == 0 ? "done" : code == 5 ? "INTERRUPTED (checkpoint written)"
                                              : code == 3 ? "STOPPED (step budget used before the criterion)"
                                                          : "FAILED";
    std::printf("%s: %lld steps in %.2f s on %d rank(s)\n", outcome,
                static_cast<long long>(sum.steps), sum.wall_time_s, comm.size());
  }
  // Exit codes agree across ranks.
  double c = code;
  comm.max(std::span<double>(&c, 1));
  if (comm.any(results_io_failed())) {
    // HDF5 cannot shut down with a results file it failed to write (see results_io_failed).
    std::fflush(stdout);
    std::fflush(stderr);
    comm.any(false);  // everyone has reported before anyone leaves
    std::_Exit(static_cast<int>(c));
  }
  return static_cast<int>(c);
}
