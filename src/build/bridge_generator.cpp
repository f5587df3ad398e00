#include "build/bridge_generator.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "archdem/types.hpp"

namespace archdem::build {

double default_rounding(double typical_edge, double shortest_edge, double overlap_at_reference) {
  // Itasca: d about 1% of a typical block edge; and, as an option (overlap_at_reference 0 by default),
  // at least the overlap of the softest joint at the reference stress, because the rounded-corner
  // geometry assumes overlaps below d (past it a corner's gap and normal jump:
  // docs/theory-contacts.md section 4). Contacts need d below half the shortest
  // edge (Itasca UDEC's minimum edge length 2d, docs/theory-contacts.md section 2), 0.4 keeps a margin.
  return std::min(std::max(0.01 * typical_edge, overlap_at_reference), 0.4 * shortest_edge);
}

double fill_surface_y(const BridgeDescription& d, const BridgeGeometry& g, double x) {
  const auto& gl = d.backfill.ground_line;
  if (gl.empty()) return d.arch.rise + d.arch.thickness + d.backfill.depth_at_crown;
  (void)g;
  for (std::size_t i = 1; i < gl.size(); ++i)
    if (x <= gl[i][0]) return gl[i - 1][1] + (gl[i][1] - gl[i - 1][1]) * (x - gl[i - 1][0]) / (gl[i][0] - gl[i - 1][0]);
  return gl.back()[1];
}

namespace {

// Ring corner polylines: shape Points as given; otherwise concentric circles with radial joints.
void ring_polylines(const ArchDescription& a, std::vector<XY>& in, std::vector<XY>& ex) {
  in.clear();
  ex.clear();
  if (a.shape == ArchShape::Points) {
    in = a.intrados;
    ex = a.extrados;
    return;
  }
  const double f = a.rise, L = a.span;
  const double R = (L * L / 4.0 + f * f) / (2.0 * f);
  const double half = a.shape == ArchShape::Semicircular ? kPi / 2 : std::asin(std::min(1.0, L / 2.0 / R));
  const double cx = L / 2, cy = f - R;
  for (int i = 0; i <= a.courses; ++i) {
    const double th = -half + 2.0 * half * i / a.courses;  // from the vertical, positive to the right
    in.push_back({cx + R * std::sin(th), cy + R * std::cos(th)});
    ex.push_back({cx + (R + a.thickness) * std::sin(th), cy + (R + a.thickness) * std::cos(th)});
  }
  // Exact springings and crown (no round-off in the reported geometry).
  in.front() = {0.0, 0.0};
  in.back() = {L, 0.0};
  if (a.shape == ArchShape::Semicircular) {
    ex.front() = {-a.thickness, 0.0};
    ex.back() = {L + a.thickness, 0.0};
  }
}

void push_unique(Polygon& p, XY q) {
  if (p.empty() || std::hypot(p.back()[0] - q[0], p.back()[1] - q[1]) > 1e-12) p.push_back(q);
}

double polyline_y(const std::vector<XY>& pl, double x) {
  for (std::size_t i = 1; i < pl.size(); ++i)
    if (x <= pl[i][0]) return pl[i - 1][1] + (pl[i][1] - pl[i - 1][1]) * (x - pl[i - 1][0]) / (pl[i][0] - pl[i - 1][0]);
  return pl.back()[1];
}

void add_voussoirs(const BridgeDescription& d, BridgeGeometry& g) {
  const auto& a = d.arch;
  const Index masonry = d.material_index(a.material);
  g.first_voussoir = 0;
  for (int i = 0; i < a.courses; ++i) {
    BlockOutline b;
    b.kind = BlockKind::Voussoir;
    b.material = masonry;
    b.outline = {g.intrados[i], g.intrados[i + 1], g.extrados[i + 1], g.extrados[i]};
    if (polygon_area(b.outline) <= 0)
      throw InputError(d.source_file + ": key 'arch': voussoir " + std::to_string(i) +
                       " is not a counter-clockwise quadrilateral (check the intrados/extrados points)");
    g.blocks.push_back(std::move(b));
  }
  g.voussoirs = a.courses;
}

// x of the abutments' back faces.
double left_back_face(const BridgeDescription& d) { return -d.abutments.back_width; }
double right_back_face(const BridgeDescription& d) { return d.arch.span + d.abutments.back_width; }

// The two abutments: from the base up to the skewback, back to their back faces.
void add_abutments(const BridgeDescription& d, BridgeGeometry& g) {
  const XY sl = g.intrados.front(), el = g.extrados.front();
  const XY sr = g.intrados.back(), er = g.extrados.back();
  const double xl = left_back_face(d), xr = right_back_face(d);
  if (!(el[0] > xl) || !(er[0] < xr) || el[1] < sl[1] - 1e-12 || er[1] < sr[1] - 1e-12)
    throw InputError(d.source_file + ": key 'abutments.back_width': the skewback does not fit on the abutment");
  BlockOutline b;
  b.kind = BlockKind::Abutment;
  b.material = d.material_index(d.abutments.material);
  push_unique(b.outline, {xl, g.base_y});
  push_unique(b.outline, {sl[0], g.base_y});
  push_unique(b.outline, sl);
  push_unique(b.outline, el);
  push_unique(b.outline, {xl, el[1]});
  g.abutment_left = static_cast<Index>(g.blocks.size());
  g.blocks.push_back(b);
  b.outline.clear();
  push_unique(b.outline, {sr[0], g.base_y});
  push_unique(b.outline, {xr, g.base_y});
  push_unique(b.outline, {xr, er[1]});
  push_unique(b.outline, er);
  push_unique(b.outline, sr);
  g.abutment_right = static_cast<Index>(g.blocks.size());
  g.blocks.push_back(b);
}

// The platen's underside: from x0 to x1 at height y on the fill surface.
struct PlatenFootprint {
  double x0 = 0, x1 = 0, y = 0;
};

PlatenFootprint platen_footprint(const BridgeDescription& d, const BridgeGeometry& g) {
  if (!d.platen.present) return {};
  const double xc = d.platen.position * d.arch.span;
  return {xc - d.platen.width / 2, xc + d.platen.width / 2, fill_surface_y(d, g, xc)};
}

// x of the fill surface's vertices, right to left: model ends, ground-line vertices and the platen
// corners (vertices of the fill surface so that both sides share them).
std::vector<double> fill_top_xs(const BridgeDescription& d, const BridgeGeometry& g, const PlatenFootprint& platen) {
  std::vector<double> xs = {g.model_right, g.model_left};
  for (const auto& q : d.backfill.ground_line) xs.push_back(q[0]);
  if (d.platen.present) {
    xs.push_back(platen.x0);
    xs.push_back(platen.x1);
  }
  std::sort(xs.begin(), xs.end(), std::greater<double>());
  xs.erase(std::unique(xs.begin(), xs.end(), [](double u, double v) { return std::abs(u - v) < 1e-12; }), xs.end());
  return xs;
}

// The region the fill occupies: above the extrados and the abutments (and beside the abutments down
// to the base when they end short of the model ends), below the fill surface.
Polygon fill_domain(const BridgeDescription& d, const BridgeGeometry& g, const PlatenFootprint& platen) {
  const double crown_ex = polyline_y(g.extrados, d.arch.span / 2);
  const double crown_surface = fill_surface_y(d, g, d.arch.span / 2);
  if (crown_surface <= crown_ex)
    throw InputError(d.source_file + ": key 'backfill.ground_line': the fill surface is below the crown extrados");
  const XY el = g.extrados.front(), er = g.extrados.back();
  const double xl = left_back_face(d), xr = right_back_face(d);
  Polygon p;
  const bool beside = xl > g.model_left + 1e-12;
  if (beside) {
    push_unique(p, {g.model_left, g.base_y});
    push_unique(p, {xl, g.base_y});
  }
  push_unique(p, {xl, el[1]});
  for (std::size_t i = 0; i < g.extrados.size(); ++i) push_unique(p, g.extrados[i]);
  push_unique(p, {xr, er[1]});
  if (beside) {
    push_unique(p, {xr, g.base_y});
    push_unique(p, {g.model_right, g.base_y});
  }
  for (double x : fill_top_xs(d, g, platen)) push_unique(p, {x, fill_surface_y(d, g, x)});
  if (polygon_area(p) <= 0) throw InputError(d.source_file + ": key 'backfill': the fill domain is degenerate");
  return p;
}

// Cells numbered along a Hilbert curve of their centroids (the tessellation's own order is the random
// order of its seeds): neighbours in the fill are then neighbours in memory, which cuts the step's CPU
// time by 10 to 12 % on the 5 cm case (measured with archdem-bench).
void add_voronoi_cells(const BridgeDescription& d, Index fill_mat, BridgeGeometry& g) {
  VoronoiParams vp;
  vp.mean_size = d.backfill.voronoi.cell_size;
  vp.seed = d.backfill.voronoi.seed;
  vp.lloyd_iterations = d.backfill.voronoi.lloyd_iterations;
  vp.min_edge_fraction = d.backfill.voronoi.min_edge_fraction;
  VoronoiReport rep;
  auto cells = voronoi_tessellation(g.fill_domain, vp, &rep);
  std::vector<Point2> centre(cells.size(), Point2{0.0, 0.0});
  for (std::size_t k = 0; k < cells.size(); ++k) {
    for (const Point2& q : cells[k]) {
      centre[k][0] += q[0];
      centre[k][1] += q[1];
    }
    centre[k][0] /= static_cast<double>(cells[k].size());
    centre[k][1] /= static_cast<double>(cells[k].size());
  }
  for (std::size_t k : hilbert_order(centre)) g.blocks.push_back({std::move(cells[k]), BlockKind::Cell, fill_mat});
  g.fill_blocks = static_cast<Index>(cells.size());
  g.voronoi_cells = rep.cells;
  g.voronoi_shortest_edge = rep.shortest_edge;
}

void add_fill(const BridgeDescription& d, const PlatenFootprint& platen, BridgeGeometry& g) {
  g.fill_domain = fill_domain(d, g, platen);
  const Index fill_mat = d.material_index(d.backfill.material);
  g.first_fill = static_cast<Index>(g.blocks.size());
  if (d.backfill.model == BackfillModel::Block) {
    g.blocks.push_back({g.fill_domain, BlockKind::Fill, fill_mat});
    g.fill_blocks = 1;
  } else {
    add_voronoi_cells(d, fill_mat, g);
  }
}

void add_platen(const BridgeDescription& d, const PlatenFootprint& platen, BridgeGeometry& g) {
  g.platen_top = platen.y + d.platen.thickness;
  BlockOutline b;
  b.kind = BlockKind::Platen;
  b.material = d.material_index(d.platen.material);
  b.outline = {{platen.x0, platen.y}, {platen.x1, platen.y}, {platen.x1, g.platen_top}, {platen.x0, g.platen_top}};
  g.platen = static_cast<Index>(g.blocks.size());
  g.blocks.push_back(b);
}

}  // namespace

BridgeGeometry bridge_outlines(const BridgeDescription& d) {
  BridgeGeometry g;
  const bool fill = d.backfill.model != BackfillModel::None;
  ring_polylines(d.arch, g.intrados, g.extrados);
  add_voussoirs(d, g);
  g.base_y = -d.abutments.depth;
  g.model_left = fill ? -d.backfill.extent : left_back_face(d);
  g.model_right = fill ? d.arch.span + d.backfill.extent : right_back_face(d);
  add_abutments(d, g);
  const PlatenFootprint platen = platen_footprint(d, g);
  if (fill) add_fill(d, platen, g);
  if (d.platen.present) add_platen(d, platen, g);
  return g;
}

namespace {

MeshReport mesh_outlines(const BridgeDescription& d, const BridgeGeometry& g, Model& m) {
  MeshParams mp;
  mp.zone_size = d.zone_size;
  mp.min_angle_deg = d.min_angle_deg;
  const MeshReport mr = mesh_blocks(g.blocks, mp, m);
  if (m.blocks.size() != g.blocks.size())
    throw InputError(d.source_file + ": mesh_blocks returned " + std::to_string(m.blocks.size()) + " blocks for " +
                     std::to_string(g.blocks.size()) + " outlines");
  return mr;
}

// Name, width, gravity, zone materials and the joint material of each interface kind present.
void set_model_constants(const BridgeDescription& d, Model& m) {
  m.name = d.name;
  m.width = d.width;
  m.gravity_x = 0.0;
  m.gravity_y = -d.gravity;
  for (const auto& nm : d.materials) m.zone_materials.push_back(nm.material);
  for (int k = 0; k < 5; ++k) {
    if (!d.joints[k].present) continue;
    m.interface_joint[k] = static_cast<Index>(m.joint_materials.size());
    m.joint_materials.push_back(d.joints[k].joint);
  }
}

// Fixities: gridpoints of abutments and fill on the base or on the model's outer vertical sides.
// Returns the groups "base", "sides" and (with a platen) "platen_top".
std::vector<GridpointGroup> fix_supports(const BridgeDescription& d, const BridgeGeometry& g, Model& m) {
  const double size = std::max(g.model_right - g.model_left, 1.0);
  const double tol = 1e-7 * size;
  GridpointGroup base{"base", {}}, sides{"sides", {}}, platen_top{"platen_top", {}};
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    const BlockKind k = m.blocks.kind[m.gp.block[i]];
    const double x = m.gp.x0[i], y = m.gp.y0[i];
    const bool support = k == BlockKind::Abutment || k == BlockKind::Fill || k == BlockKind::Cell;
    if (support && std::abs(y - g.base_y) < tol) {
      m.gp.fix[i] = kFixXY;
      base.gp.push_back(static_cast<Index>(i));
    } else if (support && (std::abs(x - g.model_left) < tol || std::abs(x - g.model_right) < tol)) {
      m.gp.fix[i] = kFixXY;
      sides.gp.push_back(static_cast<Index>(i));
    }
    if (k == BlockKind::Platen && std::abs(y - g.platen_top) < tol) platen_top.gp.push_back(static_cast<Index>(i));
  }
  std::vector<GridpointGroup> groups{base, sides};
  if (d.platen.present) {
    if (platen_top.gp.empty()) throw InputError(d.source_file + ": key 'platen': no gridpoint on the platen top");
    groups.push_back(platen_top);
  }
  return groups;
}

// The gridpoint nearest to a history point: of a voussoir for the intrados and extrados, of the fill
// for the fill surface.
Index point_gridpoint(const BridgeDescription& d, const BridgeGeometry& g, const Model& m, const PointDescription& p) {
  const double x = p.x_fraction * d.arch.span;
  double y = 0;
  bool want_ring = true;
  switch (p.on) {
    case PointSurface::Intrados: y = polyline_y(g.intrados, x); break;
    case PointSurface::Extrados: y = polyline_y(g.extrados, x); break;
    case PointSurface::FillSurface: y = fill_surface_y(d, g, x); want_ring = false; break;
  }
  Index best = -1;
  double best_d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    const BlockKind k = m.blocks.kind[m.gp.block[i]];
    const bool ok = want_ring ? k == BlockKind::Voussoir : (k == BlockKind::Fill || k == BlockKind::Cell);
    if (!ok) continue;
    const double dist = std::hypot(m.gp.x0[i] - x, m.gp.y0[i] - y);
    if (dist < best_d) {  // strict: the lowest index wins ties (deterministic)
      best_d = dist;
      best = static_cast<Index>(i);
    }
  }
  if (best < 0) throw InputError(d.source_file + ": key 'histories.point': no gridpoint for point " + p.name);
  return best;
}

