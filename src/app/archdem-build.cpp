// archdem-build: bridge description (TOML) -> case file (HDF5). Reads the command line; the work is
// in src/build (build_command.hpp).
#include <cstdio>
#include <string>

#include "archdem/case_file.hpp"
#include "build/build_command.hpp"

namespace {

void usage(std::FILE* out) {
  std::fputs(
      "usage: archdem-build DESCRIPTION.toml -o CASE.h5\n"
      "\n"
      "Builds an archdem case file (HDF5, docs/case-format.md) from a bridge description\n"
      "(TOML, reference in docs/case-format.md). On any error nothing is written.\n"
      "\n"
      "options:\n"
      "  -o, --output PATH   case file to write (required)\n"
      "  -h, --help          this help\n"
      "      --version       print the version\n",
      out);
}

}  // namespace

int main(int argc, char** argv) {
  std::string input, output;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-h" || a == "--help") {
      usage(stdout);
      return 0;
    }
    if (a == "--version") {
      std::printf("archdem-build %s (case format %d)\n", ARCHDEM_VERSION, archdem::kCaseFormatVersion);
      return 0;
    }
    if (a == "-o" || a == "--output") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "archdem-build: error: %s needs a path\n", a.c_str());
        return 2;
      }
      output = argv[++i];
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "archdem-build: error: unknown option %s\n", a.c_str());
      usage(stderr);
      return 2;
    } else if (input.empty()) {
      input = a;
    } else {
      std::fprintf(stderr, "archdem-build: error: more than one description given (%s)\n", a.c_str());
      return 2;
    }
  }
  if (input.empty() || output.empty()) {
    std::fprintf(stderr, "archdem-build: error: need a description and -o CASE.h5\n");
    usage(stderr);
    return 2;
  }
  return archdem::build::build_case_file(input, output);
}
