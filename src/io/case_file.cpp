// The case file: HDF5 C API, serial file access (every rank reads the whole case).
// Layout and meaning of every dataset: docs/case-format.md.
#include "archdem/case_file.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <type_traits>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "archdem/types.hpp"

namespace archdem {
namespace {

// RAII for HDF5 identifiers.
struct H5Id {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  H5Id() = default;
  H5Id(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  H5Id(const H5Id&) = delete;
  H5Id& operator=(const H5Id&) = delete;
  H5Id(H5Id&& o) noexcept : id(o.id), close(o.close) { o.id = -1; }
  H5Id& operator=(H5Id&& o) noexcept {
    if (this != &o) {
      if (id >= 0 && close) close(id);
      id = o.id;
      close = o.close;
      o.id = -1;
    }
    return *this;
  }
  ~H5Id() {
    if (id >= 0 && close) close(id);
  }
  operator hid_t() const { return id; }
};

// HDF5 prints its own error stack by default; we report our own messages instead.
struct QuietHdf5 {
  H5E_auto2_t func = nullptr;
  void* data = nullptr;
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func, data); }
};

template <class T> hid_t h5type();
template <> hid_t h5type<double>() { return H5T_NATIVE_DOUBLE; }
template <> hid_t h5type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <> hid_t h5type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <> hid_t h5type<std::uint8_t>() { return H5T_NATIVE_UINT8; }

// ------------------------------------------------------------------ writing
class Writer {
 public:
  explicit Writer(const std::string& path) : path_(path) {
    // Format 1.8 structures or later: superblock v2 and v2 object headers carry checksums, so a
    // damaged case file is refused by HDF5's checksum test instead of being parsed (libhdf5 1.10
    // can crash on damaged unchecksummed metadata: docs/robustness.md, fuzzing results).
    H5Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_V18, H5F_LIBVER_LATEST);
    file_ = H5Id(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose);
    if (file_ < 0) throw InputError(path + ": cannot create the case file");
  }
  hid_t file() const { return file_; }