std::vector<HistorySpec> case_histories(const BridgeDescription& d, const BridgeGeometry& g, const Model& m) {
  std::vector<HistorySpec> h;
  h.push_back({"step", HistoryKind::Step, "", -1});
  h.push_back({"time", HistoryKind::Time, "", -1});
  h.push_back({"unbalanced_ratio", HistoryKind::UnbalancedRatio, "", -1});
  // The adaptive damping coefficient: a rise of the load with a rise of alpha is damping, not strength.
  h.push_back({"damping_alpha", HistoryKind::DampingAlpha, "", -1});
  if (d.platen_histories) {
    h.push_back({"platen_reaction", HistoryKind::GroupReactionY, "platen_top", -1});
    h.push_back({"platen_uy", HistoryKind::GroupDisplacementY, "platen_top", -1});
  }
  for (const auto& p : d.points) h.push_back({"uy_" + p.name, HistoryKind::GridpointUy, "", point_gridpoint(d, g, m, p)});
  return h;
}

// e_typ of the rounding rule: the median outline edge. It leaves the Voronoi cells out (unless there
// is nothing else): their size is a discretisation of the fill (what a cell-size sweep varies) and a
// numerical parameter must not vary with it. Taken from the cells, d shrank with them as fast as the
// joint overlaps sigma / kn (kn = Kn / v_i), so overlap / d was set by the stress alone, and small
// cells resolve the stress peaks under the platen: at 5 cm, 233 kPa sank corners 1.5 d deep
// (docs/validation.md, section 5).
double typical_edge(const BridgeGeometry& g) {
  std::vector<double> edges;
  bool has_structural = false;
  for (const auto& b : g.blocks) has_structural = has_structural || b.kind != BlockKind::Cell;
  for (const auto& b : g.blocks) {
    if (b.kind == BlockKind::Cell && has_structural) continue;
    for (std::size_t i = 0; i < b.outline.size(); ++i) {
      const auto& p = b.outline[i];
      const auto& q = b.outline[(i + 1) % b.outline.size()];
      edges.push_back(std::hypot(q[0] - p[0], q[1] - p[1]));
    }
  }
  std::nth_element(edges.begin(), edges.begin() + edges.size() / 2, edges.end());
  return edges[edges.size() / 2];
}

