// libFuzzer target: bytes -> temporary HDF5 file -> read_case. An InputError is the expected answer
// to bad input; anything else (a crash, another exception, a sanitizer report) is a bug.
//
// Two modes:
//  - with ARCHDEM_FUZZ_RAW=1 in the environment, an input that starts with the HDF5 signature is
//    written as it is (raw file fuzzing: corpus fuzz/corpus/case_raw, libFuzzer mutates the bytes).
//    This mostly tests libhdf5's own parser, which is not robust against damaged files (findings
//    in docs/robustness.md), so it is not part of the CI run;
//  - any other input is a list of edits applied, with the HDF5 C API, to a copy of a small valid
//    case file made at start-up (structured fuzzing: every edit changes a value, the length or the
//    type of a dataset or an attribute, so most inputs reach read_case's validation rather than
//    HDF5's format checks).
// Build: cmake -DARCHDEM_FUZZ=ON (clang), docs/robustness.md.
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "archdem/case_file.hpp"
#include "archdem/synthetic.hpp"
#include "archdem/types.hpp"

using namespace archdem;

namespace {

std::string g_dir, g_good;

// Three blocks (a 2-block arch-like pair on a base), two stages and a history: every part of the
// format is present and small.
CaseSpec seed_case() {
  CaseSpec c;
  Model& m = c.model;
  m.name = "fuzz";
  m.rounding = 0.005;
  m.gravity_y = -9.81;
  m.zone_materials.push_back({});
  m.zone_materials[0].law = ZoneLaw::Elastic;
  m.zone_materials[0].density = 2000;
  m.zone_materials[0].young = 1e9;
  m.zone_materials[0].poisson = 0.2;
  JointMaterial j{};
  j.kn = 1e10;
  j.ks = 1e9;
  j.friction_deg = 30;
  j.friction_res_deg = 30;
  m.joint_materials.push_back(j);
  for (auto& ij : m.interface_joint) ij = 0;
  add_rect_block(m, 0, 0, 1, 0.2, 2, 1, BlockKind::Base, 0);
  add_rect_block(m, 0.1, 0.2, 0.5, 0.4, 2, 1, BlockKind::Voussoir, 0);
  add_rect_block(m, 0.5, 0.2, 0.9, 0.4, 2, 1, BlockKind::Voussoir, 0);
  GridpointGroup base{"base", {}}, top{"platen_top", {}};
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    if (m.gp.block[i] == 0 && m.gp.y0[i] == 0) {
      m.gp.fix[i] = kFixXY;
      base.gp.push_back(static_cast<Index>(i));
    }
    if (m.gp.block[i] == 2 && m.gp.y0[i] > 0.39) top.gp.push_back(static_cast<Index>(i));
  }
  c.groups = {base, top};
  StageSpec eq;
  eq.name = "gravity";
  eq.max_steps = 100;
  StageSpec load;
  load.name = "platen";
  load.kind = StageKind::Loading;
  load.load_group = "platen_top";
  load.velocity_y = -1e-3;
  load.max_displacement = 1e-3;
  c.stages = {eq, load};
  c.histories = {{"load", HistoryKind::GroupReactionY, "platen_top", -1}, {"uy", HistoryKind::GridpointUy, "", 3}};
  return c;
}

const char* const kDatasets[] = {
    "/gridpoints/gid", "/gridpoints/x0", "/gridpoints/y0", "/gridpoints/fix", "/gridpoints/vx_fix",
    "/gridpoints/vy_fix", "/gridpoints/fx_load", "/gridpoints/fy_load", "/gridpoints/block", "/zones/gid",
    "/zones/gp", "/zones/material", "/zones/block", "/zones/area0", "/zones/sxx", "/blocks/gid", "/blocks/kind",
    "/blocks/material", "/blocks/ring_offset", "/blocks/ring_gp", "/blocks/zone_offset", "/blocks/zone_list",
    "/materials/zone/law", "/materials/zone/density", "/materials/zone/young", "/materials/zone/poisson",
    "/materials/zone/friction", "/materials/joint/kn", "/materials/joint/ks", "/materials/joint/friction",
    "/materials/joint/friction_residual", "/interfaces/interface_joint", "/groups/base", "/groups/platen_top"};
