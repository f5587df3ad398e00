// archdem-build: bridge description (TOML) -> case file (HDF5). Thin main; the work is in src/build.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "archdem/case_file.hpp"
#include "build/bridge_generator.hpp"
#include "build/description.hpp"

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
  try {
    const auto desc = archdem::build::parse_description_file(input);
    archdem::build::BuildReport rep;
    const auto c = archdem::build::build_case(desc, &rep);
    archdem::write_case(c, output);
    std::printf("case         %s\n", c.model.name.c_str());
    std::printf("model size   %zu blocks (%zu Voronoi cells), %zu gridpoints, %zu zones\n", rep.blocks, rep.voronoi_cells,
                rep.gridpoints, rep.zones);
    std::printf("shortest edge  %.6g m\n", rep.shortest_edge);
    std::printf("smallest zone  %.6g m^2\n", rep.smallest_zone_area);
    std::printf("rounding       %.6g m (%s)\n", rep.rounding,
                !rep.rounding_from_rule               ? "given in [numerics]"
                : desc.rounding_reference_stress > 0 ? "rule: min(max(0.01 * typical edge, reference stress / softest kn), "
                                                       "0.4 * shortest edge)"
                                                     : "rule: min(0.01 * typical edge, 0.4 * shortest edge)");
    std::printf("typical edge   %.6g m\n", rep.typical_edge);
    if (desc.rounding_reference_stress > 0)
      std::printf("softest kn     %.6g Pa/m: overlap %.6g m at %.6g Pa (rounding_reference_stress)\n", rep.softest_kn,
                  rep.overlap_at_reference, desc.rounding_reference_stress);
    if (rep.overlap_at_reference > rep.rounding)
      std::printf("warning: the rounding length %.6g m is below the overlap %.6g m of the softest joint at the "
                  "reference stress: the contact geometry assumes overlaps below d (docs/case-format.md)\n",
                  rep.rounding, rep.overlap_at_reference);
    std::printf("written        %s\n", output.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "archdem-build: error: %s\n", e.what());
    return 1;
  }
}
