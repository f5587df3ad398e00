// MPI test of the run driver (src/run): runs the stacked-blocks case through run_case on any number
// of ranks and checks the exit statuses, the stage sequence in summary.json and the output files:
//   full       both stages; the settle stage cannot reach its tolerance in its budget: exit 3
//   truncated  --max-steps inside the first stage: exit 0, one stage, no exit 3
//   interrupt  a simulated SIGTERM in the second stage: exit 5 and a checkpoint
//   restart    from that checkpoint to the end: exit 0 (the exit 3 was the first run's); its
//              histories are compared with the full run's by h5diff (CMakeLists.txt)
//   bad case   a missing case file: exit 2, no output folder
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "archdem/case_file.hpp"
#include "mpi_check.hpp"
#include "parallel/mpi_communicator.hpp"
#include "run/run.hpp"
#include "run/run_options.hpp"
#include "test_model.hpp"

using namespace archdem;

namespace {

using archdem::testing::check;

RunOptions options(const std::string& case_path, const std::string& outdir) {
  RunOptions o;
  o.case_path = case_path;
  o.outdir = outdir;
  o.checkpoint_path = outdir + "/checkpoint.h5";
  o.checkpoint_every = 0;
  o.quiet = true;
  return o;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool exists(const std::string& path) { return std::filesystem::exists(path); }

// The finished run's files are there and the temporary results file is not.
bool outputs_complete(const std::string& outdir) {
  return exists(outdir + "/results.h5") && exists(outdir + "/results.xdmf") && exists(outdir + "/summary.json") &&
         !exists(outdir + "/.results.h5.partial");
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

int main(int argc, char** argv) {
  MpiSession session(&argc, &argv);
  MpiCommunicator comm;
  if (argc != 2) {
    std::cerr << "usage: archdem_mpi_run_driver OUTDIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  const std::string case_path = dir + "/stacked.h5";
  if (comm.rank() == 0) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    write_case(testing::stacked_blocks_case(300, 200), case_path);
  }
  comm.any(false);  // the case is written before any rank reads it

  const RunExit full = run_case(options(case_path, dir + "/full"), comm);
  check(comm, full.code == 3 && !full.skip_finalize, "full run: exit 3 (settle spent its budget)");
  check(comm, outputs_complete(dir + "/full"), "full run: results.h5, results.xdmf, summary.json");
  const std::string full_summary = read_text(dir + "/full/summary.json");
  check(comm, has(full_summary, "\"steps\": 500,"), "full run: 300 + 200 steps");
  check(comm, has(full_summary, "{\"name\": \"settle\", \"steps\": 300") &&
                  has(full_summary, "{\"name\": \"load\", \"steps\": 200"),
        "full run: both stages in order with their step counts");
  check(comm, has(full_summary, "stage 'settle' used its whole step budget (300 steps)"),
        "full run: the status names the stage that spent its budget");

  RunOptions truncated = options(case_path, dir + "/truncated");
  truncated.max_steps = 250;
  check(comm, run_case(truncated, comm).code == 0, "--max-steps 250: exit 0 (cut short, not exit 3)");
  const std::string truncated_summary = read_text(dir + "/truncated/summary.json");
  check(comm, has(truncated_summary, "\"steps\": 250,") && !has(truncated_summary, "\"load\""),
        "--max-steps 250: 250 steps, the load stage never started");

  RunOptions interrupt = options(case_path, dir + "/interrupt");
  interrupt.stop_after = 350;
  check(comm, run_case(interrupt, comm).code == 5, "--stop-after-steps 350: exit 5");
  check(comm, exists(interrupt.checkpoint_path) && outputs_complete(dir + "/interrupt"),
        "--stop-after-steps 350: checkpoint, histories and summary written");

  RunOptions restart = options(case_path, dir + "/restart");
  restart.restart = interrupt.checkpoint_path;
  check(comm, run_case(restart, comm).code == 0, "restart: exit 0");
  const std::string restart_summary = read_text(dir + "/restart/summary.json");
  check(comm, has(restart_summary, "\"steps\": 500,") && has(restart_summary, "{\"name\": \"settle\", \"steps\": 300") &&
                  has(restart_summary, "{\"name\": \"load\", \"steps\": 200"),
        "restart: the checkpoint's settle stage and the whole load stage");

  const RunExit bad = run_case(options(dir + "/no_such_case.h5", dir + "/bad"), comm);
  check(comm, bad.code == 2 && !exists(dir + "/bad"), "missing case file: exit 2, no output folder");
  return archdem::testing::mpi_failures == 0 ? 0 : 1;
}