struct AttrRef {
  const char* object;
  const char* name;
};
const AttrRef kAttributes[] = {{"/", "format_version"}, {"/", "width"}, {"/", "rounding"}, {"/", "gravity_y"},
                               {"/", "history_interval"}, {"/", "field_interval"}, {"/", "name"},
                               {"/stages", "count"}, {"/stages/0000", "kind"}, {"/stages/0000", "max_steps"},
                               {"/stages/0000", "ratio_tolerance"}, {"/stages/0001", "load_group"},
                               {"/stages/0001", "load_drop"}, {"/histories", "count"}, {"/histories/0001", "gridpoint"},
                               {"/histories/0000", "kind"}, {"/params", "timestep_factor"}, {"/params", "damping"},
                               {"/params", "ratio_interval"}};

double decode_value(std::uint8_t sel, const std::uint8_t* raw) {
  switch (sel % 8) {
    case 0: return std::numeric_limits<double>::quiet_NaN();
    case 1: return std::numeric_limits<double>::infinity();
    case 2: return -1;
    case 3: return 0;
    case 4: return 1e300;
    case 5: return static_cast<double>(static_cast<std::int16_t>(raw[0] | (raw[1] << 8)));
    default: {
      double v;
      std::memcpy(&v, raw, sizeof v);
      return v;
    }
  }
}

