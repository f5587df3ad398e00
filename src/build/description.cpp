#include "build/description.hpp"

#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "archdem/types.hpp"

namespace archdem::build {
namespace {

// Physical dimension of a quantity: decides which unit suffixes a string value may carry.
enum class Dim { Length, Force, Stress, Stiffness, Density, Angle, Velocity, Acceleration, Dimensionless };

const char* dim_si_unit(Dim d) {
  switch (d) {
    case Dim::Length: return "m";
    case Dim::Force: return "N";
    case Dim::Stress: return "Pa";
    case Dim::Stiffness: return "Pa/m";
    case Dim::Density: return "kg/m3";
    case Dim::Angle: return "deg";
    case Dim::Velocity: return "m/s";
    case Dim::Acceleration: return "m/s2";
    case Dim::Dimensionless: return "-";
  }
  return "?";
}

// Unit suffix -> factor to SI, per dimension.
const std::map<std::string, double>& units_of(Dim d) {
  static const std::map<Dim, std::map<std::string, double>> table = {
      {Dim::Length, {{"m", 1.0}, {"cm", 1e-2}, {"mm", 1e-3}}},
      {Dim::Force, {{"N", 1.0}, {"kN", 1e3}, {"MN", 1e6}}},
      {Dim::Stress, {{"Pa", 1.0}, {"kPa", 1e3}, {"MPa", 1e6}, {"GPa", 1e9}}},
      {Dim::Stiffness, {{"Pa/m", 1.0}, {"kPa/m", 1e3}, {"MPa/m", 1e6}, {"GPa/m", 1e9}, {"N/m3", 1.0}}},
      {Dim::Density, {{"kg/m3", 1.0}, {"kg/m^3", 1.0}}},
      {Dim::Angle, {{"deg", 1.0}}},
      {Dim::Velocity, {{"m/s", 1.0}, {"mm/s", 1e-3}}},
      {Dim::Acceleration, {{"m/s2", 1.0}, {"m/s^2", 1.0}}},
      {Dim::Dimensionless, {}},
  };
  return table.at(d);
}

std::string where(const std::string& file, const toml::source_region& r) {
  std::ostringstream s;
  s << file << ":" << r.begin.line << ":" << r.begin.column;
  return s.str();
}

// A TOML table being read: remembers which keys were consumed so unknown keys can be reported.
class Table {
 public:
  Table(const toml::table& t, std::string path, const std::string& file)
      : t_(&t), path_(std::move(path)), file_(&file) {}