// The shortest edge between consecutive gridpoints of any block's ring.
double shortest_ring_edge(const Model& m) {
  double shortest = std::numeric_limits<double>::infinity();
  for (std::size_t b = 0; b < m.blocks.size(); ++b) {
    const Index r0 = m.blocks.ring_offset[b], r1 = m.blocks.ring_offset[b + 1];
    for (Index r = r0; r < r1; ++r) {
      const Index p = m.blocks.ring_gp[r], q = m.blocks.ring_gp[r + 1 < r1 ? r + 1 : r0];
      shortest = std::min(shortest, std::hypot(m.gp.x0[q] - m.gp.x0[p], m.gp.y0[q] - m.gp.y0[p]));
    }
  }
  return shortest;
}

double smallest_zone_area(const Model& m) {
  double smallest_zone = std::numeric_limits<double>::infinity();
  for (std::size_t z = 0; z < m.zones.size(); ++z) {
    const auto& t = m.zones.gp[z];
    const double area = 0.5 * ((m.gp.x0[t[1]] - m.gp.x0[t[0]]) * (m.gp.y0[t[2]] - m.gp.y0[t[0]]) -
                               (m.gp.x0[t[2]] - m.gp.x0[t[0]]) * (m.gp.y0[t[1]] - m.gp.y0[t[0]]));
    smallest_zone = std::min(smallest_zone, area);
  }
  return smallest_zone;
}