// Reads the whole dataset as doubles (any numeric type converts), applies one edit, writes it back
// under the same name with a type chosen by the edit.
void edit_dataset(hid_t f, const char* name, std::uint8_t op, std::uint16_t index, double value) {
  if (H5Lexists(f, name, H5P_DEFAULT) <= 0) return;
  hid_t d = H5Dopen2(f, name, H5P_DEFAULT);
  if (d < 0) return;
  hid_t s = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(s);
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(s, dims, nullptr);
  const hsize_t cols = rank == 2 ? dims[1] : 1;
  std::vector<double> v(dims[0] * cols);
  if (!v.empty()) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(s);
  H5Dclose(d);
  hid_t type = H5T_NATIVE_DOUBLE;
  int new_rank = rank;
  switch (op % 6) {
    case 0:  // set one element
    case 1:
      if (!v.empty()) v[index % v.size()] = value;
      break;
    case 2:  // drop the last row
      if (!v.empty()) v.resize(v.size() - cols);
      break;
    case 3:  // add a row
      v.insert(v.end(), cols, value);
      break;
    case 4:  // delete the dataset
      H5Ldelete(f, name, H5P_DEFAULT);
      return;
    case 5:  // change rank
      new_rank = rank == 1 ? 2 : 1;
      break;
  }
  // Integer datasets stay integer unless the edit asks for a type change.
  H5Ldelete(f, name, H5P_DEFAULT);
  const bool integer = std::strstr(name, "x0") == nullptr && std::strstr(name, "y0") == nullptr &&
                       std::strstr(name, "load") == nullptr && std::strstr(name, "fix") == nullptr &&
                       std::strstr(name, "materials") == nullptr && std::strstr(name, "area0") == nullptr &&
                       std::strstr(name, "sxx") == nullptr;
  if (integer && (index & 1) == 0) {
    type = H5T_NATIVE_INT64;
  }
  std::vector<std::int64_t> iv;
  if (type == H5T_NATIVE_INT64)
    for (double x : v) iv.push_back(std::isfinite(x) && std::abs(x) < 9e18 ? static_cast<std::int64_t>(x) : -1);
  hsize_t nd[2] = {new_rank == 2 ? v.size() / cols : v.size(), cols};
  if (new_rank == 2 && rank == 1) nd[0] = v.size(), nd[1] = 1;
  hid_t ns = H5Screate_simple(new_rank, nd, nullptr);
  hid_t nd_ = H5Dcreate2(f, name, type, ns, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (nd_ >= 0 && !v.empty()) {
    if (type == H5T_NATIVE_INT64) H5Dwrite(nd_, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, iv.data());
    else H5Dwrite(nd_, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  }
  if (nd_ >= 0) H5Dclose(nd_);
  H5Sclose(ns);
}

void edit_attribute(hid_t f, const AttrRef& a, std::uint8_t op, double value) {
  hid_t o = H5Oopen(f, a.object, H5P_DEFAULT);
  if (o < 0) return;
  if (H5Aexists(o, a.name) > 0) H5Adelete(o, a.name);
  if (op % 4 != 3) {  // 3: leave it deleted
    hid_t s = H5Screate(H5S_SCALAR);
    if (op % 4 == 2) {  // a string where a number is expected, or a new string value
      char buf[16];
      std::snprintf(buf, sizeof buf, "%g", value);
      hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, std::strlen(buf) + 1);
      hid_t at = H5Acreate2(o, a.name, t, s, H5P_DEFAULT, H5P_DEFAULT);
      if (at >= 0) {
        H5Awrite(at, t, buf);
        H5Aclose(at);
      }
      H5Tclose(t);
    } else {
      const hid_t t = op % 4 == 0 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT64;
      const std::int64_t iv = std::isfinite(value) && std::abs(value) < 9e18 ? static_cast<std::int64_t>(value) : -1;
      hid_t at = H5Acreate2(o, a.name, t, s, H5P_DEFAULT, H5P_DEFAULT);
      if (at >= 0) {
        if (t == H5T_NATIVE_DOUBLE) H5Awrite(at, t, &value);
        else H5Awrite(at, t, &iv);
        H5Aclose(at);
      }
    }
    H5Sclose(s);
  }
  H5Oclose(o);
}

void try_read(const std::string& path) {
  try {
    (void)read_case(path);
  } catch (const InputError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  g_dir = (std::filesystem::temp_directory_path() / ("archdem_fuzz_" + std::to_string(getpid()))).string();
  std::filesystem::create_directories(g_dir);
  g_good = g_dir + "/good.h5";
  std::atexit([] {
    std::error_code ec;
    std::filesystem::remove_all(g_dir, ec);
  });
  write_case(seed_case(), g_good);
  // ARCHDEM_FUZZ_WRITE_SEED=PATH: also write the seed case there (regenerates fuzz/corpus/case_raw).
  if (const char* seed = std::getenv("ARCHDEM_FUZZ_WRITE_SEED")) write_case(seed_case(), seed);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::uint8_t kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  const std::string path = g_dir + "/input.h5";
  static const bool raw_mode = [] {
    const char* e = std::getenv("ARCHDEM_FUZZ_RAW");
    return e && std::strcmp(e, "1") == 0;
  }();
  if (raw_mode && size >= 8 && std::memcmp(data, kSignature, 8) == 0) {
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    try_read(path);
    return 0;
  }
  std::filesystem::copy_file(g_good, path, std::filesystem::copy_options::overwrite_existing);
  {
    hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (f < 0) return 0;
    // Edits of 12 bytes: target, operation, index (2), value selector, 7 value bytes.
    constexpr std::size_t nd = sizeof kDatasets / sizeof kDatasets[0], na = sizeof kAttributes / sizeof kAttributes[0];
    for (std::size_t k = 0; k + 12 <= size && k < 12 * 8; k += 12) {
      const std::uint8_t* e = data + k;
      std::uint8_t raw[8] = {};
      std::memcpy(raw, e + 5, 7);
      const double value = decode_value(e[4], raw);
      const std::uint16_t index = static_cast<std::uint16_t>(e[2] | (e[3] << 8));
      if (e[0] % (nd + na) < nd) edit_dataset(f, kDatasets[e[0] % (nd + na)], e[1], index, value);
      else edit_attribute(f, kAttributes[e[0] % (nd + na) - nd], e[1], value);
    }
    H5Fclose(f);
  }
  try_read(path);
  return 0;
}