  std::string key_path(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  const std::string& file() const { return *file_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail_at(const toml::source_region& r, const std::string& k, const std::string& msg) const {
    throw InputError(where(*file_, r) + ": key '" + key_path(k) + "': " + msg);
  }
  [[noreturn]] void fail(const std::string& k, const std::string& msg) const {
    const toml::node* n = t_->get(k);
    fail_at(n ? n->source() : t_->source(), k, msg);
  }
  [[noreturn]] void fail_missing(const std::string& k) const {
    std::string in = path_.empty() ? "the top level" : "table [" + path_ + "]";
    throw InputError(where(*file_, t_->source()) + ": key '" + key_path(k) + "': required key missing in " + in);
  }

  bool has(const std::string& k) const { return t_->contains(k); }
  const toml::node* node(const std::string& k) {
    used_.insert(k);
    return t_->get(k);
  }

  // A quantity: a number (SI) or a string "value unit" with a unit of the right dimension.
  std::optional<double> quantity_opt(const std::string& k, Dim d) {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    return quantity_of(*n, k, d);
  }
  // The same for one node (a value of key `k`, or an entry of its array): errors point at the node.
  double quantity_of(const toml::node& n, const std::string& k, Dim d) const {
    double v = 0;
    if (n.is_number()) {
      v = n.value<double>().value();
    } else if (n.is_string()) {
      const std::string s = n.as_string()->get();
      std::istringstream in(s);
      std::string unit;
      if (!(in >> v))
        fail_at(n.source(), k, "expected a number or \"value unit\" (" + std::string(dim_si_unit(d)) + "), got \"" + s + "\"");
      in >> unit;
      std::string rest;
      if (in >> rest) fail_at(n.source(), k, "unexpected text after the unit in \"" + s + "\"");
      if (unit.empty()) {
        // bare number in a string: accepted as SI
      } else {
        const auto& u = units_of(d);
        auto it = u.find(unit);
        if (it == u.end()) {
          std::string allowed;
          for (const auto& [name, f] : u) allowed += (allowed.empty() ? "" : ", ") + name;
          fail_at(n.source(), k, "wrong unit '" + unit + "' (expected " + (allowed.empty() ? "no unit" : allowed) + ")");
        }
        v *= it->second;
      }
    } else {
      fail_at(n.source(), k,
              std::string("wrong type: expected a number") + (d == Dim::Dimensionless ? "" : " or a \"value unit\" string"));
    }
    if (!std::isfinite(v)) fail_at(n.source(), k, "not a finite number");
    return v;
  }
  double quantity(const std::string& k, Dim d) {
    auto v = quantity_opt(k, d);
    if (!v) fail_missing(k);
    return *v;
  }
  double quantity(const std::string& k, Dim d, double dflt) { return quantity_opt(k, d).value_or(dflt); }

  double positive(const std::string& k, Dim d, std::optional<double> dflt = std::nullopt) {
    double v = dflt ? quantity(k, d, *dflt) : quantity(k, d);
    if (!(v > 0)) fail(k, "must be positive (got " + fmt(v) + ")");
    return v;
  }
  double non_negative(const std::string& k, Dim d, std::optional<double> dflt = std::nullopt) {
    double v = dflt ? quantity(k, d, *dflt) : quantity(k, d);
    if (v < 0) fail(k, "must not be negative (got " + fmt(v) + ")");
    return v;
  }
  double angle(const std::string& k, std::optional<double> dflt = std::nullopt) {
    double v = dflt ? quantity(k, Dim::Angle, *dflt) : quantity(k, Dim::Angle);
    if (v < 0 || v >= 90) fail(k, "angle must be in [0, 90) degrees (got " + fmt(v) + ")");
    return v;
  }

  std::optional<std::int64_t> integer_opt(const std::string& k) {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    if (!n->is_integer()) fail(k, "wrong type: expected an integer");
    return n->as_integer()->get();
  }
  std::int64_t integer(const std::string& k, std::optional<std::int64_t> dflt = std::nullopt) {
    auto v = integer_opt(k);
    if (v) return *v;
    if (!dflt) fail_missing(k);
    return *dflt;
  }
  std::optional<std::string> string_opt(const std::string& k) {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    if (!n->is_string()) fail(k, "wrong type: expected a string");
    return n->as_string()->get();
  }
  std::string string(const std::string& k, std::optional<std::string> dflt = std::nullopt) {
    auto v = string_opt(k);
    if (v) return *v;
    if (!dflt) fail_missing(k);
    return *dflt;
  }
  bool boolean(const std::string& k, bool dflt) {
    const toml::node* n = node(k);
    if (!n) return dflt;
    if (!n->is_boolean()) fail(k, "wrong type: expected true or false");
    return n->as_boolean()->get();
  }
  template <class E>
  E choice(const std::string& k, const std::vector<std::pair<std::string, E>>& options,
           std::optional<E> dflt = std::nullopt) {
    auto s = string_opt(k);
    if (!s) {
      if (!dflt) fail_missing(k);
      return *dflt;
    }
    std::string allowed;
    for (const auto& [name, e] : options) {
      if (name == *s) return e;
      allowed += (allowed.empty() ? "" : ", ") + ("\"" + name + "\"");
    }
    fail(k, "unknown value \"" + *s + "\" (expected one of " + allowed + ")");
  }
  std::optional<Table> table_opt(const std::string& k) {
    const toml::node* n = node(k);
    if (!n) return std::nullopt;
    if (!n->is_table()) fail(k, "wrong type: expected a table");
    return Table(*n->as_table(), key_path(k), *file_);
  }
  Table table(const std::string& k) {
    auto t = table_opt(k);
    if (!t) fail_missing(k);
    return *t;
  }
  // A list of [x, y] points in metres.
  std::vector<XY> points(const std::string& k) {
    const toml::node* n = node(k);
    std::vector<XY> out;
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) fail(k, "wrong type: expected an array of [x, y] points");
    for (const toml::node& p : *a) {
      const toml::array* xy = p.as_array();
      if (!xy || xy->size() != 2 || !(*xy)[0].is_number() || !(*xy)[1].is_number())
        fail_at(p.source(), k, "each point must be [x, y] with numbers in metres");
      out.push_back({(*xy)[0].value<double>().value(), (*xy)[1].value<double>().value()});
      if (!std::isfinite(out.back()[0]) || !std::isfinite(out.back()[1])) fail_at(p.source(), k, "not finite");
    }
    return out;
  }

  // Every key not consumed is an error (catches typos such as "thicknes").
  void check_unknown() const {
    for (auto&& [key, value] : *t_) {
      std::string k(key.str());
      if (!used_.count(k))
        throw InputError(where(*file_, key.source()) + ": key '" + key_path(k) + "': unknown key");
    }
  }
  const toml::table& raw() const { return *t_; }

  static std::string fmt(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  }

 private:
  const toml::table* t_;
  std::string path_;
  const std::string* file_;
  std::set<std::string> used_;
};

ZoneMaterial parse_zone_material(Table& t) {
  ZoneMaterial m;
  m.law = t.choice<ZoneLaw>("law", {{"elastic", ZoneLaw::Elastic}, {"mohr_coulomb", ZoneLaw::MohrCoulomb}});
  m.density = t.positive("density", Dim::Density);
  m.young = t.positive("young", Dim::Stress);
  m.poisson = t.quantity("poisson", Dim::Dimensionless);
  if (m.poisson <= -1.0 || m.poisson >= 0.5) t.fail("poisson", "must be in (-1, 0.5) (got " + Table::fmt(m.poisson) + ")");
  if (m.law == ZoneLaw::MohrCoulomb) {
    m.friction_deg = t.angle("friction");
    m.cohesion = t.non_negative("cohesion", Dim::Stress);
    m.tension = t.non_negative("tension", Dim::Stress, 0.0);
    m.dilation_deg = t.angle("dilation", 0.0);
    if (m.dilation_deg > m.friction_deg) t.fail("dilation", "must not exceed the friction angle");
  }
  t.check_unknown();
  return m;
}

JointDescription parse_joint(Table& t, bool allow_scaled) {
  JointDescription j;
  j.present = true;
  const bool has_plain = t.has("kn") || t.has("ks");
  const bool has_scaled = t.has("kn_times_cell_size") || t.has("ks_times_cell_size");
  if (has_scaled && !allow_scaled)
    t.fail(t.has("kn_times_cell_size") ? "kn_times_cell_size" : "ks_times_cell_size",
           "stiffness per cell size is only for backfill_backfill joints of a Voronoi backfill");
  if (has_plain && has_scaled) t.fail(t.has("kn") ? "kn" : "ks", "give either kn/ks or kn_times_cell_size/ks_times_cell_size, not both");
  if (has_scaled) {
    j.scaled_by_cell_size = true;
    j.kn_times_size = t.positive("kn_times_cell_size", Dim::Stress);
    j.ks_times_size = t.positive("ks_times_cell_size", Dim::Stress);
  } else {
    j.joint.kn = t.positive("kn", Dim::Stiffness);
    j.joint.ks = t.positive("ks", Dim::Stiffness);
  }
  j.joint.friction_deg = t.angle("friction");
  j.joint.cohesion = t.non_negative("cohesion", Dim::Stress);
  j.joint.tension = t.non_negative("tension", Dim::Stress);
  j.joint.dilation_deg = t.angle("dilation", 0.0);
  // Residual strengths (paper 2.2, Fig 3c): friction kept, cohesion and tension lost.
  j.joint.friction_res_deg = t.angle("friction_residual", j.joint.friction_deg);
  j.joint.cohesion_res = t.non_negative("cohesion_residual", Dim::Stress, 0.0);
  j.joint.tension_res = t.non_negative("tension_residual", Dim::Stress, 0.0);
  t.check_unknown();
  return j;
}

// Intrados circle of a segmental arch: radius and half opening angle (the circle through the springings
// and the crown: r = (s^2/4 + h^2) / 2h).
void arch_circle(double span, double rise, double& radius, double& half_angle) {
  radius = (span * span / 4.0 + rise * rise) / (2.0 * rise);
  half_angle = std::asin(std::min(1.0, span / 2.0 / radius));
}

}  // namespace

const char* interface_kind_key(InterfaceKind k) {
  switch (k) {
    case InterfaceKind::Mortar: return "mortar";
    case InterfaceKind::RingBackfill: return "ring_backfill";
    case InterfaceKind::BackfillBackfill: return "backfill_backfill";
    case InterfaceKind::PlatenBackfill: return "platen_backfill";
    case InterfaceKind::Generic: return "generic";
  }
  return "?";
}

Index BridgeDescription::material_index(const std::string& n) const {
  for (std::size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == n) return static_cast<Index>(i);
  return -1;
}

namespace {

toml::table parse_toml(const std::string& text, const std::string& source_name) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw InputError(where(source_name, e.source()) + ": TOML syntax error: " + std::string(e.description()));
  }
}

// The value of key `k`: the name of a material defined in [materials].
std::string material_ref(Table& t, const std::string& k, const BridgeDescription& d) {
  std::string n = t.string(k);
  if (d.material_index(n) < 0) t.fail(k, "no material named \"" + n + "\" in [materials]");
  return n;
}

void parse_meta(Table& top, BridgeDescription& d) {
  d.name = top.string("name");
  d.width = top.positive("width", Dim::Length, 1.0);
  d.gravity = top.non_negative("gravity", Dim::Acceleration, 9.81);
}

// Parsed first, so that the other tables can refer to materials by name.
std::vector<NamedZoneMaterial> parse_materials(Table& top) {
  std::vector<NamedZoneMaterial> materials;
  Table mats = top.table("materials");
  for (auto&& [key, value] : mats.raw()) {
    std::string name(key.str());
    Table mt = mats.table(name);
    materials.push_back({name, parse_zone_material(mt)});
  }
  mats.check_unknown();
  if (materials.empty()) mats.fail_missing("<name>");
  return materials;
}

// Shape "points": corner lists, normalised so that the left intrados springing is the origin.
void parse_arch_points(Table& arch, ArchDescription& a) {
  a.intrados = arch.points("intrados");
  a.extrados = arch.points("extrados");
  if (!arch.has("intrados")) arch.fail_missing("intrados");
  if (!arch.has("extrados")) arch.fail_missing("extrados");
  if (a.intrados.size() < 2) arch.fail("intrados", "needs at least two points");
  if (a.intrados.size() != a.extrados.size())
    arch.fail("extrados", "must have as many points as intrados (" + std::to_string(a.intrados.size()) + ")");
  a.courses = static_cast<int>(a.intrados.size()) - 1;
  a.span = a.intrados.back()[0] - a.intrados.front()[0];
  if (!(a.span > 0)) arch.fail("intrados", "must run from the left springing to the right springing (x increasing)");
  if (std::abs(a.intrados.front()[1] - a.intrados.back()[1]) > 1e-9 * a.span)
    arch.fail("intrados", "the two springings must be at the same level");
  double top_y = a.intrados.front()[1];
  for (auto& p : a.intrados) top_y = std::max(top_y, p[1]);
  a.rise = top_y - a.intrados.front()[1];
  const XY o = a.intrados.front();
  for (auto* list : {&a.intrados, &a.extrados})
    for (auto& p : *list) p = {p[0] - o[0], p[1] - o[1]};
  a.thickness = 0;
  for (std::size_t i = 0; i < a.intrados.size(); ++i)
    a.thickness = std::max(a.thickness, std::hypot(a.extrados[i][0] - a.intrados[i][0], a.extrados[i][1] - a.intrados[i][1]));
  if (!(a.thickness > 0)) arch.fail("extrados", "must differ from the intrados");
}

// Shapes "segmental" and "semicircular": span, rise, thickness and number of voussoirs.
void parse_arch_circular(Table& arch, ArchDescription& a) {
  a.span = arch.positive("span", Dim::Length);
  if (a.shape == ArchShape::Semicircular) {
    if (arch.has("rise")) {
      double r = arch.positive("rise", Dim::Length);
      if (std::abs(r - a.span / 2) > 1e-9 * a.span) arch.fail("rise", "a semicircular arch has rise = span/2; omit the key");
    }
    a.rise = a.span / 2;
  } else {
    a.rise = arch.positive("rise", Dim::Length);
    if (a.rise > a.span / 2)
      arch.fail("rise", "impossible geometry: rise " + Table::fmt(a.rise) + " m > span/2 = " + Table::fmt(a.span / 2) +
                            " m for a segmental arch (use shape = \"semicircular\")");
  }
  a.thickness = arch.positive("thickness", Dim::Length);
  std::int64_t c = arch.integer("courses");
  if (c < 1 || c > 100000) arch.fail("courses", "must be between 1 and 100000 (got " + std::to_string(c) + ")");
  a.courses = static_cast<int>(c);
}

void parse_arch(Table& top, BridgeDescription& d) {
  Table arch = top.table("arch");
  ArchDescription& a = d.arch;
  a.shape = arch.choice<ArchShape>("shape", {{"segmental", ArchShape::Segmental},
                                             {"semicircular", ArchShape::Semicircular},
                                             {"points", ArchShape::Points}});
  a.material = material_ref(arch, "material", d);
  if (a.shape == ArchShape::Points)
    parse_arch_points(arch, a);
  else
    parse_arch_circular(arch, a);
  arch.check_unknown();
}

// Horizontal offset of the extrados springing behind the intrados springing (radial skewback).
double springing_offset(const ArchDescription& a) {
  if (a.shape == ArchShape::Points) return std::max(0.0, -a.extrados.front()[0]);
  double radius = 0, half = 0;
  arch_circle(a.span, a.rise, radius, half);
  return a.thickness * std::sin(half);
}

void parse_abutments(Table& top, BridgeDescription& d, double springing_offset) {
  Table ab = top.table("abutments");
  d.abutments.depth = ab.positive("depth", Dim::Length);
  d.abutments.material = material_ref(ab, "material", d);
  d.abutments.back_width = ab.quantity("back_width", Dim::Length, -1.0);
  if (ab.has("back_width") && d.abutments.back_width <= springing_offset)
    ab.fail("back_width", "must be larger than the horizontal offset of the extrados springing (" +
                              Table::fmt(springing_offset) + " m) so that the skewback fits");
  ab.check_unknown();
}

// The model's horizontal ends: the fill's ends, or without fill the abutments' back faces.
struct ModelEnds {
  double left = 0, right = 0;
};

ModelEnds fill_ends(const ArchDescription& a, const BackfillDescription& b) { return {-b.extent, a.span + b.extent}; }

void parse_ground_line(Table& bf, BackfillDescription& b, const ModelEnds& ends) {
  b.ground_line = bf.points("ground_line");
  if (b.ground_line.empty()) return;
  const auto& g = b.ground_line;
  if (g.size() < 2) bf.fail("ground_line", "needs at least two points");
  for (std::size_t i = 1; i < g.size(); ++i)
    if (!(g[i][0] > g[i - 1][0])) bf.fail("ground_line", "x must increase from point to point");
  if (std::abs(g.front()[0] - ends.left) > 1e-9 || std::abs(g.back()[0] - ends.right) > 1e-9)
    bf.fail("ground_line", "must run from x = " + Table::fmt(ends.left) + " to x = " + Table::fmt(ends.right) +
                               " m (the model ends: -extent and span + extent)");
}

VoronoiDescription parse_voronoi(Table& bf) {
  VoronoiDescription v;
  Table vt = bf.table("voronoi");
  v.cell_size = vt.positive("cell_size", Dim::Length);
  std::int64_t seed = vt.integer("seed", 1);
  if (seed < 0) vt.fail("seed", "must not be negative");
  v.seed = static_cast<std::uint64_t>(seed);
  std::int64_t lloyd = vt.integer("lloyd_iterations", 0);
  if (lloyd < 0 || lloyd > 1000) vt.fail("lloyd_iterations", "must be in [0, 1000]");
  v.lloyd_iterations = static_cast<int>(lloyd);
  v.min_edge_fraction = vt.positive("min_edge_fraction", Dim::Dimensionless, 0.2);
  if (v.min_edge_fraction >= 0.5) vt.fail("min_edge_fraction", "must be below 0.5");
  vt.check_unknown();
  return v;
}

// A fill of model "block" or "voronoi": material, geometry, ground line and cells.
void parse_fill(Table& bf, BridgeDescription& d, double springing_offset) {
  BackfillDescription& b = d.backfill;
  b.material = material_ref(bf, "material", d);
  b.depth_at_crown = bf.positive("depth_at_crown", Dim::Length);
  b.extent = bf.positive("extent", Dim::Length);
  if (b.extent <= springing_offset)
    bf.fail("extent", "impossible geometry: the fill must reach beyond the extrados springing (" +
                          Table::fmt(springing_offset) + " m behind the intrados springing)");
  if (d.abutments.back_width > b.extent)
    bf.fail("extent", "the abutment back_width (" + Table::fmt(d.abutments.back_width) + " m) exceeds the fill extent");
  parse_ground_line(bf, b, fill_ends(d.arch, b));
  if (b.model == BackfillModel::Voronoi) b.voronoi = parse_voronoi(bf);
}

void parse_backfill(Table& top, BridgeDescription& d, double springing_offset) {
  auto bf = top.table_opt("backfill");
  if (!bf) return;
  d.backfill.model = bf->choice<BackfillModel>("model", {{"none", BackfillModel::None},
                                                         {"block", BackfillModel::Block},
                                                         {"voronoi", BackfillModel::Voronoi}});
  if (d.backfill.model != BackfillModel::None) parse_fill(*bf, d, springing_offset);
  bf->check_unknown();
}

// Default abutment: to the model end under a fill; without fill, one ring thickness behind the
// skewback. Returns the model's ends.
ModelEnds settle_model_ends(BridgeDescription& d, double springing_offset) {
  const bool has_fill = d.backfill.model != BackfillModel::None;
  if (d.abutments.back_width < 0) d.abutments.back_width = has_fill ? d.backfill.extent : springing_offset + d.arch.thickness;
  if (has_fill) return fill_ends(d.arch, d.backfill);
  return {-d.abutments.back_width, d.arch.span + d.abutments.back_width};
}

// Height of the polyline `g` at x (its last height beyond its end).
double ground_y_at(const std::vector<XY>& g, double x) {
  for (std::size_t i = 1; i < g.size(); ++i)
    if (x <= g[i][0]) return g[i - 1][1] + (g[i][1] - g[i - 1][1]) * (x - g[i - 1][0]) / (g[i][0] - g[i - 1][0]);
  return g.back()[1];
}

// The platen rests flat on the fill: the ground line must be level under it.
bool level_between(const std::vector<XY>& g, double x0, double x1) {
  const double y0 = ground_y_at(g, x0), y1 = ground_y_at(g, x1);
  bool level = std::abs(y0 - y1) < 1e-9;
  for (const auto& q : g)
    if (q[0] > x0 && q[0] < x1 && std::abs(q[1] - y0) > 1e-9) level = false;
  return level;
}

void parse_platen(Table& top, BridgeDescription& d, const ModelEnds& ends) {
  auto pt = top.table_opt("platen");
  if (!pt) return;
  PlatenDescription& p = d.platen;
  p.present = true;
  p.width = pt->positive("width", Dim::Length);
  p.thickness = pt->positive("thickness", Dim::Length);
  p.position = pt->quantity("position", Dim::Dimensionless);
  p.material = material_ref(*pt, "material", d);
  if (d.backfill.model == BackfillModel::None)
    pt->fail("position", "a platen needs a backfill to sit on (backfill.model is \"none\")");
  const double xc = p.position * d.arch.span;
  if (xc - p.width / 2 <= ends.left || xc + p.width / 2 >= ends.right)
    pt->fail("position", "impossible geometry: the platen (x from " + Table::fmt(xc - p.width / 2) + " to " +
                             Table::fmt(xc + p.width / 2) + " m) is outside the fill surface (x from " +
                             Table::fmt(ends.left) + " to " + Table::fmt(ends.right) + " m)");
  const auto& g = d.backfill.ground_line;
  if (!g.empty() && !level_between(g, xc - p.width / 2, xc + p.width / 2))
    pt->fail("position", "the ground line must be level under the platen");
  pt->check_unknown();
}

// Each interface kind that the model forms needs its joint table.
void require_joints(const Table& jt, const BridgeDescription& d) {
  auto require = [&](InterfaceKind kind, const char* why) {
    if (!d.joints[static_cast<int>(kind)].present)
      throw InputError(where(jt.file(), jt.raw().source()) + ": key 'joints." + interface_kind_key(kind) +
                       "': required key missing (" + why + ")");
  };
  require(InterfaceKind::Mortar, "the arch ring has mortar joints");
  if (d.backfill.model != BackfillModel::None) require(InterfaceKind::RingBackfill, "the fill touches the ring");
  if (d.backfill.model == BackfillModel::Voronoi) require(InterfaceKind::BackfillBackfill, "a Voronoi backfill has cell-cell joints");
  if (d.platen.present) require(InterfaceKind::PlatenBackfill, "the platen sits on the fill");
}

void parse_joints(Table& top, BridgeDescription& d) {
  Table jt = top.table("joints");
  for (int k = 0; k < 5; ++k) {
    const auto kind = static_cast<InterfaceKind>(k);
    if (auto t = jt.table_opt(interface_kind_key(kind)))
      d.joints[k] = parse_joint(*t, kind == InterfaceKind::BackfillBackfill && d.backfill.model == BackfillModel::Voronoi);
  }
  jt.check_unknown();
  require_joints(jt, d);
  auto& bb = d.joints[static_cast<int>(InterfaceKind::BackfillBackfill)];
  if (bb.scaled_by_cell_size) {
    bb.joint.kn = bb.kn_times_size / d.backfill.voronoi.cell_size;
    bb.joint.ks = bb.ks_times_size / d.backfill.voronoi.cell_size;
  }
}

void parse_mesh(Table& top, BridgeDescription& d) {
  Table mt = top.table("mesh");
  d.zone_size = mt.positive("zone_size", Dim::Length);
  d.min_angle_deg = mt.quantity("min_angle", Dim::Angle, 20.0);
  if (d.min_angle_deg <= 0 || d.min_angle_deg > 30)
    mt.fail("min_angle", "must be in (0, 30] degrees (the mesher does not terminate for larger bounds)");
  mt.check_unknown();
}

// The keys of a loading stage: the loaded group, its velocity and the stops.
void parse_loading_stage(Table& st, StageSpec& s, bool has_platen) {
  s.load_group = st.string("group");
  if (s.load_group != "platen_top") st.fail("group", "the builder defines group \"platen_top\" only for loading");
  if (!has_platen) st.fail("group", "group \"platen_top\" needs a [platen]");
  s.velocity_x = st.quantity("velocity_x", Dim::Velocity, 0.0);
  s.velocity_y = st.quantity("velocity_y", Dim::Velocity);
  if (s.velocity_x == 0 && s.velocity_y == 0) st.fail("velocity_y", "a loading stage needs a non-zero velocity");
  s.max_displacement = st.non_negative("max_displacement", Dim::Length, 0.0);
  s.load_drop = st.quantity("load_drop", Dim::Dimensionless, 0.0);
  if (s.load_drop < 0 || s.load_drop >= 1) st.fail("load_drop", "must be in [0, 1) (a fraction of the peak load)");
  if (s.max_displacement == 0 && s.load_drop == 0 && !st.has("max_steps"))
    st.fail("max_displacement", "a loading stage needs a stop: max_displacement, load_drop or max_steps");
  s.reset_displacements = st.boolean("reset_displacements", true);
}

StageSpec parse_stage(Table& st, bool has_platen) {
  StageSpec s;
  s.name = st.string("name");
  s.kind = st.choice<StageKind>("kind", {{"equilibrium", StageKind::Equilibrium}, {"loading", StageKind::Loading}});
  std::int64_t steps = st.integer("max_steps", s.max_steps);
  if (steps <= 0) st.fail("max_steps", "must be positive");
  s.max_steps = steps;
  if (s.kind == StageKind::Equilibrium)
    s.ratio_tolerance = st.positive("ratio_tolerance", Dim::Dimensionless, s.ratio_tolerance);
  else
    parse_loading_stage(st, s, has_platen);
  st.check_unknown();
  return s;
}

void parse_stages(Table& top, BridgeDescription& d) {
  const toml::node* sn = top.node("stages");
  if (!sn) top.fail_missing("stages");
  const toml::array* arr = sn->as_array();
  if (!arr || !arr->is_array_of_tables()) top.fail("stages", "wrong type: expected [[stages]] tables");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    Table st(*(*arr)[i].as_table(), "stages[" + std::to_string(i) + "]", top.file());
    d.stages.push_back(parse_stage(st, d.platen.present));
  }
  if (d.stages.empty()) top.fail("stages", "at least one stage is needed");
}