  H5Id group(hid_t parent, const std::string& name) {
    H5Id g(H5Gcreate2(parent, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (g < 0) fail(name, "cannot create group");
    return g;
  }

  template <class T>
  void dataset(hid_t parent, const std::string& name, const std::vector<T>& v, hsize_t cols = 1) {
    const hsize_t dims[2] = {cols ? v.size() / cols : 0, cols};
    H5Id space(H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr), H5Sclose);
    H5Id ds(H5Dcreate2(parent, name.c_str(), h5type<T>(), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
    if (ds < 0) fail(name, "cannot create dataset");
    if (!v.empty() && H5Dwrite(ds, h5type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) fail(name, "cannot write");
  }

  template <class T>
  void attr(hid_t obj, const std::string& name, T value) {
    H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
    H5Id a(H5Acreate2(obj, name.c_str(), h5type<T>(), space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    if (a < 0 || H5Awrite(a, h5type<T>(), &value) < 0) fail(name, "cannot write attribute");
  }
  void attr(hid_t obj, const std::string& name, const std::string& value) {
    H5Id type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type, std::max<std::size_t>(value.size(), 1));
    H5Tset_strpad(type, H5T_STR_NULLPAD);
    H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
    H5Id a(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    std::string buf = value.empty() ? std::string(1, '\0') : value;
    if (a < 0 || H5Awrite(a, type, buf.data()) < 0) fail(name, "cannot write attribute");
  }

  [[noreturn]] void fail(const std::string& name, const std::string& what) const {
    throw InputError(path_ + ": " + name + ": " + what);
  }

 private:
  std::string path_;
  H5Id file_;
};

std::string numbered(std::size_t i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04zu", i);
  return buf;
}

// The datasets of a group that map one to one onto model arrays: f(name, vector) in file order, for
// both the writer and the reader (the keys and specially treated datasets are handled by each).
template <class G, class F>
void gridpoint_datasets(G& gp, F&& f) {
  f("x0", gp.x0); f("y0", gp.y0); f("fix", gp.fix); f("vx_fix", gp.vx_fix); f("vy_fix", gp.vy_fix);
  f("fx_load", gp.fx_load); f("fy_load", gp.fy_load); f("block", gp.block);
}
template <class Z, class F>
void zone_stress_datasets(Z& z, F&& f) {  // optional in the reader: zero when absent
  f("sxx", z.sxx); f("syy", z.syy); f("sxy", z.sxy); f("szz", z.szz);
}
// f(name, vector, rows): rows expected in the reader, -1 for any.
template <class B, class F>
void block_datasets(B& b, long nb, F&& f) {
  f("material", b.material, nb); f("ring_offset", b.ring_offset, nb + 1); f("ring_gp", b.ring_gp, -1L);
  f("zone_offset", b.zone_offset, nb + 1); f("zone_list", b.zone_list, -1L);
}
// Material properties, one dataset per property (the laws are written separately, as bytes).
constexpr std::pair<const char*, double ZoneMaterial::*> kZoneMaterialColumns[] = {
    {"density", &ZoneMaterial::density},   {"young", &ZoneMaterial::young},
    {"poisson", &ZoneMaterial::poisson},   {"friction", &ZoneMaterial::friction_deg},
    {"cohesion", &ZoneMaterial::cohesion}, {"tension", &ZoneMaterial::tension},
    {"dilation", &ZoneMaterial::dilation_deg}};
constexpr std::pair<const char*, double JointMaterial::*> kJointMaterialColumns[] = {
    {"kn", &JointMaterial::kn},
    {"ks", &JointMaterial::ks},
    {"friction", &JointMaterial::friction_deg},
    {"cohesion", &JointMaterial::cohesion},
    {"tension", &JointMaterial::tension},
    {"dilation", &JointMaterial::dilation_deg},
    {"friction_residual", &JointMaterial::friction_res_deg},
    {"cohesion_residual", &JointMaterial::cohesion_res},
    {"tension_residual", &JointMaterial::tension_res}};

template <class M>
std::vector<double> column(const std::vector<M>& rows, double M::*member) {
  std::vector<double> v;
  v.reserve(rows.size());
  for (const M& r : rows) v.push_back(r.*member);
  return v;
}

// The signed area of zone t from the reference coordinates (positive counter-clockwise).
double reference_area(const Gridpoints& g, const std::array<Index, 3>& t) {
  return 0.5 * ((g.x0[t[1]] - g.x0[t[0]]) * (g.y0[t[2]] - g.y0[t[0]]) -
                (g.x0[t[2]] - g.x0[t[0]]) * (g.y0[t[1]] - g.y0[t[0]]));
}

void write_root(const CaseSpec& c, Writer& w) {
  const Model& m = c.model;
  const hid_t f = w.file();
  w.attr<std::int32_t>(f, "format_version", kCaseFormatVersion);
  w.attr(f, "name", m.name);
  w.attr(f, "width", m.width);
  w.attr(f, "rounding", m.rounding);
  w.attr(f, "gravity_x", m.gravity_x);
  w.attr(f, "gravity_y", m.gravity_y);
  w.attr<std::int64_t>(f, "history_interval", c.history_interval);
  w.attr<std::int64_t>(f, "field_interval", c.field_interval);
  // Optional (absent = none), so cases written before it existed read unchanged: no version bump.
  if (!c.field_loads.empty()) w.dataset(f, "field_loads", c.field_loads);
}

void write_gridpoints(const Gridpoints& gps, Writer& w) {
  auto g = w.group(w.file(), "gridpoints");
  w.dataset(g, "gid", gps.gid);
  gridpoint_datasets(gps, [&](const char* name, const auto& v) { w.dataset(g, name, v); });
}

void write_zones(const Zones& zones, Writer& w) {
  auto g = w.group(w.file(), "zones");
  std::vector<Index> gp;
  gp.reserve(3 * zones.size());
  for (const auto& t : zones.gp) gp.insert(gp.end(), t.begin(), t.end());
  w.dataset(g, "gid", zones.gid);
  w.dataset(g, "gp", gp, 3);
  w.dataset(g, "material", zones.material);
  w.dataset(g, "block", zones.block);
  w.dataset(g, "area0", zones.area0);
  zone_stress_datasets(zones, [&](const char* name, const auto& v) { w.dataset(g, name, v); });
}

void write_blocks(const Blocks& blocks, Writer& w) {
  auto g = w.group(w.file(), "blocks");
  std::vector<std::uint8_t> kind;
  for (auto k : blocks.kind) kind.push_back(static_cast<std::uint8_t>(k));
  w.dataset(g, "gid", blocks.gid);
  w.dataset(g, "kind", kind);
  block_datasets(blocks, 0, [&](const char* name, const auto& v, long) { w.dataset(g, name, v); });
}

void write_materials(const Model& m, Writer& w) {
  auto g = w.group(w.file(), "materials");
  auto z = w.group(g, "zone");
  std::vector<std::uint8_t> law;
  for (const auto& zm : m.zone_materials) law.push_back(static_cast<std::uint8_t>(zm.law));
  w.dataset(z, "law", law);
  for (auto [name, member] : kZoneMaterialColumns) w.dataset(z, name, column(m.zone_materials, member));
  auto j = w.group(g, "joint");
  for (auto [name, member] : kJointMaterialColumns) w.dataset(j, name, column(m.joint_materials, member));
}

void write_interfaces(const Model& m, Writer& w) {
  auto g = w.group(w.file(), "interfaces");
  w.dataset(g, "interface_joint", std::vector<Index>(m.interface_joint.begin(), m.interface_joint.end()));
}

void write_groups(const std::vector<GridpointGroup>& groups, Writer& w) {
  auto g = w.group(w.file(), "groups");
  for (const auto& gr : groups) w.dataset(g, gr.name, gr.gp);
}

void write_stages(const std::vector<StageSpec>& stages, Writer& w) {
  auto g = w.group(w.file(), "stages");
  w.attr<std::int64_t>(g, "count", static_cast<std::int64_t>(stages.size()));
  for (std::size_t i = 0; i < stages.size(); ++i) {
    const StageSpec& s = stages[i];
    auto sg = w.group(g, numbered(i));
    w.attr(sg, "name", s.name);
    w.attr<std::uint8_t>(sg, "kind", static_cast<std::uint8_t>(s.kind));
    w.attr(sg, "ratio_tolerance", s.ratio_tolerance);
    w.attr<std::int64_t>(sg, "max_steps", s.max_steps);
    w.attr(sg, "load_group", s.load_group);
    w.attr(sg, "velocity_x", s.velocity_x);
    w.attr(sg, "velocity_y", s.velocity_y);
    w.attr(sg, "max_displacement", s.max_displacement);
    w.attr(sg, "load_drop", s.load_drop);
    w.attr<std::uint8_t>(sg, "reset_displacements", s.reset_displacements ? 1 : 0);
  }
}

void write_histories(const std::vector<HistorySpec>& histories, Writer& w) {
  auto g = w.group(w.file(), "histories");
  w.attr<std::int64_t>(g, "count", static_cast<std::int64_t>(histories.size()));
  for (std::size_t i = 0; i < histories.size(); ++i) {
    const HistorySpec& h = histories[i];
    auto hg = w.group(g, numbered(i));
    w.attr(hg, "name", h.name);
    w.attr<std::uint8_t>(hg, "kind", static_cast<std::uint8_t>(h.kind));
    w.attr(hg, "group", h.group);
    w.attr<std::int32_t>(hg, "gridpoint", h.gridpoint);
  }
}

void write_params(const SolverParams& p, Writer& w) {
  auto g = w.group(w.file(), "params");
  w.attr(g, "timestep_factor", p.timestep_factor);
  w.attr<std::uint8_t>(g, "damping", static_cast<std::uint8_t>(p.damping));
  w.attr(g, "local_damping", p.local_damping);
  w.attr(g, "remap_fraction", p.remap_fraction);
  w.attr(g, "density_scaling", p.density_scaling);
  w.attr<std::uint8_t>(g, "zone_formulation", static_cast<std::uint8_t>(p.zone_formulation));
  w.attr<std::int64_t>(g, "ratio_interval", p.ratio_interval);
}

// Objects are written in this order (the order of creation shows in h5dump listings).
void write_contents(const CaseSpec& c, Writer& w) {
  write_root(c, w);
  write_gridpoints(c.model.gp, w);
  write_zones(c.model.zones, w);
  write_blocks(c.model.blocks, w);
  write_materials(c.model, w);
  write_interfaces(c.model, w);
  write_groups(c.groups, w);
  write_stages(c.stages, w);
  write_histories(c.histories, w);
  write_params(c.params, w);
}

// ------------------------------------------------------------------ reading
class Reader {
 public:
  explicit Reader(const std::string& path) : path_(path) {
    if (access(path.c_str(), R_OK) != 0) throw InputError(path + ": cannot open the case file");
    if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path + ": not an HDF5 file");
    file_ = H5Id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    if (file_ < 0) throw InputError(path + ": cannot open the case file");
  }
  hid_t file() const { return file_; }

  [[noreturn]] void fail(const std::string& name, const std::string& what) const {
    throw InputError(path_ + ": " + name + ": " + what);
  }
  bool exists(const std::string& name) const {
    // Check each path component so that a missing parent group is not an HDF5 error.
    std::string sofar;
    std::size_t pos = 1;
    while (true) {
      std::size_t next = name.find('/', pos);
      sofar = name.substr(0, next);
      if (H5Lexists(file_, sofar.c_str(), H5P_DEFAULT) <= 0) return false;
      if (next == std::string::npos) return true;
      pos = next + 1;
    }
  }
  H5Id open_group(const std::string& name) const {
    if (!exists(name)) fail(name, "missing group");
    H5Id g(H5Gopen2(file_, name.c_str(), H5P_DEFAULT), H5Gclose);
    if (g < 0) fail(name, "not a group");
    return g;
  }

  // A dataset of rank 1 (cols == 1) or [n, cols]; `expected_rows` < 0: any.
  template <class T>
  std::vector<T> dataset(const std::string& name, long expected_rows = -1, hsize_t cols = 1, bool optional = false) const {
    if (!exists(name)) {
      if (optional) return std::vector<T>(expected_rows > 0 ? expected_rows * cols : 0, T{});
      fail(name, "missing dataset");
    }
    H5Id ds(H5Dopen2(file_, name.c_str(), H5P_DEFAULT), H5Dclose);
    if (ds < 0) fail(name, "not a dataset");
    H5Id space(H5Dget_space(ds), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space);
    hsize_t dims[2] = {0, 0};
    if (rank != (cols == 1 ? 1 : 2)) fail(name, "wrong shape: rank " + std::to_string(rank) + ", expected " + (cols == 1 ? "1" : "2"));
    H5Sget_simple_extent_dims(space, dims, nullptr);
    if (cols != 1 && dims[1] != cols)
      fail(name, "wrong shape: " + std::to_string(dims[1]) + " columns, expected " + std::to_string(cols));
    if (expected_rows >= 0 && dims[0] != static_cast<hsize_t>(expected_rows))
      fail(name, "wrong shape: " + std::to_string(dims[0]) + " rows, expected " + std::to_string(expected_rows));
    H5Id ftype(H5Dget_type(ds), H5Tclose);
    const H5T_class_t cls = H5Tget_class(ftype);
    const bool want_float = std::is_floating_point_v<T>;
    if ((want_float && cls != H5T_FLOAT) || (!want_float && cls != H5T_INTEGER))
      fail(name, std::string("wrong type: expected ") + (want_float ? "floating point" : "integer"));
    check_size(ds, ftype, name, dims[0] * cols);
    std::vector<T> v(dims[0] * cols);
    if (!v.empty() && H5Dread(ds, h5type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0) fail(name, "cannot read");
    return v;
  }

  // A damaged or hostile file can declare any extent: refuse sizes the data cannot back before
  // allocating (found by fuzz_case_file: an extent of 2^57 made the reader ask for 2^59 bytes).
  // Indices are int32, so no dataset of a case has more than 2^31 - 1 entries; a contiguous or
  // compact dataset must have storage for every entry; a chunked one (possibly compressed) may not
  // claim more than 1000 times the file's size (deflate does not reach that on real data).
  void check_size(hid_t ds, hid_t ftype, const std::string& name, hsize_t n) const {
    if (n > 2147483647ull) fail(name, "wrong shape: " + std::to_string(n) + " entries is more than a case can have");
    const hsize_t bytes = n * H5Tget_size(ftype);
    H5Id dcpl(H5Dget_create_plist(ds), H5Pclose);
    const H5D_layout_t layout = H5Pget_layout(dcpl);
    hsize_t file_size = 0;
    H5Fget_filesize(file_, &file_size);
    if (layout == H5D_CHUNKED) {
      if (bytes / 1000 > file_size) fail(name, "declares " + std::to_string(n) + " entries, far more than the file holds");
    } else if (H5Dget_storage_size(ds) < bytes) {
      fail(name, "declares " + std::to_string(n) + " entries but stores only " + std::to_string(H5Dget_storage_size(ds)) +
                     " bytes (truncated or damaged file)");
    }
  }

  bool has_attr(hid_t obj, const std::string& name) const { return H5Aexists(obj, name.c_str()) > 0; }

  template <class T>
  T attr(hid_t obj, const std::string& where, const std::string& name) const {
    if (!has_attr(obj, name)) fail(where + "@" + name, "missing attribute");
    H5Id a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
    H5Id t(H5Aget_type(a), H5Tclose);
    const bool want_float = std::is_floating_point_v<T>;
    const H5T_class_t cls = H5Tget_class(t);
    if ((want_float && cls != H5T_FLOAT) || (!want_float && cls != H5T_INTEGER))
      fail(where + "@" + name, std::string("wrong type: expected ") + (want_float ? "floating point" : "integer"));
    T v{};
    if (H5Aread(a, h5type<T>(), &v) < 0) fail(where + "@" + name, "cannot read");
    return v;
  }
  std::string sattr(hid_t obj, const std::string& where, const std::string& name) const {
    if (!has_attr(obj, name)) fail(where + "@" + name, "missing attribute");
    H5Id a(H5Aopen(obj, name.c_str(), H5P_DEFAULT), H5Aclose);
    H5Id t(H5Aget_type(a), H5Tclose);
    if (H5Tget_class(t) != H5T_STRING || H5Tis_variable_str(t) > 0)
      fail(where + "@" + name, "wrong type: expected a fixed-length string");
    const std::size_t n = H5Tget_size(t);
    if (n == 0 || n > (1u << 20)) fail(where + "@" + name, "string of invalid length " + std::to_string(n));
    std::string buf(n, '\0');
    if (H5Aread(a, t, buf.data()) < 0) fail(where + "@" + name, "cannot read");
    buf.resize(std::strlen(buf.c_str()));
    return buf;
  }

 private:
  std::string path_;
  H5Id file_;
};

template <class E>
E enum_from(const Reader& r, const std::string& name, std::uint8_t v, std::uint8_t max) {
  if (v > max) r.fail(name, "invalid value " + std::to_string(v));
  return static_cast<E>(v);
}

void read_root(const Reader& r, CaseSpec& c) {
  Model& m = c.model;
  const hid_t f = r.file();
  const auto version = r.attr<std::int32_t>(f, "/", "format_version");
  if (version != kCaseFormatVersion)
    r.fail("/@format_version", "format version " + std::to_string(version) + ", this build reads version " +
                                   std::to_string(kCaseFormatVersion));
  m.name = r.sattr(f, "/", "name");
  m.width = r.attr<double>(f, "/", "width");
  m.rounding = r.attr<double>(f, "/", "rounding");
  m.gravity_x = r.attr<double>(f, "/", "gravity_x");
  m.gravity_y = r.attr<double>(f, "/", "gravity_y");
  c.history_interval = r.attr<std::int64_t>(f, "/", "history_interval");
  c.field_interval = r.attr<std::int64_t>(f, "/", "field_interval");
  c.field_loads = r.dataset<double>("/field_loads", -1, 1, true);
}

// The row count of gid sets the size of the others.
Gridpoints read_gridpoints(const Reader& r) {
  Gridpoints gp;
  auto gid = r.dataset<std::int64_t>("/gridpoints/gid");
  const long ngp = static_cast<long>(gid.size());
  gp.resize(gid.size());
  gp.gid = gid;
  gridpoint_datasets(gp, [&](const char* name, auto& v) {
    v = r.dataset<typename std::decay_t<decltype(v)>::value_type>(std::string("/gridpoints/") + name, ngp);
  });
  gp.x = gp.x0;
  gp.y = gp.y0;
  return gp;
}

// Optional in the file: the reference area follows from the reference coordinates (zones with a
// gridpoint out of range keep area 0; validate_case reports them).
void reference_areas(const Gridpoints& gp, Zones& zones) {
  const long ngp = static_cast<long>(gp.size());
  for (std::size_t i = 0; i < zones.size(); ++i) {
    const auto& t = zones.gp[i];
    bool ok = true;
    for (Index k : t) ok = ok && k >= 0 && k < ngp;
    if (ok) zones.area0[i] = reference_area(gp, t);
  }
}

Zones read_zones(const Reader& r, const Gridpoints& gp) {
  Zones zones;
  auto zgid = r.dataset<std::int64_t>("/zones/gid");
  const long nz = static_cast<long>(zgid.size());
  zones.resize(zgid.size());
  zones.gid = zgid;
  auto zgp = r.dataset<Index>("/zones/gp", nz, 3);
  for (long z = 0; z < nz; ++z) zones.gp[z] = {zgp[3 * z], zgp[3 * z + 1], zgp[3 * z + 2]};
  zones.material = r.dataset<Index>("/zones/material", nz);
  zones.block = r.dataset<Index>("/zones/block", nz);
  zone_stress_datasets(zones, [&](const char* name, auto& v) {
    v = r.dataset<double>(std::string("/zones/") + name, nz, 1, true);
  });
  if (r.exists("/zones/area0"))
    zones.area0 = r.dataset<double>("/zones/area0", nz);
  else
    reference_areas(gp, zones);
  return zones;
}

Blocks read_blocks(const Reader& r) {
  Blocks blocks;
  auto bgid = r.dataset<std::int64_t>("/blocks/gid");
  const long nb = static_cast<long>(bgid.size());
  blocks.gid = bgid;
  for (auto k : r.dataset<std::uint8_t>("/blocks/kind", nb))
    blocks.kind.push_back(enum_from<BlockKind>(r, "/blocks/kind", k, static_cast<std::uint8_t>(BlockKind::Generic)));
  block_datasets(blocks, nb, [&](const char* name, auto& v, long rows) {
    v = r.dataset<Index>(std::string("/blocks/") + name, rows);
  });
  return blocks;
}

std::vector<ZoneMaterial> read_zone_materials(const Reader& r) {
  auto law = r.dataset<std::uint8_t>("/materials/zone/law");
  const long n = static_cast<long>(law.size());
  std::vector<ZoneMaterial> materials(law.size());
  for (auto [name, member] : kZoneMaterialColumns) {
    const auto v = r.dataset<double>(std::string("/materials/zone/") + name, n);
    for (long i = 0; i < n; ++i) materials[i].*member = v[i];
  }
  for (long i = 0; i < n; ++i) materials[i].law = enum_from<ZoneLaw>(r, "/materials/zone/law", law[i], 1);
  return materials;
}

// The first column's length sets the number of joint materials.
std::vector<JointMaterial> read_joint_materials(const Reader& r) {
  const std::string first = std::string("/materials/joint/") + kJointMaterialColumns[0].first;
  const long n = static_cast<long>(r.dataset<double>(first).size());
  std::vector<JointMaterial> materials(n);
  for (auto [name, member] : kJointMaterialColumns) {
    const auto v = r.dataset<double>(std::string("/materials/joint/") + name, n);
    for (long i = 0; i < n; ++i) materials[i].*member = v[i];
  }
  return materials;
}

void read_interfaces(const Reader& r, Model& m) {
  auto ij = r.dataset<Index>("/interfaces/interface_joint", 5);
  for (int k = 0; k < 5; ++k) m.interface_joint[k] = ij[k];
}

std::vector<GridpointGroup> read_groups(const Reader& r) {
  std::vector<GridpointGroup> groups;
  auto g = r.open_group("/groups");
  H5G_info_t info;
  H5Gget_info(g, &info);
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    char name[256];
    const ssize_t len = H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name, H5P_DEFAULT);
    if (len < 0 || len >= static_cast<ssize_t>(sizeof name)) r.fail("/groups", "unreadable group name");
    groups.push_back({name, r.dataset<Index>("/groups/" + std::string(name))});
  }
  return groups;
}

// The @count attribute of group `path`, bounded so that a damaged file cannot ask for a huge loop.
std::int64_t read_count(const Reader& r, const std::string& path) {
  auto g = r.open_group(path);
  const auto n = r.attr<std::int64_t>(g, path, "count");
  if (n < 0 || n > 100000) r.fail(path + "@count", "invalid count " + std::to_string(n));
  return n;
}

StageSpec read_stage(const Reader& r, const std::string& p) {
  auto sg = r.open_group(p);
  StageSpec s;
  s.name = r.sattr(sg, p, "name");
  s.kind = enum_from<StageKind>(r, p + "@kind", r.attr<std::uint8_t>(sg, p, "kind"), 1);
  s.ratio_tolerance = r.attr<double>(sg, p, "ratio_tolerance");
  s.max_steps = r.attr<std::int64_t>(sg, p, "max_steps");
  s.load_group = r.sattr(sg, p, "load_group");
  s.velocity_x = r.attr<double>(sg, p, "velocity_x");
  s.velocity_y = r.attr<double>(sg, p, "velocity_y");
  s.max_displacement = r.attr<double>(sg, p, "max_displacement");
  s.load_drop = r.attr<double>(sg, p, "load_drop");
  s.reset_displacements = r.attr<std::uint8_t>(sg, p, "reset_displacements") != 0;
  return s;
}

HistorySpec read_history(const Reader& r, const std::string& p) {
  auto hg = r.open_group(p);
  HistorySpec h;
  h.name = r.sattr(hg, p, "name");
  h.kind = enum_from<HistoryKind>(r, p + "@kind", r.attr<std::uint8_t>(hg, p, "kind"),
                                  static_cast<std::uint8_t>(HistoryKind::DampingAlpha));
  h.group = r.sattr(hg, p, "group");
  h.gridpoint = r.attr<std::int32_t>(hg, p, "gridpoint");
  return h;
}

SolverParams read_params(const Reader& r) {
  auto g = r.open_group("/params");
  SolverParams p;
  p.timestep_factor = r.attr<double>(g, "/params", "timestep_factor");
  p.damping = enum_from<DampingKind>(r, "/params@damping", r.attr<std::uint8_t>(g, "/params", "damping"), 2);
  p.local_damping = r.attr<double>(g, "/params", "local_damping");
  p.remap_fraction = r.attr<double>(g, "/params", "remap_fraction");
  p.density_scaling = r.attr<double>(g, "/params", "density_scaling");
  p.zone_formulation = enum_from<ZoneFormulation>(r, "/params@zone_formulation",
                                                  r.attr<std::uint8_t>(g, "/params", "zone_formulation"), 1);
  p.ratio_interval = r.attr<std::int64_t>(g, "/params", "ratio_interval");
  return p;
}

// Read in this order, which decides which error a damaged file reports first.
CaseSpec read_contents(const Reader& r) {
  CaseSpec c;
  Model& m = c.model;
  read_root(r, c);
  m.gp = read_gridpoints(r);
  m.zones = read_zones(r, m.gp);
  m.blocks = read_blocks(r);
  m.zone_materials = read_zone_materials(r);
  m.joint_materials = read_joint_materials(r);
  read_interfaces(r, m);
  c.groups = read_groups(r);
  const std::int64_t nstages = read_count(r, "/stages");
  for (std::int64_t i = 0; i < nstages; ++i) c.stages.push_back(read_stage(r, "/stages/" + numbered(i)));
  const std::int64_t nhistories = read_count(r, "/histories");
  for (std::int64_t i = 0; i < nhistories; ++i) c.histories.push_back(read_history(r, "/histories/" + numbered(i)));
  c.params = read_params(r);
  return c;
}

// ------------------------------------------------------------------ validation
[[noreturn]] void bad(const std::string& name, const std::string& what) { throw InputError(name + ": " + what); }

void finite_all(const std::string& name, const std::vector<double>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) bad(name, "entry " + std::to_string(i) + " is not finite (NaN or Inf)");
}
void finite_one(const std::string& name, double v) {
  if (!std::isfinite(v)) bad(name, "not finite (NaN or Inf)");
}
void in_range(const std::string& name, const std::vector<Index>& v, std::size_t n, const char* what) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] < 0 || static_cast<std::size_t>(v[i]) >= n)
      bad(name, "entry " + std::to_string(i) + " = " + std::to_string(v[i]) + " is out of range (" + std::to_string(n) +
                    " " + what + ")");
}
void ids_are_indices(const std::string& name, const std::vector<GlobalId>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (v[i] != static_cast<GlobalId>(i)) bad(name, "entry " + std::to_string(i) + " is " + std::to_string(v[i]) + " (gid must equal the index in a case file)");
}
void csr(const std::string& name, const std::vector<Index>& off, std::size_t rows, std::size_t list_size) {
  if (off.size() != rows + 1) bad(name, "wrong shape: " + std::to_string(off.size()) + " entries, expected " + std::to_string(rows + 1));
  if (off.front() != 0) bad(name, "must start at 0");
  for (std::size_t i = 0; i < rows; ++i)
    if (off[i + 1] < off[i]) bad(name, "not non-decreasing at entry " + std::to_string(i + 1));
  if (static_cast<std::size_t>(off.back()) != list_size)
    bad(name, "last entry " + std::to_string(off.back()) + " differs from the list size " + std::to_string(list_size));
}