// The softest joint in the model: where overlaps are deepest for a given stress (infinite without
// joints). The cell joints of a Voronoi fill (kn = Kn / v_i, paper Table 3) are the softest by two
// orders of magnitude, and their overlap at a given stress grows with the cell size: 1 mm at 200 kPa
// for 10 cm cells, 7.5 mm for 75 cm.
double softest_kn(const Model& m) {
  double kn = std::numeric_limits<double>::infinity();
  for (const auto& j : m.joint_materials) kn = std::min(kn, j.kn);
  return kn;
}

// What the rounding length was chosen from.
struct RoundingBasis {
  double typical = 0, shortest = 0, softest_kn = 0, overlap = 0;
  bool rule = true;
};

// Rounding: the documented rule unless given. The overlap term counts only when [numerics]
// rounding_reference_stress is given (default 0): on the Prestwood cell-size sweep it cleaned the
// 30 cm case, half-cleaned the 20 cm one and put impulses into the 50 cm one (docs/validation.md
// section 5), so it is an option, not the default.
RoundingBasis set_rounding(const BridgeDescription& d, const BridgeGeometry& g, Model& m) {
  RoundingBasis r;
  r.typical = typical_edge(g);
  r.shortest = shortest_ring_edge(m);
  r.softest_kn = softest_kn(m);
  r.overlap = std::isfinite(r.softest_kn) ? d.rounding_reference_stress / r.softest_kn : 0.0;
  r.rule = d.rounding <= 0;
  m.rounding = r.rule ? default_rounding(r.typical, r.shortest, r.overlap) : d.rounding;
  if (!r.rule && m.rounding >= 0.5 * r.shortest)
    throw InputError(d.source_file + ": key 'numerics.rounding': " + std::to_string(m.rounding) +
                     " m is not below half the shortest block edge (" + std::to_string(r.shortest) + " m)");
  return r;
}

