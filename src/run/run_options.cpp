#include "run/run_options.hpp"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>

#include "archdem/case_file.hpp"

namespace archdem {

void print_run_usage(std::FILE* out) {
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

namespace {

// A command-line error: the message goes to stderr with the usage, the exit status is 2.
struct UsageError {
  std::string message;
};

// What one argument asks for besides filling in the options.
enum class ArgumentEffect { None, Help, Version };

// Reads the arguments one at a time; an option's value is the argument after it.
class ArgumentReader {
 public:
  ArgumentReader(int argc, const char* const* argv) : argc_(argc), argv_(argv) {}
  bool done() const { return i_ >= argc_; }
  std::string next() { return argv_[i_++]; }
  std::string value_of(const std::string& option) {
    if (done()) throw UsageError{option + " needs a value"};
    return next();
  }
  // A step count: a whole number >= 0.
  std::int64_t count_of(const std::string& option) {
    const std::string v = value_of(option);
    char* end = nullptr;
    const long long n = std::strtoll(v.c_str(), &end, 10);
    if (!end || *end || n < 0) throw UsageError{option + " needs a number >= 0, got '" + v + "'"};
    return n;
  }

 private:
  int argc_;
  const char* const* argv_;
  int i_ = 1;
};

void set_progress_mode(const std::string& mode, RunOptions& o) {
  if (mode == "none") o.quiet = true;
  else if (mode == "line") o.progress_line = true;
  else if (mode == "log") o.progress_line = false;
  else if (mode != "auto") throw UsageError{"--progress needs auto, line, log or none, got '" + mode + "'"};
}

ArgumentEffect read_argument(ArgumentReader& in, RunOptions& o) {
  const std::string a = in.next();
  if (a == "-h" || a == "--help") return ArgumentEffect::Help;
  if (a == "--version") return ArgumentEffect::Version;
  if (a == "-o" || a == "--output") o.outdir = in.value_of(a);
  else if (a == "--max-steps") o.max_steps = in.count_of(a);
  else if (a == "--stop-after-steps") o.stop_after = in.count_of(a);
  // --test-inject-nan N (for the tests of the runtime guard, docs/robustness.md): at the first
  // check at or past step N the velocity of gridpoint 0 becomes NaN.
  else if (a == "--test-inject-nan") o.inject_nan = in.count_of(a);
  else if (a == "--quiet") o.quiet = true;
  else if (a == "--progress") set_progress_mode(in.value_of(a), o);
  else if (a == "--restart") o.restart = in.value_of(a);
  else if (a == "--checkpoint") o.checkpoint_path = in.value_of(a);
  else if (a == "--checkpoint-every") o.checkpoint_every = in.count_of(a);
  else if (!a.empty() && a[0] == '-') throw UsageError{"unknown option " + a};
  else if (o.case_path.empty()) o.case_path = a;
  else throw UsageError{"more than one case file given (" + a + ")"};
  return ArgumentEffect::None;
}

void fill_in_defaults(RunOptions& o) {
  if (o.outdir.empty()) {
    const std::filesystem::path p(o.case_path);
    o.outdir = (p.parent_path() / p.stem()).string();
  }
  if (o.checkpoint_path.empty()) o.checkpoint_path = o.outdir + "/checkpoint.h5";
}

}  // namespace

ParsedRunOptions parse_run_options(int argc, const char* const* argv, bool print) {
  RunOptions o;
  o.progress_line = isatty(fileno(stdout)) != 0;
  try {
    ArgumentReader in(argc, argv);
    while (!in.done()) {
      const ArgumentEffect effect = read_argument(in, o);
      if (effect == ArgumentEffect::Help && print) print_run_usage(stdout);
      if (effect == ArgumentEffect::Version && print)
        std::printf("archdem-mpi %s (case format %d)\n", ARCHDEM_VERSION, kCaseFormatVersion);
      if (effect != ArgumentEffect::None) return {std::nullopt, 0};
    }
    if (o.case_path.empty()) throw UsageError{"no case file given"};
  } catch (const UsageError& e) {
    if (print) {
      std::fprintf(stderr, "archdem-mpi: error: %s\n", e.message.c_str());
      print_run_usage(stderr);
    }
    return {std::nullopt, 2};
  }
  fill_in_defaults(o);
  return {std::move(o), 0};
}

}  // namespace archdem