// Positive-area overlap of two counter-clockwise triangles by the separating axis theorem: convex
// polygons overlap unless the projections onto some edge normal are separated. Projection intervals
// that overlap by at most `tol` (touching, or round-off of coordinates that were meant to coincide)
// count as separated, so blocks that share an edge or a corner are not an overlap.
bool triangles_overlap(const std::array<double, 6>& a, const std::array<double, 6>& b, double tol) {
  for (const auto* t : {&a, &b})
    for (int k = 0; k < 3; ++k) {
      const int n = (k + 1) % 3;
      double nx = (*t)[2 * n + 1] - (*t)[2 * k + 1], ny = -((*t)[2 * n] - (*t)[2 * k]);
      const double len = std::hypot(nx, ny);
      if (!(len > 0)) return false;
      nx /= len;
      ny /= len;
      double amin = 1e300, amax = -1e300, bmin = 1e300, bmax = -1e300;
      for (int i = 0; i < 3; ++i) {
        const double pa = a[2 * i] * nx + a[2 * i + 1] * ny, pb = b[2 * i] * nx + b[2 * i + 1] * ny;
        amin = std::min(amin, pa);
        amax = std::max(amax, pa);
        bmin = std::min(bmin, pb);
        bmax = std::max(bmax, pb);
      }
      if (std::min(amax, bmax) - std::max(amin, bmin) <= tol) return false;
    }
  return true;
}