// Loads at which to write fields: full width (as the platen load histories), increasing so that
// each is a distinct moment of the loading.
void parse_field_loads(Table& ht, BridgeDescription& d) {
  const toml::node* fl = ht.node("field_loads");
  if (!fl) return;
  const toml::array* arr = fl->as_array();
  if (!arr) ht.fail("field_loads", "wrong type: expected an array of loads such as [\"100 kN\", \"200 kN\"]");
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node& item = (*arr)[i];
    const std::string key = "field_loads[" + std::to_string(i) + "]";
    const double v = ht.quantity_of(item, key, Dim::Force);
    if (!(v > 0)) ht.fail_at(item.source(), key, "must be positive (got " + Table::fmt(v) + " N)");
    if (!d.field_loads.empty() && !(v > d.field_loads.back()))
      ht.fail_at(item.source(), key, "loads must be strictly increasing (" + Table::fmt(v) + " N after " +
                                         Table::fmt(d.field_loads.back()) + " N)");
    d.field_loads.push_back(v);
  }
  if (!d.field_loads.empty() && !d.platen.present) ht.fail("field_loads", "field loads are platen loads: they need a [platen]");
}

PointDescription parse_point(Table& p, std::set<std::string>& names, bool has_fill) {
  PointDescription pd;
  pd.name = p.string("name");
  if (!names.insert(pd.name).second) p.fail("name", "duplicate point name \"" + pd.name + "\"");
  pd.x_fraction = p.quantity("x_fraction", Dim::Dimensionless);
  if (pd.x_fraction < 0 || pd.x_fraction > 1) p.fail("x_fraction", "must be in [0, 1] (a fraction of the span)");
  pd.on = p.choice<PointSurface>("on", {{"intrados", PointSurface::Intrados},
                                        {"extrados", PointSurface::Extrados},
                                        {"fill_surface", PointSurface::FillSurface}},
                                 PointSurface::Intrados);
  if (pd.on == PointSurface::FillSurface && !has_fill) p.fail("on", "no fill surface without a backfill");
  p.check_unknown();
  return pd;
}

