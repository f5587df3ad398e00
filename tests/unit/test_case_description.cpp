// Bridge description parsing/validation and the bridge generator (geometry, kinds, joints, groups).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "archdem/types.hpp"
#include "build/bridge_generator.hpp"
#include "build/description.hpp"

using namespace archdem;
using namespace archdem::build;

namespace {

const std::string kCases = std::string(ARCHDEM_SOURCE_DIR) + "/cases/prestwood";

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A small valid description: a 4-voussoir ring under a fill block with a platen.
const std::string kSmall = R"(name = "small"
width = 1.0

[arch]
shape = "segmental"
span = 2.0
rise = 0.5
thickness = 0.2
courses = 4
material = "masonry"

[abutments]
depth = 0.2
material = "masonry"

[backfill]
model = "block"
material = "soil"
depth_at_crown = 0.2
extent = 0.5

[platen]
width = 0.2
thickness = 0.1
position = 0.25
material = "masonry"

[materials.masonry]
law = "elastic"
density = 2000
young = "4 GPa"
poisson = 0.3

[materials.soil]
law = "mohr_coulomb"
density = 2000
young = "0.3 GPa"
poisson = 0.3
friction = "37 deg"
cohesion = "7 kPa"

[joints.mortar]
kn = "35 GPa/m"
ks = "7 GPa/m"
friction = 30
cohesion = "0.05 MPa"
tension = "0.05 MPa"

[joints.ring_backfill]
kn = "35 GPa/m"
ks = "7 GPa/m"
friction = 25
cohesion = 0
tension = 0

[joints.platen_backfill]
kn = "35 GPa/m"
ks = "7 GPa/m"
friction = 25
cohesion = 0
tension = 0

[mesh]
zone_size = 0.1

[[stages]]
name = "gravity"
kind = "equilibrium"

[[stages]]
name = "load"
kind = "loading"
group = "platen_top"
velocity_y = "-1 mm/s"
max_displacement = "2 cm"
)";