// Blocks are the union of their zones (checked: every zone lies in its block and the zones fill the
// ring's area), so two blocks overlap exactly when a zone of one overlaps a zone of the other.
// Sweep over zones sorted by their leftmost x: pairs of zones whose bounding boxes overlap by more
// than `tol` are tested with triangles_overlap. O(n log n + candidate pairs).
void no_overlapping_blocks(const Model& m) {
  const auto& g = m.gp;
  const auto& z = m.zones;
  const std::size_t nz = z.size();
  double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  for (std::size_t i = 0; i < g.size(); ++i) {
    xlo = std::min(xlo, g.x0[i]);
    xhi = std::max(xhi, g.x0[i]);
    ylo = std::min(ylo, g.y0[i]);
    yhi = std::max(yhi, g.y0[i]);
  }
  // 1e-9 of the model size: far above the round-off of coordinates (1e-16 relative) that the builder
  // meant to coincide, far below any physical overlap (the rounding length is ~1e-2 of a block).
  const double tol = 1e-9 * std::hypot(xhi - xlo, yhi - ylo);
  std::vector<std::array<double, 6>> tri(nz);
  std::vector<std::array<double, 4>> box(nz);  // xmin, xmax, ymin, ymax
  for (std::size_t e = 0; e < nz; ++e) {
    auto& b = box[e];
    b = {1e300, -1e300, 1e300, -1e300};
    for (int k = 0; k < 3; ++k) {
      const Index p = z.gp[e][k];
      tri[e][2 * k] = g.x0[p];
      tri[e][2 * k + 1] = g.y0[p];
      b = {std::min(b[0], g.x0[p]), std::max(b[1], g.x0[p]), std::min(b[2], g.y0[p]), std::max(b[3], g.y0[p])};
    }
  }
  std::vector<Index> order(nz);
  for (std::size_t e = 0; e < nz; ++e) order[e] = static_cast<Index>(e);
  std::sort(order.begin(), order.end(), [&](Index a, Index b) { return box[a][0] < box[b][0] || (box[a][0] == box[b][0] && a < b); });
  for (std::size_t i = 0; i < nz; ++i) {
    const Index a = order[i];
    for (std::size_t j = i + 1; j < nz; ++j) {
      const Index b = order[j];
      if (box[b][0] >= box[a][1] - tol) break;
      if (z.block[a] == z.block[b]) continue;
      if (std::min(box[a][3], box[b][3]) - std::max(box[a][2], box[b][2]) <= tol) continue;
      if (triangles_overlap(tri[a], tri[b], tol)) {
        const Index ba = std::min(z.block[a], z.block[b]), bb = std::max(z.block[a], z.block[b]);
        bad("/blocks", "blocks " + std::to_string(ba) + " and " + std::to_string(bb) + " overlap (zones " +
                           std::to_string(a) + " and " + std::to_string(b) + "); blocks may touch but not overlap");
      }
    }
  }
}