void parse_points(Table& ht, BridgeDescription& d) {
  const toml::node* pn = ht.node("point");
  if (!pn) return;
  const toml::array* arr = pn->as_array();
  if (!arr || !arr->is_array_of_tables()) ht.fail("point", "wrong type: expected [[histories.point]] tables");
  std::set<std::string> names;
  for (std::size_t i = 0; i < arr->size(); ++i) {
    Table p(*(*arr)[i].as_table(), "histories.point[" + std::to_string(i) + "]", ht.file());
    d.points.push_back(parse_point(p, names, d.backfill.model != BackfillModel::None));
  }
}

void parse_histories(Table& top, BridgeDescription& d) {
  auto ht = top.table_opt("histories");
  if (!ht) {
    d.platen_histories = d.platen.present;
    return;
  }
  std::int64_t iv = ht->integer("interval", 100);
  if (iv <= 0) ht->fail("interval", "must be positive");
  d.history_interval = iv;
  std::int64_t fv = ht->integer("field_interval", 0);
  if (fv < 0) ht->fail("field_interval", "must not be negative");
  d.field_interval = fv;
  parse_field_loads(*ht, d);
  d.platen_histories = ht->boolean("platen", d.platen.present);
  if (d.platen_histories && !d.platen.present) ht->fail("platen", "platen histories need a [platen]");
  parse_points(*ht, d);
  ht->check_unknown();
}