// 1-based line of the first occurrence of `what` in `text`.
int line_of(const std::string& text, const std::string& what) {
  const auto pos = text.find(what);
  EXPECT_NE(pos, std::string::npos) << what;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

// Parses `text`, expects an InputError, returns its message.
std::string error_of(const std::string& text) {
  try {
    parse_description(text, "bad.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

}  // namespace

TEST(CaseDescription, SmallDescriptionParses) {
  const auto d = parse_description(kSmall, "small.toml");
  EXPECT_EQ(d.arch.courses, 4);
  EXPECT_DOUBLE_EQ(d.arch.span, 2.0);
  EXPECT_DOUBLE_EQ(d.materials[0].material.young, 4e9);   // "4 GPa"
  EXPECT_DOUBLE_EQ(d.stages[1].velocity_y, -1e-3);         // "-1 mm/s"
  EXPECT_DOUBLE_EQ(d.stages[1].max_displacement, 0.02);    // "2 cm"
  EXPECT_DOUBLE_EQ(d.joints[0].joint.kn, 35e9);
  // Defaults: residual friction = friction, residual cohesion/tension zero; numerics from SolverParams.
  EXPECT_DOUBLE_EQ(d.joints[0].joint.friction_res_deg, 30.0);
  EXPECT_DOUBLE_EQ(d.joints[0].joint.cohesion_res, 0.0);
  EXPECT_DOUBLE_EQ(d.params.timestep_factor, SolverParams{}.timestep_factor);
  EXPECT_DOUBLE_EQ(d.abutments.back_width, 0.5);  // default: to the model end
}

TEST(CaseDescription, EveryShippedCaseParses) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(kCases)) {
    if (e.path().extension() != ".toml") continue;
    ++n;
    SCOPED_TRACE(e.path().string());
    const auto d = parse_description_file(e.path().string());
    EXPECT_EQ(d.name, e.path().stem().string());
    EXPECT_EQ(d.arch.courses, 40);
    EXPECT_DOUBLE_EQ(d.width, 3.8);
    const auto& bb = d.joints[static_cast<int>(InterfaceKind::BackfillBackfill)];
    if (d.backfill.model == BackfillModel::Voronoi) {
      // Table 3: kn = Kn / v_i.
      ASSERT_TRUE(bb.scaled_by_cell_size);
      EXPECT_DOUBLE_EQ(bb.joint.kn, bb.kn_times_size / d.backfill.voronoi.cell_size);
      EXPECT_DOUBLE_EQ(bb.joint.ks, bb.ks_times_size / d.backfill.voronoi.cell_size);
    }
  }
  EXPECT_EQ(n, 12);  // default, mc-block, ep-voronoi-10cm, 6 elastic sizes, 3 stiffness variants
}

TEST(CaseDescription, TableThreeStiffnessOfElasticTenCentimetreCells) {
  const auto d = parse_description_file(kCases + "/prestwood-el-voronoi-10cm.toml");
  const auto& j = d.joints[static_cast<int>(InterfaceKind::BackfillBackfill)].joint;
  EXPECT_DOUBLE_EQ(j.kn, 20e6 / 0.1);  // 20 MPa / v_i
  EXPECT_DOUBLE_EQ(j.ks, 10e6 / 0.1);
  EXPECT_DOUBLE_EQ(j.friction_deg, 37.0);
  EXPECT_DOUBLE_EQ(j.cohesion, 7e3);
}

TEST(CaseDescription, UnknownKeyNamesFileLineAndKey) {
  const auto text = replace(kSmall, "thickness = 0.2\n", "thicknes = 0.2\nthickness = 0.2\n");
  const auto msg = error_of(text);
  EXPECT_NE(msg.find("bad.toml:" + std::to_string(line_of(text, "thicknes =")) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'arch.thicknes'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown key"), std::string::npos) << msg;
}

TEST(CaseDescription, MissingKeyNamesFileLineAndKey) {
  const auto text = replace(kSmall, "span = 2.0\n", "");
  const auto msg = error_of(text);
  // The location is the table that lacks the key.
  EXPECT_NE(msg.find("bad.toml:" + std::to_string(line_of(text, "[arch]")) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'arch.span'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("required"), std::string::npos) << msg;
}

TEST(CaseDescription, WrongTypeNamesFileLineAndKey) {
  auto text = replace(kSmall, "courses = 4", "courses = 4.5");
  auto msg = error_of(text);
  EXPECT_NE(msg.find("bad.toml:" + std::to_string(line_of(text, "courses =")) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'arch.courses'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("wrong type"), std::string::npos) << msg;

  text = replace(kSmall, "span = 2.0", "span = true");
  msg = error_of(text);
  EXPECT_NE(msg.find("'arch.span'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("wrong type"), std::string::npos) << msg;
}

TEST(CaseDescription, WrongUnitIsAnError) {
  const auto text = replace(kSmall, "young = \"4 GPa\"", "young = \"4 GPa/m\"");
  const auto msg = error_of(text);
  EXPECT_NE(msg.find("bad.toml:" + std::to_string(line_of(text, "young = \"4 GPa/m\"")) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'materials.masonry.young'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("wrong unit"), std::string::npos) << msg;
}

TEST(CaseDescription, NegativeSizeNamesFileLineAndKey) {
  const auto text = replace(kSmall, "thickness = 0.2", "thickness = -0.2");
  const auto msg = error_of(text);
  EXPECT_NE(msg.find("bad.toml:" + std::to_string(line_of(text, "thickness = -0.2")) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'arch.thickness'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("positive"), std::string::npos) << msg;
}

TEST(CaseDescription, RiseAboveHalfSpanIsImpossibleForSegmental) {
  const auto text = replace(kSmall, "rise = 0.5", "rise = 1.2");
  const auto msg = error_of(text);
  EXPECT_NE(msg.find("bad.toml:" + std::to_string(line_of(text, "rise = 1.2")) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'arch.rise'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("span/2"), std::string::npos) << msg;
}

TEST(CaseDescription, PlatenOutsideTheFillIsAnError) {
  // Model from x = -0.5 to 2.5 m; a platen centred at 1.3 * span = 2.6 m is beyond the end.
  const auto text = replace(kSmall, "position = 0.25", "position = 1.3");
  const auto msg = error_of(text);
  EXPECT_NE(msg.find("bad.toml:" + std::to_string(line_of(text, "position = 1.3")) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'platen.position'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("outside the fill"), std::string::npos) << msg;
}

TEST(CaseDescription, UnknownMaterialAndMissingJointAreErrors) {
  auto msg = error_of(replace(kSmall, "material = \"soil\"", "material = \"sand\""));
  EXPECT_NE(msg.find("'backfill.material'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sand"), std::string::npos) << msg;
  msg = error_of(replace(kSmall, "[joints.platen_backfill]", "[joints.platen_backfil]"));
  EXPECT_NE(msg.find("'joints.platen_backfil'"), std::string::npos) << msg;
}

TEST(CaseDescription, SyntaxErrorNamesFileAndLine) {
  const auto text = replace(kSmall, "span = 2.0", "span = = 2.0");
  const auto msg = error_of(text);
  EXPECT_NE(msg.find("bad.toml:" + std::to_string(line_of(text, "span = = 2.0")) + ":"), std::string::npos) << msg;
}

TEST(BridgeGenerator, PrestwoodOutlines) {
  const auto d = parse_description_file(kCases + "/prestwood-default.toml");
  const auto g = bridge_outlines(d);
  ASSERT_EQ(g.voussoirs, 40);
  int voussoirs = 0;
  for (const auto& b : g.blocks) voussoirs += b.kind == BlockKind::Voussoir;
  EXPECT_EQ(voussoirs, 40);
  // Span and rise (intrados). Exact construction: springings and crown are polyline vertices.
  EXPECT_DOUBLE_EQ(g.intrados.front()[0], 0.0);
  EXPECT_DOUBLE_EQ(g.intrados.back()[0], 6.550);
  double crown = 0;
  for (const auto& p : g.intrados) crown = std::max(crown, p[1]);
  EXPECT_NEAR(crown, 1.428, 1e-12);
  // Ring thickness 0.22 m, radial: |extrados - intrados| at every joint.
  for (std::size_t i = 0; i < g.intrados.size(); ++i)
    EXPECT_NEAR(std::hypot(g.extrados[i][0] - g.intrados[i][0], g.extrados[i][1] - g.intrados[i][1]), 0.220, 1e-12);
  // Model about 8 m x 2 m.
  EXPECT_NEAR(g.model_right - g.model_left, 8.0, 1e-12);
  EXPECT_NEAR(fill_surface_y(d, g, 3.275) - g.base_y, 1.428 + 0.220 + 0.165 + 0.2, 1e-12);
  // Platen: 0.3 m wide, centred at quarter span (from the right springing), on the fill surface.
  const auto& p = g.blocks[g.platen].outline;
  EXPECT_NEAR(0.5 * (p[0][0] + p[1][0]), 0.75 * 6.550, 1e-12);
  EXPECT_NEAR(p[1][0] - p[0][0], 0.300, 1e-12);
  EXPECT_NEAR(p[0][1], 1.428 + 0.220 + 0.165, 1e-12);
  // Every outline is counter-clockwise; the fill domain plus ring, abutments and the opening below the
  // arch fill the 8 m rectangle up to the fill surface (no gaps, no overlaps in the layout).
  double area = 0;
  for (const auto& b : g.blocks) {
    EXPECT_GT(polygon_area(b.outline), 0.0);
    if (b.kind != BlockKind::Platen) area += polygon_area(b.outline);
  }
  Polygon opening = g.intrados;
  opening.push_back({6.550, g.base_y});
  opening.push_back({0.0, g.base_y});
  std::reverse(opening.begin(), opening.end());  // counter-clockwise
  area += polygon_area(opening);
  EXPECT_NEAR(area, 8.0 * (1.813 + 0.2), 1e-9);
}

TEST(BridgeGenerator, PrestwoodMeshedGeometryFixitiesAndGroups) {
  const auto d = parse_description_file(kCases + "/prestwood-default.toml");
  BuildReport rep;
  const CaseSpec c = build_case(d, &rep);
  const Model& m = c.model;
  ASSERT_EQ(m.blocks.size(), 44u);  // 40 voussoirs, 2 abutments, 1 fill block, 1 platen
  // Fill depth at the crown from the meshed gridpoints: fill top minus highest voussoir gridpoint.
  double ring_top = -1e9, fill_top = -1e9;
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    const auto k = m.blocks.kind[m.gp.block[i]];
    if (k == BlockKind::Voussoir) ring_top = std::max(ring_top, m.gp.y0[i]);
    if (k == BlockKind::Fill) fill_top = std::max(fill_top, m.gp.y0[i]);
    if (k == BlockKind::Voussoir || k == BlockKind::Platen) EXPECT_EQ(m.gp.fix[i], kFree);
  }
  // The crown extrados is a polyline vertex, so the meshed value is exact to round-off.
  EXPECT_NEAR(fill_top - ring_top, 0.165, 1e-9);
  const auto* base = c.group("base");
  const auto* top = c.group("platen_top");
  ASSERT_TRUE(base && top);
  EXPECT_FALSE(base->gp.empty());
  for (Index i : base->gp) {
    EXPECT_EQ(m.gp.fix[i], kFixXY);
    EXPECT_NEAR(m.gp.y0[i], -0.2, 1e-9);
  }
  ASSERT_GE(top->gp.size(), 2u);
  double xmin = 1e9, xmax = -1e9;
  for (Index i : top->gp) {
    EXPECT_EQ(m.blocks.kind[m.gp.block[i]], BlockKind::Platen);
    xmin = std::min(xmin, m.gp.x0[i]);
    xmax = std::max(xmax, m.gp.x0[i]);
  }
  EXPECT_NEAR(0.5 * (xmin + xmax), 0.75 * 6.550, 1e-9);  // platen centre at quarter span
  // Stages and histories as described.
  ASSERT_EQ(c.stages.size(), 2u);
  EXPECT_EQ(c.stages[1].load_group, "platen_top");
  EXPECT_DOUBLE_EQ(c.stages[1].velocity_y, -0.001);
  int points = 0;
  for (const auto& h : c.histories)
    if (h.kind == HistoryKind::GridpointUy) {
      ++points;
      EXPECT_EQ(m.blocks.kind[m.gp.block[h.gridpoint]], BlockKind::Voussoir);
    }
  EXPECT_EQ(points, 10);  // -4..4 and 5
  // The rounding rule and its bound.
  EXPECT_GT(rep.rounding, 0.0);
  EXPECT_LE(rep.rounding, 0.4 * rep.shortest_edge * (1 + 1e-12));
  EXPECT_LE(rep.rounding, 0.01 * rep.typical_edge * (1 + 1e-12));
  EXPECT_DOUBLE_EQ(m.rounding, rep.rounding);
}

namespace {

// The 10 cm elastic Voronoi case rebuilt at 10, 20 and 30 cm cells, the cell joints' kn rescaled as
// the parser does (kn = kn_times_cell_size / v_i), with the rule's reference stress given (0 = off).
std::array<BuildReport, 3> rounding_at_cell_sizes(double reference_stress) {
  auto d = parse_description_file(kCases + "/prestwood-el-voronoi-10cm.toml");
  d.rounding_reference_stress = reference_stress;
  auto& bb = d.joints[static_cast<int>(InterfaceKind::BackfillBackfill)];
  std::array<BuildReport, 3> r;
  const double sizes[3] = {0.1, 0.2, 0.3};
  for (int k = 0; k < 3; ++k) {
    d.backfill.voronoi.cell_size = sizes[k];
    bb.joint.kn = bb.kn_times_size / sizes[k];
    (void)build_case(d, &r[k]);
  }
  return r;
}

}  // namespace

TEST(BridgeGenerator, RoundingLengthDoesNotVaryWithTheVoronoiCellSize) {
  // The rounding length is a numerical parameter: across a cell-size sweep it must stay fixed, else
  // the sweep measures d as well as the cells. The rule takes e_typ from the structural blocks only
  // (a rule on all blocks would give d = 0.80 mm for the 10 cm cells and 2.2 mm for the 30 cm ones).
  const auto [r10, r20, r30] = rounding_at_cell_sizes(0.0);
  ASSERT_GT(r10.voronoi_cells, 3 * r30.voronoi_cells);
  EXPECT_DOUBLE_EQ(r10.typical_edge, r30.typical_edge);
  EXPECT_DOUBLE_EQ(r10.rounding, r20.rounding);
  EXPECT_DOUBLE_EQ(r10.rounding, r30.rounding);
  // Prestwood's voussoir edges (0.22 m radial) set it, and the cells' shortest edges allow it.
  EXPECT_DOUBLE_EQ(r10.rounding, 0.01 * r10.typical_edge);
  EXPECT_NEAR(r10.rounding, 0.0022, 1e-6);
  for (const BuildReport* r : {&r10, &r20, &r30}) EXPECT_LE(r->rounding, 0.4 * r->shortest_edge);
}

TEST(BridgeGenerator, RoundingReferenceStressMakesTheRoundingCoverTheSoftestJointsOverlap) {
  // Option (off by default): [numerics] rounding_reference_stress = sigma makes d at least the overlap
  // sigma / kn of the softest joint, which the contact geometry assumes below d. The cell joints'
  // kn = Kn / v_i makes that overlap grow with the cell size: at 400 kPa 2 mm at 10 cm (below the
  // 2.2 mm of the voussoirs' 1 %, so d stays), 4 mm at 20 cm, 6 mm at 30 cm, 4 mm at 10 cm with
  // Kn = 10 MPa. The stiff joints (35 GPa/m) would need 11 um and never count.
  const auto [r10, r20, r30] = rounding_at_cell_sizes(400e3);
  BuildReport soft, block;
  EXPECT_DOUBLE_EQ(r10.softest_kn, 20e6 / 0.1);
  EXPECT_NEAR(r10.overlap_at_reference, 2.0e-3, 1e-12);
  EXPECT_DOUBLE_EQ(r10.rounding, 0.01 * r10.typical_edge);
  EXPECT_NEAR(r20.rounding, 4.0e-3, 1e-12);
  EXPECT_NEAR(r30.rounding, 6.0e-3, 1e-12);
  auto d = parse_description_file(kCases + "/prestwood-el-voronoi-10cm-kn10.toml");
  d.rounding_reference_stress = 400e3;
  (void)build_case(d, &soft);
  EXPECT_NEAR(soft.rounding, 4.0e-3, 1e-12);
  d = parse_description_file(kCases + "/prestwood-default.toml");
  BuildReport plain;
  (void)build_case(d, &plain);
  d.rounding_reference_stress = 400e3;
  (void)build_case(d, &block);
  EXPECT_DOUBLE_EQ(block.rounding, plain.rounding);
}

TEST(BridgeGenerator, IntradosHistoryPointsSitOnTheIntrados) {
  const auto d = parse_description_file(kCases + "/prestwood-default.toml");
  const CaseSpec c = build_case(d);
  const auto g = bridge_outlines(d);
  for (const auto& h : c.histories) {
    if (h.kind != HistoryKind::GridpointUy || h.name == "uy_p5") continue;
    // Nearest intrados vertex distance: the chosen gridpoint lies within one zone size of its target
    // (boundary gridpoints are at most h apart along the intrados).
    const double x = c.model.gp.x0[h.gridpoint];
    double best = 1e9;
    for (const auto& p : g.intrados) best = std::min(best, std::hypot(p[0] - x, p[1] - c.model.gp.y0[h.gridpoint]));
    EXPECT_LT(best, d.zone_size) << h.name;
  }
}

TEST(BridgeGenerator, BlockKindsAndInterfaceJointMapping) {
  const auto d = parse_description(kSmall, "small.toml");
  const CaseSpec c = build_case(d);
  const Model& m = c.model;
  ASSERT_EQ(m.blocks.size(), 4u + 2u + 1u + 1u);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(m.blocks.kind[i], BlockKind::Voussoir);
  EXPECT_EQ(m.blocks.kind[4], BlockKind::Abutment);
  EXPECT_EQ(m.blocks.kind[5], BlockKind::Abutment);
  EXPECT_EQ(m.blocks.kind[6], BlockKind::Fill);
  EXPECT_EQ(m.blocks.kind[7], BlockKind::Platen);
  auto joint = [&](BlockKind a, BlockKind b) -> const JointMaterial& {
    const Index j = m.interface_joint[static_cast<int>(interface_kind(a, b))];
    EXPECT_GE(j, 0);
    return m.joint_materials.at(std::max<Index>(j, 0));
  };
  EXPECT_DOUBLE_EQ(joint(BlockKind::Voussoir, BlockKind::Voussoir).friction_deg, 30.0);   // mortar
  EXPECT_DOUBLE_EQ(joint(BlockKind::Voussoir, BlockKind::Abutment).friction_deg, 30.0);   // springing = mortar
  EXPECT_DOUBLE_EQ(joint(BlockKind::Voussoir, BlockKind::Abutment).cohesion, 0.05e6);
  EXPECT_DOUBLE_EQ(joint(BlockKind::Fill, BlockKind::Voussoir).friction_deg, 25.0);       // ring-backfill
  EXPECT_DOUBLE_EQ(joint(BlockKind::Fill, BlockKind::Voussoir).cohesion, 0.0);
  EXPECT_DOUBLE_EQ(joint(BlockKind::Fill, BlockKind::Abutment).friction_deg, 25.0);       // as ring-backfill
  EXPECT_DOUBLE_EQ(joint(BlockKind::Platen, BlockKind::Fill).friction_deg, 25.0);         // platen-backfill
  EXPECT_EQ(m.interface_joint[static_cast<int>(InterfaceKind::BackfillBackfill)], -1);    // one block: none
  // Zone materials follow the blocks: masonry (0) for ring, abutments, platen; soil (1) for the fill.
  for (std::size_t z = 0; z < m.zones.size(); ++z)
    EXPECT_EQ(m.zones.material[z], m.blocks.kind[m.zones.block[z]] == BlockKind::Fill ? 1 : 0);
}

TEST(BridgeGenerator, BareRingHasNoFillJoints) {
  std::string text = kSmall;
  text = replace(text, "model = \"block\"", "model = \"none\"");
  text = replace(text, "material = \"soil\"\ndepth_at_crown = 0.2\nextent = 0.5\n", "");
  text = replace(text, "[platen]\nwidth = 0.2\nthickness = 0.1\nposition = 0.25\nmaterial = \"masonry\"\n", "");
  text = text.substr(0, text.find("[[stages]]\nname = \"load\""));
  const auto d = parse_description(text, "bare.toml");
  const CaseSpec c = build_case(d);
  for (auto k : c.model.blocks.kind) EXPECT_TRUE(k == BlockKind::Voussoir || k == BlockKind::Abutment);
  EXPECT_EQ(c.group("platen_top"), nullptr);
}

// field_loads: loads with units, full width, in N; the builder passes them to the case.
TEST(CaseDescription, FieldLoadsParseWithUnits) {
  const auto text = kSmall + "\n[histories]\nfield_loads = [\"100 kN\", \"0.25 MN\", 300000]\n";
  const auto d = parse_description(text, "small.toml");
  ASSERT_EQ(d.field_loads.size(), 3u);
  EXPECT_DOUBLE_EQ(d.field_loads[0], 1e5);
  EXPECT_DOUBLE_EQ(d.field_loads[1], 2.5e5);
  EXPECT_DOUBLE_EQ(d.field_loads[2], 3e5);  // a bare number is SI (N)
  EXPECT_TRUE(parse_description(kSmall, "small.toml").field_loads.empty());  // default: none
}

TEST(CaseDescription, BadFieldLoadsNameTheEntry) {
  // Negative, not increasing, wrong unit, wrong type: each names the entry (line and key).
  auto text = kSmall + "\n[histories]\nfield_loads = [\"100 kN\", \"-50 kN\"]\n";
  auto msg = error_of(text);
  EXPECT_NE(msg.find("bad.toml:" + std::to_string(line_of(text, "field_loads =")) + ":"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'histories.field_loads[1]'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("positive"), std::string::npos) << msg;

  msg = error_of(kSmall + "\n[histories]\nfield_loads = [\"200 kN\", \"100 kN\"]\n");
  EXPECT_NE(msg.find("'histories.field_loads[1]'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("strictly increasing"), std::string::npos) << msg;
  msg = error_of(kSmall + "\n[histories]\nfield_loads = [\"100 kN\", \"100 kN\"]\n");  // equal: not increasing
  EXPECT_NE(msg.find("strictly increasing"), std::string::npos) << msg;

  msg = error_of(kSmall + "\n[histories]\nfield_loads = [\"100 kPa\"]\n");
  EXPECT_NE(msg.find("'histories.field_loads[0]'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("wrong unit"), std::string::npos) << msg;

  msg = error_of(kSmall + "\n[histories]\nfield_loads = \"100 kN\"\n");
  EXPECT_NE(msg.find("'histories.field_loads'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("wrong type"), std::string::npos) << msg;
}