void check_root(const CaseSpec& c) {
  const Model& m = c.model;
  if (m.gp.size() == 0) bad("/gridpoints", "empty model: no gridpoints");
  if (m.zones.size() == 0) bad("/zones", "empty model: no zones");
  if (m.blocks.size() == 0) bad("/blocks", "empty model: no blocks");
  finite_one("/@width", m.width);
  if (!(m.width > 0)) bad("/@width", "must be positive");
  finite_one("/@rounding", m.rounding);
  if (!(m.rounding > 0)) bad("/@rounding", "must be positive");
  finite_one("/@gravity_x", m.gravity_x);
  finite_one("/@gravity_y", m.gravity_y);
  if (c.history_interval <= 0) bad("/@history_interval", "must be positive");
  if (c.field_interval < 0) bad("/@field_interval", "must not be negative");
  finite_all("/field_loads", c.field_loads);
  for (std::size_t i = 0; i < c.field_loads.size(); ++i) {
    if (!(c.field_loads[i] > 0)) bad("/field_loads", "entry " + std::to_string(i) + " must be positive (N, full width)");
    if (i > 0 && !(c.field_loads[i] > c.field_loads[i - 1]))
      bad("/field_loads", "entry " + std::to_string(i) + " must be larger than entry " + std::to_string(i - 1) +
                              " (strictly increasing)");
  }
}

