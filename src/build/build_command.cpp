#include "build/build_command.hpp"

#include <cstdio>
#include <exception>

#include "archdem/case_file.hpp"
#include "build/bridge_generator.hpp"
#include "build/description.hpp"

namespace archdem::build {

namespace {

const char* rounding_origin(const BridgeDescription& desc, const BuildReport& rep) {
  if (!rep.rounding_from_rule) return "given in [numerics]";
  if (desc.rounding_reference_stress > 0)
    return "rule: min(max(0.01 * typical edge, reference stress / softest kn), 0.4 * shortest edge)";
  return "rule: min(0.01 * typical edge, 0.4 * shortest edge)";
}

void print_build_report(const BridgeDescription& desc, const CaseSpec& c, const BuildReport& rep,
                        const std::string& case_path) {
  std::printf("case         %s\n", c.model.name.c_str());
  std::printf("model size   %zu blocks (%zu Voronoi cells), %zu gridpoints, %zu zones\n", rep.blocks, rep.voronoi_cells,
              rep.gridpoints, rep.zones);
  std::printf("shortest edge  %.6g m\n", rep.shortest_edge);
  std::printf("smallest zone  %.6g m^2\n", rep.smallest_zone_area);
  std::printf("rounding       %.6g m (%s)\n", rep.rounding, rounding_origin(desc, rep));
  std::printf("typical edge   %.6g m\n", rep.typical_edge);
  if (desc.rounding_reference_stress > 0)
    std::printf("softest kn     %.6g Pa/m: overlap %.6g m at %.6g Pa (rounding_reference_stress)\n", rep.softest_kn,
                rep.overlap_at_reference, desc.rounding_reference_stress);
  if (rep.overlap_at_reference > rep.rounding)
    std::printf("warning: the rounding length %.6g m is below the overlap %.6g m of the softest joint at the "
                "reference stress: the contact geometry assumes overlaps below d (docs/case-format.md)\n",
                rep.rounding, rep.overlap_at_reference);
  std::printf("written        %s\n", case_path.c_str());
}

}  // namespace

int build_case_file(const std::string& description_path, const std::string& case_path) {
  try {
    const BridgeDescription desc = parse_description_file(description_path);
    BuildReport rep;
    const CaseSpec c = build_case(desc, &rep);
    write_case(c, case_path);
    print_build_report(desc, c, rep, case_path);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "archdem-build: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace archdem::build
