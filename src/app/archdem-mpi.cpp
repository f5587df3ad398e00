// archdem-mpi: runs a case file on any number of ranks. Thin main: decomposition in src/parallel,
// the solver in src/solver, output in src/io (docs/parallel.md).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <iostream>
#include <string>

#include "archdem/case_file.hpp"
#include "archdem/solver.hpp"
#include "io/results_writer.hpp"
#include "io/summary.hpp"
#include "parallel/decomposition.hpp"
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
      "      --restart FILE  continue from a checkpoint (not available in this version)\n"
      "  -h, --help          this help\n"
      "      --version       print the version\n",
      out);
}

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

  std::string case_path, outdir, restart;
  std::int64_t max_steps = -1;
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
      } else if (!a.empty() && a[0] == '-') {
        throw Fail{2, "unknown option " + a};
      } else if (case_path.empty()) {
        case_path = a;
      } else {
        throw Fail{2, "more than one case file given (" + a + ")"};
      }
    }
    if (case_path.empty()) throw Fail{2, "no case file given"};
    if (!restart.empty()) throw Fail{2, "--restart: checkpoint/restart is not implemented in this version"};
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
  try {
    global = read_case(case_path);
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
    Decomposition d(global, comm, root ? &std::cout : nullptr);
    sum.edge_cut = d.partition().edge_cut;
    sum.imbalance = d.partition().imbalance;
    Solver s(d.local(), comm, d.hooks());
    if (root) std::printf("time step %.6g s\n", s.dt());
    auto last = std::chrono::steady_clock::now();
    s.progress = [&](const StageSpec& st, const Solver& sv) {
      if (!root) return;
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last).count() < 0.5) return;
      last = now;
      std::printf("\r[%s] step %lld  t %.4g s  ratio %.3e  remaps %lld   ", st.name.c_str(),
                  static_cast<long long>(sv.steps()), sv.time(), sv.ratio(), static_cast<long long>(sv.remaps()));
      std::fflush(stdout);
    };
    ResultsWriter w(outdir + "/results.h5");
    write_mesh(w, d);
    std::vector<std::string> groups;
    std::vector<double> times;
    bool has_loading = false;
    std::int64_t left = max_steps;
    for (std::size_t k = 0; k < global.stages.size(); ++k) {
      const StageSpec& st = global.stages[k];
      if (left == 0) break;
      const StageResult r = s.run_stage(st, left);
      if (left > 0) left -= r.steps;
      has_loading = has_loading || st.kind == StageKind::Loading;
      if (root)
        std::printf("\rstage %s: %lld steps, %s, ratio %.3e%*s\n", r.name.c_str(), static_cast<long long>(r.steps),
                    r.stop_reason.c_str(), r.final_ratio, 20, "");
      sum.stages.push_back({r.name, r.steps, r.reached, r.final_ratio, r.stop_reason});
      groups.push_back("/fields/" + std::to_string(k) + "_" + st.name);
      times.push_back(s.time());
      write_fields(w, d, comm, groups.back(), s);
      const bool truncated = max_steps >= 0 && left == 0 && !r.reached;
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
    if (has_loading) {
      sum.peak_load_kN = s.peak_load() * 1e-3;
      sum.displacement_at_peak_mm = s.displacement_at_peak() * 1e3;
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
    if (code == 3) std::fprintf(stderr, "archdem-mpi: %s\n", sum.status.c_str());
    std::printf("%s: %lld steps in %.2f s on %d rank(s)\n", code == 0 ? "done" : "FAILED",
                static_cast<long long>(sum.steps), sum.wall_time_s, comm.size());
  }
  // Exit codes agree across ranks.
  double c = code;
  comm.max(std::span<double>(&c, 1));
  return static_cast<int>(c);
}