void check_gridpoints(const Model& m) {
  const auto& g = m.gp;
  const std::size_t ngp = g.size();
  for (auto* v : {&g.x0, &g.y0, &g.vx_fix, &g.vy_fix, &g.fx_load, &g.fy_load, &g.x, &g.y})
    if (v->size() != ngp) bad("/gridpoints", "arrays of different lengths");
  if (g.fix.size() != ngp || g.block.size() != ngp || g.gid.size() != ngp)
    bad("/gridpoints", "arrays of different lengths");
  ids_are_indices("/gridpoints/gid", g.gid);
  finite_all("/gridpoints/x0", g.x0);
  finite_all("/gridpoints/y0", g.y0);
  finite_all("/gridpoints/vx_fix", g.vx_fix);
  finite_all("/gridpoints/vy_fix", g.vy_fix);
  finite_all("/gridpoints/fx_load", g.fx_load);
  finite_all("/gridpoints/fy_load", g.fy_load);
  for (std::size_t i = 0; i < ngp; ++i)
    if (g.fix[i] > kFixXY) bad("/gridpoints/fix", "entry " + std::to_string(i) + " has invalid bits " + std::to_string(g.fix[i]));
  in_range("/gridpoints/block", g.block, m.blocks.size(), "blocks");
}

// Lengths, indices and finite values of the zone arrays.
void check_zone_arrays(const Model& m) {
  const auto& z = m.zones;
  const std::size_t ngp = m.gp.size(), nz = z.size();
  if (z.gid.size() != nz || z.material.size() != nz || z.block.size() != nz) bad("/zones", "arrays of different lengths");
  ids_are_indices("/zones/gid", z.gid);
  for (std::size_t i = 0; i < nz; ++i)
    for (int k = 0; k < 3; ++k)
      if (z.gp[i][k] < 0 || static_cast<std::size_t>(z.gp[i][k]) >= ngp)
        bad("/zones/gp", "zone " + std::to_string(i) + " refers to gridpoint " + std::to_string(z.gp[i][k]) +
                             " (only " + std::to_string(ngp) + " gridpoints)");
  in_range("/zones/material", z.material, m.zone_materials.size(), "zone materials");
  in_range("/zones/block", z.block, m.blocks.size(), "blocks");
  for (auto* v : {&z.sxx, &z.syy, &z.sxy, &z.szz, &z.area0})
    if (v->size() != nz) bad("/zones", "arrays of different lengths");
  finite_all("/zones/sxx", z.sxx);
  finite_all("/zones/syy", z.syy);
  finite_all("/zones/sxy", z.sxy);
  finite_all("/zones/szz", z.szz);
  finite_all("/zones/area0", z.area0);
}

// Each zone: counter-clockwise, its gridpoints in its own block, a positive reference area.
void check_zone_shapes(const Model& m) {
  const auto& g = m.gp;
  const auto& z = m.zones;
  for (std::size_t i = 0; i < z.size(); ++i) {
    const auto& t = z.gp[i];
    const double a = reference_area(g, t);
    if (!(a > 0)) bad("/zones/gp", "zone " + std::to_string(i) + " has zero or negative area " + std::to_string(a) + " m^2 (gridpoints must be counter-clockwise)");
    for (int k = 0; k < 3; ++k)
      if (g.block[t[k]] != z.block[i])
        bad("/zones/gp", "zone " + std::to_string(i) + " uses gridpoint " + std::to_string(t[k]) + " of another block");
    if (!(z.area0[i] > 0)) bad("/zones/area0", "zone " + std::to_string(i) + " has zero or negative reference area");
  }
}

