// archdem-mpi: runs a case file on any number of ranks. Thin main: decomposition in src/parallel,
// the solver in src/solver, output in src/io (docs/parallel.md).
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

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
      "usage: [mpirun -np N] archdem-mpi CASE.h5 [-o OUTDIR] [--max-steps N] [--restart FILE]\n"
      "\n"
      "Runs the stages of an archdem case file on N ranks (any N >= 1; without mpirun on one rank).\n"
      "Results do not depend on N (docs/parallel.md). OUTDIR (default: the case name beside the case\n"
      "file) receives results.h5, results.xdmf and summary.json.\n"
      "\n"
      "options:\n"
      "  -o, --output DIR    output folder\n"
      "      --max-steps N   stop after N steps in total (the run then exits 0 if nothing failed)\n"
      "      --restart FILE  continue from a checkpoint of this case (on any number of ranks)\n"
      "      --checkpoint FILE        checkpoint file (default OUTDIR/checkpoint.h5)\n"
      "      --checkpoint-every N     write a checkpoint every N steps (default 100000, 0 = never);\n"
      "                               SIGTERM / SIGINT always write one and stop the run\n"
      "  -h, --help          this help\n"
      "      --version       print the version\n",
      out);
}

volatile std::sig_atomic_t g_stop_signal = 0;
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
  const auto t0 = std::chrono::steady_clock::now();

  std::string case_path, outdir, restart, checkpoint_path;
  std::int64_t max_steps = -1, checkpoint_every = 100000;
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
    if (!error.empty()) std::fprintf(stderr, "archdem-mpi: error (rank %d): %s\n", comm.rank(), error.c_str());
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
      ls.fx_prev = d.gridpoint_array_to_local(restart_from.solver.fx_prev);
      ls.fy_prev = d.gridpoint_array_to_local(restart_from.solver.fy_prev);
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
      const std::vector<double>* gp_arrays[] = {&st.gravity_mass, &st.inertial_mass, &st.fx_prev, &st.fy_prev};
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
          ck.solver.fx_prev = std::move(g.gp_arrays[2]);
          ck.solver.fy_prev = std::move(g.gp_arrays[3]);
          ck.solver.uacc = std::move(g.block_arrays[0]);
          ck.stage_index = static_cast<std::int64_t>(stage_now);
          ck.stage_step = stage_step;
          ck.done_stages = done;
          ck.monitor = std::move(monitor_state);
          write_checkpoint(ck, checkpoint_path);
          std::printf("\rcheckpoint at step %lld: %s%*s\n", static_cast<long long>(s.steps()), checkpoint_path.c_str(),
                      20, "");
        } catch (const std::exception& e) {
          err = e.what();
        }
      }
      if (comm.any(!err.empty())) throw RunError(root ? err : "checkpoint failed on rank 0");
    };
    bool interrupted = false;
    s.at_check = [&](const StageSpec&, std::int64_t k) {
      const bool stop = comm.any(g_stop_signal != 0);
      if (stop || (next_checkpoint > 0 && s.steps() >= next_checkpoint)) {
        checkpoint(k);
        if (checkpoint_every > 0) next_checkpoint = (s.steps() / checkpoint_every + 1) * checkpoint_every;
      }
      interrupted = stop;
      return stop;
    };
    auto last = std::chrono::steady_clock::now();
    // Fields every field_interval steps (at the first ratio check past each multiple), besides the
    // end of every stage. Set before the writer exists; used only while it does.
    ResultsWriter* writer = nullptr;
    std::vector<std::string> groups;
    std::vector<double> times;
    const std::int64_t every = global.field_interval;
    std::int64_t next_field = every > 0 ? (s.steps() / every + 1) * every : -1;
    s.progress = [&](const StageSpec& st, const Solver& sv) {
      if (writer && next_field > 0 && sv.steps() >= next_field) {
        groups.push_back("/fields/step_" + std::to_string(sv.steps()));
        times.push_back(sv.time());
        write_fields(*writer, d, comm, groups.back(), sv);
        next_field = (sv.steps() / every + 1) * every;
      }
      monitor.at_check(s, st);
      if (!root) return;
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last).count() < 0.5) return;
      last = now;
      std::printf("\r[%s] step %lld  t %.4g s  ratio %.3e  remaps %lld   ", st.name.c_str(),
                  static_cast<long long>(sv.steps()), sv.time(), sv.ratio(), static_cast<long long>(sv.remaps()));
      std::fflush(stdout);
    };
    ResultsWriter w(outdir + "/results.h5");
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
      const StageResult r = s.run_stage(st, budget, first);
      if (interrupted) {
        code = 5;
        sum.status = "interrupted by signal " + std::to_string(static_cast<int>(g_stop_signal)) + " at step " +
                     std::to_string(s.steps()) + "; checkpoint " + checkpoint_path;
        break;
      }
      has_loading = has_loading || st.kind == StageKind::Loading;
      if (root)
        std::printf("\rstage %s: %lld steps, %s, ratio %.3e%*s\n", r.name.c_str(), static_cast<long long>(r.steps),
                    r.stop_reason.c_str(), r.final_ratio, 20, "");
      done.push_back(r);
      sum.stages.push_back({r.name, r.steps, r.reached, r.final_ratio, r.stop_reason});
      groups.push_back("/fields/" + std::to_string(k) + "_" + st.name);
      times.push_back(s.time());
      write_fields(w, d, comm, groups.back(), s);
      const bool truncated = max_steps >= 0 && s.steps() >= max_steps && !r.reached;
      const bool criterion = st.kind == StageKind::Equilibrium || st.max_displacement > 0 || st.load_drop > 0;
      if (criterion && !r.reached && !truncated && code == 0) {
        code = 3;
        sum.status = "stage '" + st.name + "' ended at its step limit without meeting its criterion";
      }
    }
    w.write_histories(s.histories());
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
      sum.displacement_at_peak_mm = s.displacement_at_peak() * 1e3;
      sum.hinges_at_peak = to_summary(monitor.hinges_at_peak());
      if (monitor.first_damage_load()) sum.first_damage_load_kN = *monitor.first_damage_load() * 1e-3;
      if (monitor.first_fill_damage_load()) sum.first_fill_damage_load_kN = *monitor.first_fill_damage_load() * 1e-3;
    }
    sum.remaps = s.remaps();
    sum.rebuilds = d.rebuilds();
    for (int p = 0; p < kPhaseCount; ++p) sum.phase_seconds.emplace_back(phase_name(p), s.phase_seconds()[p]);
    if (root) write_xdmf(outdir + "/results.xdmf", "results.h5", d.global_gridpoints(), d.global_zones(), groups, times);
  } catch (const InputError& e) {
    error = e.what();
    code = 2;
  } catch (const std::exception& e) {
    error = e.what();
    code = 4;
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
    std::printf("%s: %lld steps in %.2f s on %d rank(s)\n", code == 0 ? "done" : "FAILED",
                static_cast<long long>(sum.steps), sum.wall_time_s, comm.size());
  }
  // Exit codes agree across ranks.
  double c = code;
  comm.max(std::span<double>(&c, 1));
  return static_cast<int>(c);
}
