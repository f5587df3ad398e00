#pragma once
// BridgeDescription -> block outlines -> meshed Model -> CaseSpec (materials, interface joints,
// fixities, groups, stages, histories). Geometry conventions: docs/case-format.md and
// cases/prestwood/README.md (origin at the left intrados springing, y up, base at -abutments.depth).
#include <cstddef>
#include <vector>

#include "archdem/case.hpp"
#include "archdem/geometry.hpp"
#include "build/description.hpp"

namespace archdem::build {

struct BridgeGeometry {
  std::vector<BlockOutline> blocks;  // voussoirs (left to right), abutment L, abutment R, fill, platen
  Index first_voussoir = 0, voussoirs = 0;
  Index abutment_left = -1, abutment_right = -1;
  Index first_fill = -1, fill_blocks = 0;
  Index platen = -1;
  double model_left = 0, model_right = 0;  // x of the model ends, m
  double base_y = 0;                       // base level, m
  double platen_top = 0;                   // y of the platen top, m
  std::vector<XY> intrados, extrados;      // ring corner polylines, left to right
  Polygon fill_domain;                     // empty without backfill
  std::size_t voronoi_cells = 0;
  double voronoi_shortest_edge = 0;
};

// Fill-surface height at x (level, or the ground line).
double fill_surface_y(const BridgeDescription& d, const BridgeGeometry& g, double x);

// Block outlines only (no meshing): Voronoi tessellation of the fill included.
BridgeGeometry bridge_outlines(const BridgeDescription& d);

struct BuildReport {
  std::size_t blocks = 0, gridpoints = 0, zones = 0, voronoi_cells = 0;
  double shortest_edge = 0;        // m, shortest block boundary edge between gridpoints
  double smallest_zone_area = 0;   // m^2
  double typical_edge = 0;         // m, median block outline edge (the rounding rule's "typical edge")
  double softest_kn = 0;           // Pa/m, the smallest normal stiffness of the joints in the model
  double overlap_at_reference = 0; // m, reference stress / softest_kn (the rule's overlap term)
  double rounding = 0;             // m, used
  bool rounding_from_rule = true;  // false when given in [numerics]
  double min_angle_deg = 0, max_edge = 0;
};

// The whole pipeline. Throws InputError for descriptions that cannot be built.
CaseSpec build_case(const BridgeDescription& d, BuildReport* report = nullptr);

// The default rounding rule (docs/case-format.md):
// min(max(0.01 * typical edge, overlap at the reference stress), 0.4 * shortest edge); the overlap is 0
// unless [numerics] rounding_reference_stress is given.
double default_rounding(double typical_edge, double shortest_edge, double overlap_at_reference);

}  // namespace archdem::build