// Shapes, CSR offsets and index ranges of the block arrays.
void check_block_arrays(const Model& m) {
  const auto& b = m.blocks;
  const std::size_t nb = b.size();
  ids_are_indices("/blocks/gid", b.gid);
  if (b.material.size() != nb) bad("/blocks/material", "wrong shape");
  if (b.kind.size() != nb) bad("/blocks/kind", "wrong shape");
  in_range("/blocks/material", b.material, m.zone_materials.size(), "zone materials");
  csr("/blocks/ring_offset", b.ring_offset, nb, b.ring_gp.size());
  csr("/blocks/zone_offset", b.zone_offset, nb, b.zone_list.size());
  in_range("/blocks/ring_gp", b.ring_gp, m.gp.size(), "gridpoints");
  in_range("/blocks/zone_list", b.zone_list, m.zones.size(), "zones");
}

// Block k's ring: at least 3 of its own gridpoints, counter-clockwise. Returns twice its area.
double check_block_ring(const Model& m, std::size_t k) {
  const auto& b = m.blocks;
  const auto& g = m.gp;
  const Index r0 = b.ring_offset[k], r1 = b.ring_offset[k + 1];
  if (r1 - r0 < 3) bad("/blocks/ring_offset", "block " + std::to_string(k) + " has fewer than 3 boundary gridpoints");
  double area2 = 0;
  for (Index r = r0; r < r1; ++r) {
    const Index p = b.ring_gp[r], q = b.ring_gp[r + 1 < r1 ? r + 1 : r0];
    if (g.block[p] != static_cast<Index>(k))
      bad("/blocks/ring_gp", "block " + std::to_string(k) + " lists gridpoint " + std::to_string(p) + " of block " + std::to_string(g.block[p]));
    area2 += g.x0[p] * g.y0[q] - g.x0[q] * g.y0[p];
  }
  if (!(area2 > 0)) bad("/blocks/ring_gp", "block " + std::to_string(k) + " boundary ring is not counter-clockwise");
  return area2;
}

// Block k's zones: its own, and they fill its ring (the overlap test works on zones, contacts on
// rings). 1e-9 relative: round-off of a sum of many small areas, not a missing zone.
void check_block_zones(const Model& m, std::size_t k, double ring_area2) {
  const auto& b = m.blocks;
  const auto& z = m.zones;
  double zone_area = 0;
  for (Index r = b.zone_offset[k]; r < b.zone_offset[k + 1]; ++r) {
    if (z.block[b.zone_list[r]] != static_cast<Index>(k))
      bad("/blocks/zone_list", "block " + std::to_string(k) + " lists zone " + std::to_string(b.zone_list[r]) + " of another block");
    zone_area += reference_area(m.gp, z.gp[b.zone_list[r]]);
  }
  if (std::abs(zone_area - 0.5 * ring_area2) > 1e-9 * 0.5 * ring_area2)
    bad("/blocks/zone_list", "block " + std::to_string(k) + ": its zones cover " + std::to_string(zone_area) +
                                 " m^2 but its ring encloses " + std::to_string(0.5 * ring_area2) + " m^2");
}

// Zones listed by no block or by two blocks would be missed or doubled.
void check_zones_listed_once(const Model& m) {
  const auto& list = m.blocks.zone_list;
  const std::size_t nz = m.zones.size();
  if (list.size() != nz) bad("/blocks/zone_list", std::to_string(list.size()) + " entries for " + std::to_string(nz) + " zones");
  std::vector<char> listed(nz, 0);
  for (Index e : list)
    if (listed[e]++) bad("/blocks/zone_list", "zone " + std::to_string(e) + " is listed twice");
}

void check_blocks(const Model& m) {
  check_block_arrays(m);
  for (std::size_t k = 0; k < m.blocks.size(); ++k) check_block_zones(m, k, check_block_ring(m, k));
  check_zones_listed_once(m);
  no_overlapping_blocks(m);
}

void check_zone_materials(const std::vector<ZoneMaterial>& materials) {
  if (materials.empty()) bad("/materials/zone", "no zone materials");
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const auto& zm = materials[i];
    const std::string id = " of material " + std::to_string(i);
    for (double v : {zm.density, zm.young, zm.poisson, zm.friction_deg, zm.cohesion, zm.tension, zm.dilation_deg})
      if (!std::isfinite(v)) bad("/materials/zone", "a value" + id + " is not finite");
    if (!(zm.density > 0)) bad("/materials/zone/density", "zero or negative density" + id);
    if (!(zm.young > 0)) bad("/materials/zone/young", "zero or negative Young's modulus" + id);
    if (!(zm.poisson > -1 && zm.poisson < 0.5)) bad("/materials/zone/poisson", "Poisson's ratio" + id + " outside (-1, 0.5)");
    if (zm.friction_deg < 0 || zm.friction_deg >= 90) bad("/materials/zone/friction", "friction" + id + " outside [0, 90)");
    if (zm.dilation_deg < 0 || zm.dilation_deg >= 90) bad("/materials/zone/dilation", "dilation" + id + " outside [0, 90)");
    if (zm.cohesion < 0) bad("/materials/zone/cohesion", "negative cohesion" + id);
    if (zm.tension < 0) bad("/materials/zone/tension", "negative tension" + id);
  }
}

void check_joint_materials(const std::vector<JointMaterial>& materials) {
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const auto& j = materials[i];
    const std::string id = " of joint material " + std::to_string(i);
    for (double v : {j.kn, j.ks, j.friction_deg, j.cohesion, j.tension, j.dilation_deg, j.friction_res_deg, j.cohesion_res, j.tension_res})
      if (!std::isfinite(v)) bad("/materials/joint", "a value" + id + " is not finite");
    if (!(j.kn > 0)) bad("/materials/joint/kn", "zero or negative normal stiffness" + id);
    if (!(j.ks > 0)) bad("/materials/joint/ks", "zero or negative shear stiffness" + id);
    if (j.friction_deg < 0 || j.friction_deg >= 90) bad("/materials/joint/friction", "friction" + id + " outside [0, 90)");
    if (j.friction_res_deg < 0 || j.friction_res_deg >= 90)
      bad("/materials/joint/friction_residual", "residual friction" + id + " outside [0, 90)");
    if (j.dilation_deg < 0 || j.dilation_deg >= 90) bad("/materials/joint/dilation", "dilation" + id + " outside [0, 90)");
    if (j.cohesion < 0 || j.cohesion_res < 0) bad("/materials/joint/cohesion", "negative cohesion" + id);
    if (j.tension < 0 || j.tension_res < 0) bad("/materials/joint/tension", "negative tension" + id);
  }
}

