#pragma once
// The human-readable bridge description (TOML) and its parser/validator.
// Key reference, units and defaults: docs/case-format.md, section "Bridge description".
// Every error is an InputError "file:line:column: key 'a.b.c': what is wrong".
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "archdem/case.hpp"
#include "archdem/materials.hpp"

namespace archdem::build {

using XY = std::array<double, 2>;

enum class ArchShape : std::uint8_t { Segmental, Semicircular, Points };
enum class BackfillModel : std::uint8_t { None, Block, Voronoi };
enum class PointSurface : std::uint8_t { Intrados, Extrados, FillSurface };

struct NamedZoneMaterial {
  std::string name;
  ZoneMaterial material;
};

struct ArchDescription {
  ArchShape shape = ArchShape::Segmental;
  double span = 0;       // m, clear span between the intrados springings
  double rise = 0;       // m, intrados rise
  double thickness = 0;  // m, ring thickness (radial)
  int courses = 0;       // voussoirs
  // Shape Points: intrados and extrados corner lists, left springing to right springing, one point more
  // than voussoirs; voussoir i is intrados[i], intrados[i+1], extrados[i+1], extrados[i].
  std::vector<XY> intrados, extrados;
  std::string material;
};

struct AbutmentDescription {
  double depth = 0.2;        // m, base level below the intrados springing level
  double back_width = -1;    // m, from the intrados springing to the abutment's back face; < 0: to model end
  std::string material;
};

struct VoronoiDescription {
  double cell_size = 0.1;    // v_i, m
  std::uint64_t seed = 1;
  int lloyd_iterations = 0;
  double min_edge_fraction = 0.2;
};

struct BackfillDescription {
  BackfillModel model = BackfillModel::None;
  double depth_at_crown = 0;  // m, above the crown extrados
  double extent = 0;          // m, horizontal, from each intrados springing to the model end
  std::vector<XY> ground_line;  // optional fill surface, left to right; empty: level at crown + depth
  std::string material;
  VoronoiDescription voronoi;
};

struct PlatenDescription {
  bool present = false;
  double width = 0.3;         // m
  double thickness = 0.1;     // m
  double position = 0.25;     // centre, as a fraction of the span from the left intrados springing
  std::string material;
};

struct JointDescription {
  bool present = false;
  JointMaterial joint;
  // Backfill-backfill only: stiffness given as kn * v_i (Pa), so that kn = value / v_i (paper Table 3).
  bool scaled_by_cell_size = false;
  double kn_times_size = 0, ks_times_size = 0;
};

struct PointDescription {
  std::string name;
  double x_fraction = 0;  // along the span from the left intrados springing
  PointSurface on = PointSurface::Intrados;
};

struct BridgeDescription {
  std::string source_file;
  std::string name;
  double width = 1.0;        // out-of-plane width, m
  double gravity = 9.81;     // m/s^2, acting in -y
  ArchDescription arch;
  AbutmentDescription abutments;
  BackfillDescription backfill;
  PlatenDescription platen;
  std::vector<NamedZoneMaterial> materials;
  std::array<JointDescription, 5> joints;  // by InterfaceKind
  double zone_size = 0.1;    // h, m
  double min_angle_deg = 20.0;
  std::vector<StageSpec> stages;
  bool platen_histories = true;
  std::vector<PointDescription> points;
  std::int64_t history_interval = 100;
  std::int64_t field_interval = 0;
  std::vector<double> field_loads;  // N, full width, strictly increasing (empty = none)
  SolverParams params;
  double rounding = 0;       // m, 0 = default rule (docs/case-format.md)
  // Pa, 0 = off: when given, the rule's d also covers the overlap of the softest joint at this normal
  // stress (docs/case-format.md; off by default: on the Prestwood sweep it did not pay, validation.md 5)
  double rounding_reference_stress = 0;

  Index material_index(const std::string& name) const;  // -1 if absent
};

// Parses and validates a description file. Throws InputError with file:line:column and key.
BridgeDescription parse_description_file(const std::string& path);
// Same, from text (`source_name` is used in messages).
BridgeDescription parse_description(const std::string& text, const std::string& source_name);

const char* interface_kind_key(InterfaceKind k);  // "mortar", "ring_backfill", ...

}  // namespace archdem::build