void fill_report(const Model& m, const BridgeGeometry& g, const MeshReport& mr, const RoundingBasis& r,
                 double smallest_zone, BuildReport& report) {
  report.blocks = m.blocks.size();
  report.gridpoints = m.gp.size();
  report.zones = m.zones.size();
  report.voronoi_cells = g.voronoi_cells;
  report.shortest_edge = r.shortest;
  report.smallest_zone_area = smallest_zone;
  report.typical_edge = r.typical;
  report.softest_kn = std::isfinite(r.softest_kn) ? r.softest_kn : 0.0;
  report.overlap_at_reference = r.overlap;
  report.rounding = m.rounding;
  report.rounding_from_rule = r.rule;
  report.min_angle_deg = mr.min_angle_deg;
  report.max_edge = mr.max_edge;
}

}  // namespace

CaseSpec build_case(const BridgeDescription& d, BuildReport* report) {
  const BridgeGeometry g = bridge_outlines(d);
  CaseSpec c;
  Model& m = c.model;
  const MeshReport mr = mesh_outlines(d, g, m);
  set_model_constants(d, m);
  c.groups = fix_supports(d, g, m);
  c.stages = d.stages;
  c.params = d.params;
  c.history_interval = d.history_interval;
  c.field_interval = d.field_interval;
  c.field_loads = d.field_loads;
  c.histories = case_histories(d, g, m);
  const RoundingBasis rounding = set_rounding(d, g, m);
  if (report) fill_report(m, g, mr, rounding, smallest_zone_area(m), *report);
  return c;
}

}  // namespace archdem::build