// Joint indices in range, and every interface kind that two present block kinds could form has a
// joint material.
void check_interfaces(const Model& m) {
  for (int k = 0; k < 5; ++k) {
    const Index j = m.interface_joint[k];
    if (j < -1 || j >= static_cast<Index>(m.joint_materials.size()))
      bad("/interfaces/interface_joint", "entry " + std::to_string(k) + " = " + std::to_string(j) + " is out of range");
  }
  std::set<BlockKind> kinds(m.blocks.kind.begin(), m.blocks.kind.end());
  for (BlockKind ka : kinds)
    for (BlockKind kb : kinds) {
      if (ka == kb && ka != BlockKind::Voussoir && ka != BlockKind::Cell) continue;  // e.g. two abutments never touch
      const InterfaceKind ik = interface_kind(ka, kb);
      if (ik == InterfaceKind::Generic) continue;
      if (m.interface_joint[static_cast<int>(ik)] < 0)
        bad("/interfaces/interface_joint", "no joint material for interface kind " + std::to_string(static_cast<int>(ik)) +
                                               " although blocks of kinds " + std::to_string(static_cast<int>(ka)) + " and " +
                                               std::to_string(static_cast<int>(kb)) + " are present");
    }
}

void check_groups(const CaseSpec& c) {
  std::set<std::string> names;
  for (const auto& gr : c.groups) {
    if (gr.name.empty() || gr.name.find('/') != std::string::npos) bad("/groups", "invalid group name \"" + gr.name + "\"");
    if (!names.insert(gr.name).second) bad("/groups/" + gr.name, "duplicate group");
    in_range("/groups/" + gr.name, gr.gp, c.model.gp.size(), "gridpoints");
  }
}

void check_stages(const CaseSpec& c) {
  for (std::size_t i = 0; i < c.stages.size(); ++i) {
    const auto& s = c.stages[i];
    const std::string p = "/stages/" + numbered(i);
    if (s.max_steps <= 0) bad(p + "@max_steps", "must be positive");
    for (double v : {s.ratio_tolerance, s.velocity_x, s.velocity_y, s.max_displacement, s.load_drop})
      if (!std::isfinite(v)) bad(p, "a value is not finite");
    if (s.kind == StageKind::Equilibrium && !(s.ratio_tolerance > 0)) bad(p + "@ratio_tolerance", "must be positive");
    if (s.kind == StageKind::Loading && !c.group(s.load_group)) bad(p + "@load_group", "no group \"" + s.load_group + "\"");
    if (s.max_displacement < 0) bad(p + "@max_displacement", "must not be negative");
    if (s.load_drop < 0 || s.load_drop >= 1) bad(p + "@load_drop", "must be in [0, 1)");
  }
}

void check_histories(const CaseSpec& c) {
  std::set<std::string> names;
  for (std::size_t i = 0; i < c.histories.size(); ++i) {
    const auto& h = c.histories[i];
    const std::string p = "/histories/" + numbered(i);
    if (h.name.empty() || !names.insert(h.name).second) bad(p + "@name", "empty or duplicate history name \"" + h.name + "\"");
    const bool group_kind = h.kind == HistoryKind::GroupReactionX || h.kind == HistoryKind::GroupReactionY ||
                            h.kind == HistoryKind::GroupDisplacementX || h.kind == HistoryKind::GroupDisplacementY;
    const bool gp_kind = h.kind == HistoryKind::GridpointUx || h.kind == HistoryKind::GridpointUy;
    if (group_kind && !c.group(h.group)) bad(p + "@group", "no group \"" + h.group + "\"");
    if (gp_kind && (h.gridpoint < 0 || static_cast<std::size_t>(h.gridpoint) >= c.model.gp.size()))
      bad(p + "@gridpoint", "gridpoint " + std::to_string(h.gridpoint) + " out of range");
  }
}

void check_params(const SolverParams& sp) {
  for (double v : {sp.timestep_factor, sp.local_damping, sp.remap_fraction, sp.density_scaling})
    if (!std::isfinite(v)) bad("/params", "a value is not finite");
  if (!(sp.timestep_factor > 0 && sp.timestep_factor <= 1)) bad("/params@timestep_factor", "must be in (0, 1]");
  if (sp.local_damping < 0 || sp.local_damping >= 1) bad("/params@local_damping", "must be in [0, 1)");
  if (!(sp.remap_fraction > 0 && sp.remap_fraction < 1)) bad("/params@remap_fraction", "must be in (0, 1)");
  if (sp.density_scaling < 0) bad("/params@density_scaling", "must not be negative");
  if (sp.ratio_interval <= 0) bad("/params@ratio_interval", "must be positive");
}
}  // namespace

// Checked in this order, which decides which error is reported first; each check may rely on the
// ones before it (e.g. zone shapes index gridpoints only after the indices are checked).
void validate_case(const CaseSpec& c) {
  check_root(c);
  check_gridpoints(c.model);
  check_zone_arrays(c.model);
  check_zone_shapes(c.model);
  check_blocks(c.model);
  check_zone_materials(c.model.zone_materials);
  check_joint_materials(c.model.joint_materials);
  check_interfaces(c.model);
  check_groups(c);
  check_stages(c);
  check_histories(c);
  check_params(c.params);
}

void write_case(const CaseSpec& c, const std::string& path) {
  validate_case(c);
  const std::string tmp = path + ".tmp." + std::to_string(getpid());
  QuietHdf5 quiet;
  try {
    {
      Writer w(tmp);
      write_contents(c, w);
    }  // file closed here, before the rename
    if (std::rename(tmp.c_str(), path.c_str()) != 0) throw InputError(path + ": cannot rename the temporary file " + tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
}

CaseSpec read_case(const std::string& path) {
  QuietHdf5 quiet;
  CaseSpec c;
  {
    Reader r(path);
    c = read_contents(r);
  }
  try {
    validate_case(c);
  } catch (const InputError& e) {
    throw InputError(path + ": " + e.what());
  }
  return c;
}

}  // namespace archdem