// Defaults from SolverParams.
void parse_numerics(Table& top, BridgeDescription& d) {
  auto nt = top.table_opt("numerics");
  if (!nt) return;
  SolverParams& p = d.params;
  p.timestep_factor = nt->positive("timestep_factor", Dim::Dimensionless, p.timestep_factor);
  if (p.timestep_factor > 1) nt->fail("timestep_factor", "must be in (0, 1]");
  p.damping = nt->choice<DampingKind>("damping", {{"adaptive", DampingKind::Adaptive},
                                                  {"local", DampingKind::Local},
                                                  {"none", DampingKind::None}},
                                      p.damping);
  p.local_damping = nt->non_negative("local_damping", Dim::Dimensionless, p.local_damping);
  if (p.local_damping >= 1) nt->fail("local_damping", "must be in [0, 1)");
  p.remap_fraction = nt->positive("remap_fraction", Dim::Dimensionless, p.remap_fraction);
  if (p.remap_fraction >= 1) nt->fail("remap_fraction", "must be in (0, 1)");
  p.density_scaling = nt->non_negative("density_scaling", Dim::Dimensionless, p.density_scaling);
  p.zone_formulation = nt->choice<ZoneFormulation>("zone_formulation",
                                                   {{"nodal_mixed", ZoneFormulation::NodalMixed},
                                                    {"constant_strain", ZoneFormulation::ConstantStrain}},
                                                   p.zone_formulation);
  std::int64_t ri = nt->integer("ratio_interval", p.ratio_interval);
  if (ri <= 0) nt->fail("ratio_interval", "must be positive");
  p.ratio_interval = ri;
  d.rounding = nt->non_negative("rounding", Dim::Length, 0.0);
  d.rounding_reference_stress = nt->non_negative("rounding_reference_stress", Dim::Stress, d.rounding_reference_stress);
  nt->check_unknown();
}

}  // namespace

// The tables are read in this order, which decides which error is reported first.
BridgeDescription parse_description(const std::string& text, const std::string& source_name) {
  const toml::table root = parse_toml(text, source_name);
  BridgeDescription d;
  d.source_file = source_name;
  Table top(root, "", source_name);
  parse_meta(top, d);
  d.materials = parse_materials(top);
  parse_arch(top, d);
  const double offset = springing_offset(d.arch);
  parse_abutments(top, d, offset);
  parse_backfill(top, d, offset);
  const ModelEnds ends = settle_model_ends(d, offset);
  parse_platen(top, d, ends);
  parse_joints(top, d);
  parse_mesh(top, d);
  parse_stages(top, d);
  parse_histories(top, d);
  parse_numerics(top, d);
  top.check_unknown();
  return d;
}

BridgeDescription parse_description_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the description file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_description(ss.str(), path);
}

}  // namespace archdem::build
