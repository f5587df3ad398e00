// libFuzzer target: bytes -> TOML bridge description parser -> case builder up to validation.
// Any InputError is the expected answer to bad input; anything else (a crash, another exception,
// a sanitizer report) is a bug. Build: cmake -DARCHDEM_FUZZ=ON (clang), docs/robustness.md.
#include <cstddef>
#include <cstdint>
#include <string>

#include "archdem/case_file.hpp"
#include "archdem/types.hpp"
#include "build/bridge_generator.hpp"
#include "build/description.hpp"

using namespace archdem;

namespace {

// The builder meshes the model: bound the work per input so that the fuzzer explores the parser and
// the checks rather than spending seconds meshing a fine (valid) model. Estimated zones and Voronoi
// cells from the model's bounding size; inputs above the bounds are parsed and validated only.
bool small_enough(const build::BridgeDescription& d) {
  const double len = d.arch.span + 2 * d.backfill.extent + 1.0;
  const double height = d.arch.rise + d.arch.thickness + d.backfill.depth_at_crown + d.abutments.depth + 1.0;
  const double area = len * height;
  if (!(d.zone_size > 0) || area / (d.zone_size * d.zone_size) > 3000) return false;
  if (d.backfill.model == build::BackfillModel::Voronoi) {
    const double v = d.backfill.voronoi.cell_size;
    if (!(v > 0) || area / (v * v) > 300 || d.backfill.voronoi.lloyd_iterations > 5) return false;
  }
  return d.arch.courses <= 200 && d.arch.intrados.size() <= 200;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const build::BridgeDescription d = build::parse_description(text, "fuzz.toml");
    if (!small_enough(d)) return 0;
    const CaseSpec c = build::build_case(d);
    validate_case(c);  // what write_case checks before writing
  } catch (const InputError&) {
  }
  return 0;
}
