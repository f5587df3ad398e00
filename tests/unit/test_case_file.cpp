// The HDF5 case file: round trip, atomic write, and read_case's validation naming the dataset.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "archdem/case_file.hpp"
#include "archdem/synthetic.hpp"
#include "archdem/types.hpp"
#include "build/bridge_generator.hpp"
#include "build/description.hpp"

using namespace archdem;

namespace {

const std::string kCases = std::string(ARCHDEM_SOURCE_DIR) + "/cases/prestwood";

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("archdem_test_" + std::to_string(getpid()) + "_" + name)).string();
}

CaseSpec default_case() {
  return build::build_case(build::parse_description_file(kCases + "/prestwood-default.toml"));
}

// A written default case, shared by the corruption tests (each corrupts its own copy).
const std::string& good_file() {
  static const std::string path = [] {
    const std::string p = temp_path("good.h5");
    write_case(default_case(), p);
    return p;
  }();
  return path;
}

// Copies the good file and applies `edit` to the copy through the HDF5 C API.
std::string corrupted(const std::string& name, const std::function<void(hid_t)>& edit) {
  const std::string p = temp_path(name);
  std::filesystem::copy_file(good_file(), p, std::filesystem::copy_options::overwrite_existing);
  hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  edit(f);
  H5Fclose(f);
  return p;
}

template <class T>
void replace_dataset(hid_t f, const std::string& name, hid_t type, const std::vector<T>& v, hsize_t cols = 1) {
  if (H5Lexists(f, name.c_str(), H5P_DEFAULT) > 0) H5Ldelete(f, name.c_str(), H5P_DEFAULT);
  const hsize_t dims[2] = {v.size() / cols, cols};
  hid_t s = H5Screate_simple(cols == 1 ? 1 : 2, dims, nullptr);
  hid_t d = H5Dcreate2(f, name.c_str(), type, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (!v.empty()) H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Dclose(d);
  H5Sclose(s);
}

template <class T>
std::vector<T> read_dataset(hid_t f, const std::string& name, hid_t type) {
  hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  hid_t s = H5Dget_space(d);
  std::vector<T> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(s)));
  H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  H5Sclose(s);
  H5Dclose(d);
  return v;
}

// read_case must throw an InputError whose message names `dataset` and contains `what`.
void expect_rejected(const std::string& path, const std::string& dataset, const std::string& what) {
  try {
    read_case(path);
    ADD_FAILURE() << "read_case accepted a bad file (" << dataset << ")";
  } catch (const InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(dataset), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  }
  std::filesystem::remove(path);
}

}  // namespace

TEST(CaseFile, RoundTripGivesTheIdenticalModel) {
  auto desc = build::parse_description_file(kCases + "/prestwood-default.toml");
  desc.field_loads = {1e5, 2.5e5};  // the builder passes them on, the file carries them
  CaseSpec a = build::build_case(desc);
  EXPECT_EQ(a.field_loads, desc.field_loads);
  a.params.zone_formulation = ZoneFormulation::ConstantStrain;  // not the default: the file must carry it
  const std::string p = temp_path("roundtrip.h5");
  write_case(a, p);
  const CaseSpec b = read_case(p);
  std::filesystem::remove(p);
  const Model &ma = a.model, &mb = b.model;
  // Gridpoints: every array (bitwise: doubles are stored as IEEE doubles).
  EXPECT_EQ(ma.gp.gid, mb.gp.gid);
  EXPECT_EQ(ma.gp.x, mb.gp.x);
  EXPECT_EQ(ma.gp.y, mb.gp.y);
  EXPECT_EQ(ma.gp.x0, mb.gp.x0);
  EXPECT_EQ(ma.gp.y0, mb.gp.y0);
  EXPECT_EQ(ma.gp.ux, mb.gp.ux);
  EXPECT_EQ(ma.gp.uy, mb.gp.uy);
  EXPECT_EQ(ma.gp.vx, mb.gp.vx);
  EXPECT_EQ(ma.gp.vy, mb.gp.vy);
  EXPECT_EQ(ma.gp.mass, mb.gp.mass);
  EXPECT_EQ(ma.gp.fx, mb.gp.fx);
  EXPECT_EQ(ma.gp.fy, mb.gp.fy);
  EXPECT_EQ(ma.gp.fx_load, mb.gp.fx_load);
  EXPECT_EQ(ma.gp.fy_load, mb.gp.fy_load);
  EXPECT_EQ(ma.gp.fix, mb.gp.fix);
  EXPECT_EQ(ma.gp.vx_fix, mb.gp.vx_fix);
  EXPECT_EQ(ma.gp.vy_fix, mb.gp.vy_fix);
  EXPECT_EQ(ma.gp.rx, mb.gp.rx);
  EXPECT_EQ(ma.gp.ry, mb.gp.ry);
  EXPECT_EQ(ma.gp.block, mb.gp.block);
  // Zones.
  EXPECT_EQ(ma.zones.gid, mb.zones.gid);
  EXPECT_EQ(ma.zones.gp, mb.zones.gp);
  EXPECT_EQ(ma.zones.material, mb.zones.material);
  EXPECT_EQ(ma.zones.block, mb.zones.block);
  EXPECT_EQ(ma.zones.sxx, mb.zones.sxx);
  EXPECT_EQ(ma.zones.syy, mb.zones.syy);
  EXPECT_EQ(ma.zones.sxy, mb.zones.sxy);
  EXPECT_EQ(ma.zones.szz, mb.zones.szz);
  EXPECT_EQ(ma.zones.state, mb.zones.state);
  EXPECT_EQ(ma.zones.area0, mb.zones.area0);
  // Blocks.
  EXPECT_EQ(ma.blocks.gid, mb.blocks.gid);
  EXPECT_EQ(ma.blocks.kind, mb.blocks.kind);
  EXPECT_EQ(ma.blocks.material, mb.blocks.material);
  EXPECT_EQ(ma.blocks.ring_offset, mb.blocks.ring_offset);
  EXPECT_EQ(ma.blocks.ring_gp, mb.blocks.ring_gp);
  EXPECT_EQ(ma.blocks.zone_offset, mb.blocks.zone_offset);
  EXPECT_EQ(ma.blocks.zone_list, mb.blocks.zone_list);
  EXPECT_EQ(mb.contacts.size(), 0u);
  // Materials and interfaces.
  ASSERT_EQ(ma.zone_materials.size(), mb.zone_materials.size());
  for (std::size_t i = 0; i < ma.zone_materials.size(); ++i) {
    const auto &x = ma.zone_materials[i], &y = mb.zone_materials[i];
    EXPECT_EQ(x.law, y.law);
    EXPECT_EQ(x.density, y.density);
    EXPECT_EQ(x.young, y.young);
    EXPECT_EQ(x.poisson, y.poisson);
    EXPECT_EQ(x.friction_deg, y.friction_deg);
    EXPECT_EQ(x.cohesion, y.cohesion);
    EXPECT_EQ(x.tension, y.tension);
    EXPECT_EQ(x.dilation_deg, y.dilation_deg);
  }
  ASSERT_EQ(ma.joint_materials.size(), mb.joint_materials.size());
  for (std::size_t i = 0; i < ma.joint_materials.size(); ++i) {
    const auto &x = ma.joint_materials[i], &y = mb.joint_materials[i];
    EXPECT_EQ(x.kn, y.kn);
    EXPECT_EQ(x.ks, y.ks);
    EXPECT_EQ(x.friction_deg, y.friction_deg);
    EXPECT_EQ(x.cohesion, y.cohesion);
    EXPECT_EQ(x.tension, y.tension);
    EXPECT_EQ(x.dilation_deg, y.dilation_deg);
    EXPECT_EQ(x.friction_res_deg, y.friction_res_deg);
    EXPECT_EQ(x.cohesion_res, y.cohesion_res);
    EXPECT_EQ(x.tension_res, y.tension_res);
  }
  EXPECT_EQ(ma.interface_joint, mb.interface_joint);
  EXPECT_EQ(ma.gravity_x, mb.gravity_x);
  EXPECT_EQ(ma.gravity_y, mb.gravity_y);
  EXPECT_EQ(ma.width, mb.width);
  EXPECT_EQ(ma.rounding, mb.rounding);
  EXPECT_EQ(ma.name, mb.name);
  // Case: groups (the reader lists them by name), stages, histories, params.
  ASSERT_EQ(a.groups.size(), b.groups.size());
  for (const auto& g : a.groups) {
    ASSERT_NE(b.group(g.name), nullptr) << g.name;
    EXPECT_EQ(g.gp, b.group(g.name)->gp);
  }
  ASSERT_EQ(a.stages.size(), b.stages.size());
  for (std::size_t i = 0; i < a.stages.size(); ++i) {
    const auto &x = a.stages[i], &y = b.stages[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.kind, y.kind);
    EXPECT_EQ(x.ratio_tolerance, y.ratio_tolerance);
    EXPECT_EQ(x.max_steps, y.max_steps);
    EXPECT_EQ(x.load_group, y.load_group);
    EXPECT_EQ(x.velocity_x, y.velocity_x);
    EXPECT_EQ(x.velocity_y, y.velocity_y);
    EXPECT_EQ(x.max_displacement, y.max_displacement);
    EXPECT_EQ(x.load_drop, y.load_drop);
    EXPECT_EQ(x.reset_displacements, y.reset_displacements);
  }
  ASSERT_EQ(a.histories.size(), b.histories.size());
  for (std::size_t i = 0; i < a.histories.size(); ++i) {
    EXPECT_EQ(a.histories[i].name, b.histories[i].name);
    EXPECT_EQ(a.histories[i].kind, b.histories[i].kind);
    EXPECT_EQ(a.histories[i].group, b.histories[i].group);
    EXPECT_EQ(a.histories[i].gridpoint, b.histories[i].gridpoint);
  }
  EXPECT_EQ(a.history_interval, b.history_interval);
  EXPECT_EQ(a.field_interval, b.field_interval);
  EXPECT_EQ(a.field_loads, b.field_loads);
  EXPECT_EQ(a.params.timestep_factor, b.params.timestep_factor);
  EXPECT_EQ(a.params.damping, b.params.damping);
  EXPECT_EQ(a.params.local_damping, b.params.local_damping);
  EXPECT_EQ(a.params.remap_fraction, b.params.remap_fraction);
  EXPECT_EQ(a.params.density_scaling, b.params.density_scaling);
  EXPECT_EQ(a.params.zone_formulation, b.params.zone_formulation);
  EXPECT_EQ(a.params.ratio_interval, b.params.ratio_interval);
}

TEST(CaseFile, FailedWriteLeavesNoFile) {
  // An invalid case is refused before anything is written.
  CaseSpec c = default_case();
  c.model.joint_materials[0].kn = -1.0;
  const std::string p = temp_path("refused.h5");
  EXPECT_THROW(write_case(c, p), InputError);
  EXPECT_FALSE(std::filesystem::exists(p));
  // An unwritable place: neither the file nor its temporary remains.
  const std::string q = temp_path("no_such_dir") + "/case.h5";
  EXPECT_THROW(write_case(default_case(), q), InputError);
  EXPECT_FALSE(std::filesystem::exists(q));
  // Overwriting an existing file replaces it completely.
  write_case(default_case(), p);
  EXPECT_NO_THROW(read_case(p));
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::temp_directory_path()))
    EXPECT_EQ(e.path().string().find(p + ".tmp"), std::string::npos) << e.path();
  std::filesystem::remove(p);
}

TEST(CaseFile, RejectsMissingDataset) {
  expect_rejected(corrupted("missing.h5", [](hid_t f) { H5Ldelete(f, "/zones/material", H5P_DEFAULT); }),
                  "/zones/material", "missing dataset");
  expect_rejected(corrupted("missing_group.h5", [](hid_t f) { H5Ldelete(f, "/params", H5P_DEFAULT); }),
                  "/params", "missing");
}

TEST(CaseFile, RejectsWrongShape) {
  expect_rejected(corrupted("shape.h5",
                            [](hid_t f) {
                              auto gp = read_dataset<int>(f, "/zones/gp", H5T_NATIVE_INT);
                              gp.resize(gp.size() / 3 * 2);
                              replace_dataset(f, "/zones/gp", H5T_NATIVE_INT, gp, 2);
                            }),
                  "/zones/gp", "wrong shape");
  expect_rejected(corrupted("rows.h5",
                            [](hid_t f) {
                              auto x = read_dataset<double>(f, "/gridpoints/x0", H5T_NATIVE_DOUBLE);
                              x.pop_back();
                              replace_dataset(f, "/gridpoints/x0", H5T_NATIVE_DOUBLE, x);
                            }),
                  "/gridpoints/x0", "rows");
}

TEST(CaseFile, RejectsWrongType) {
  expect_rejected(corrupted("type.h5",
                            [](hid_t f) {
                              auto m = read_dataset<int>(f, "/zones/material", H5T_NATIVE_INT);
                              replace_dataset(f, "/zones/material", H5T_NATIVE_DOUBLE, std::vector<double>(m.begin(), m.end()));
                            }),
                  "/zones/material", "wrong type");
}

TEST(CaseFile, RejectsIndexOutOfRange) {
  expect_rejected(corrupted("range.h5",
                            [](hid_t f) {
                              auto gp = read_dataset<int>(f, "/zones/gp", H5T_NATIVE_INT);
                              gp[4] = 1000000;
                              replace_dataset(f, "/zones/gp", H5T_NATIVE_INT, gp, 3);
                            }),
                  "/zones/gp", "refers to gridpoint 1000000");
  expect_rejected(corrupted("material_range.h5",
                            [](hid_t f) {
                              auto m = read_dataset<int>(f, "/zones/material", H5T_NATIVE_INT);
                              m[0] = 7;
                              replace_dataset(f, "/zones/material", H5T_NATIVE_INT, m);
                            }),
                  "/zones/material", "out of range");
}

TEST(CaseFile, RejectsZeroAreaZone) {
  expect_rejected(corrupted("area.h5",
                            [](hid_t f) {
                              auto gp = read_dataset<int>(f, "/zones/gp", H5T_NATIVE_INT);
                              gp[2] = gp[1];  // degenerate triangle
                              replace_dataset(f, "/zones/gp", H5T_NATIVE_INT, gp, 3);
                            }),
                  "/zones/gp", "zero or negative area");
  expect_rejected(corrupted("clockwise_zone.h5",
                            [](hid_t f) {
                              auto gp = read_dataset<int>(f, "/zones/gp", H5T_NATIVE_INT);
                              std::swap(gp[1], gp[2]);  // clockwise
                              replace_dataset(f, "/zones/gp", H5T_NATIVE_INT, gp, 3);
                            }),
                  "/zones/gp", "zero or negative area");
}

TEST(CaseFile, RejectsClockwiseBlockRing) {
  expect_rejected(corrupted("ring.h5",
                            [](hid_t f) {
                              auto off = read_dataset<int>(f, "/blocks/ring_offset", H5T_NATIVE_INT);
                              auto ring = read_dataset<int>(f, "/blocks/ring_gp", H5T_NATIVE_INT);
                              std::reverse(ring.begin() + off[0], ring.begin() + off[1]);
                              replace_dataset(f, "/blocks/ring_gp", H5T_NATIVE_INT, ring);
                            }),
                  "/blocks/ring_gp", "not counter-clockwise");
}

TEST(CaseFile, RejectsBadJointMaterial) {
  auto set_first = [](const std::string& ds, double v) {
    return [ds, v](hid_t f) {
      auto x = read_dataset<double>(f, ds, H5T_NATIVE_DOUBLE);
      x[0] = v;
      replace_dataset(f, ds, H5T_NATIVE_DOUBLE, x);
    };
  };
  expect_rejected(corrupted("kn.h5", set_first("/materials/joint/kn", -1.0)), "/materials/joint/kn", "negative normal stiffness");
  expect_rejected(corrupted("ks.h5", set_first("/materials/joint/ks", 0.0)), "/materials/joint/ks", "zero or negative");
  expect_rejected(corrupted("phi.h5", set_first("/materials/joint/friction", 90.0)), "/materials/joint/friction",
                  "outside [0, 90)");
  expect_rejected(corrupted("young.h5", set_first("/materials/zone/young", 0.0)), "/materials/zone/young", "zero or negative");
}

TEST(CaseFile, RejectsNonFiniteValues) {
  expect_rejected(corrupted("nan.h5",
                            [](hid_t f) {
                              auto x = read_dataset<double>(f, "/gridpoints/x0", H5T_NATIVE_DOUBLE);
                              x[3] = std::numeric_limits<double>::quiet_NaN();
                              replace_dataset(f, "/gridpoints/x0", H5T_NATIVE_DOUBLE, x);
                            }),
                  "/gridpoints/x0", "not finite");
  expect_rejected(corrupted("inf.h5",
                            [](hid_t f) {
                              auto x = read_dataset<double>(f, "/materials/zone/density", H5T_NATIVE_DOUBLE);
                              x[0] = std::numeric_limits<double>::infinity();
                              replace_dataset(f, "/materials/zone/density", H5T_NATIVE_DOUBLE, x);
                            }),
                  "/materials/zone", "not finite");
}

TEST(CaseFile, RejectsWrongVersion) {
  expect_rejected(corrupted("version.h5",
                            [](hid_t f) {
                              hid_t a = H5Aopen(f, "format_version", H5P_DEFAULT);
                              const int v = kCaseFormatVersion + 1;
                              H5Awrite(a, H5T_NATIVE_INT, &v);
                              H5Aclose(a);
                            }),
                  "/@format_version", "format version");
}

TEST(CaseFile, RejectsEmptyModelAndNonHdf5File) {
  const std::string p = corrupted("empty.h5", [](hid_t f) {
    for (const char* ds : {"/gridpoints/gid", "/gridpoints/x0", "/gridpoints/y0", "/gridpoints/vx_fix", "/gridpoints/vy_fix",
                           "/gridpoints/fx_load", "/gridpoints/fy_load"})
      replace_dataset(f, ds, std::string(ds) == "/gridpoints/gid" ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE, std::vector<double>{});
    replace_dataset(f, "/gridpoints/fix", H5T_NATIVE_UINT8, std::vector<std::uint8_t>{});
    replace_dataset(f, "/gridpoints/block", H5T_NATIVE_INT, std::vector<int>{});
  });
  // Zones then refer to gridpoints that do not exist; the first check is the empty model.
  expect_rejected(p, "/gridpoints", "empty model");
  EXPECT_THROW(validate_case(CaseSpec{}), InputError);

  const std::string q = temp_path("text.h5");
  { std::FILE* f = std::fopen(q.c_str(), "w"); std::fputs("not hdf5\n", f); std::fclose(f); }
  expect_rejected(q, q, "not an HDF5 file");
}

TEST(CaseFile, ValidateNamesTheDatasetInMemory) {
  CaseSpec c = default_case();
  c.stages[1].load_group = "nowhere";
  try {
    validate_case(c);
    ADD_FAILURE() << "accepted a stage with an unknown group";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/stages/0001@load_group"), std::string::npos) << e.what();
  }
}

TEST(CaseFile, RejectsOverlappingBlocks) {
  // Move block 1 so that its centroid sits on block 0's: the two blocks overlap by most of their area.
  // The good file itself (blocks touching along shared edges everywhere) is accepted (round trip).
  expect_rejected(corrupted("overlap.h5",
                            [](hid_t f) {
                              auto x = read_dataset<double>(f, "/gridpoints/x0", H5T_NATIVE_DOUBLE);
                              auto y = read_dataset<double>(f, "/gridpoints/y0", H5T_NATIVE_DOUBLE);
                              auto blk = read_dataset<int>(f, "/gridpoints/block", H5T_NATIVE_INT);
                              double c[2][3] = {};
                              for (std::size_t i = 0; i < x.size(); ++i)
                                if (blk[i] == 0 || blk[i] == 1) {
                                  c[blk[i]][0] += x[i];
                                  c[blk[i]][1] += y[i];
                                  c[blk[i]][2] += 1;
                                }
                              const double dx = c[0][0] / c[0][2] - c[1][0] / c[1][2];
                              const double dy = c[0][1] / c[0][2] - c[1][1] / c[1][2];
                              for (std::size_t i = 0; i < x.size(); ++i)
                                if (blk[i] == 1) {
                                  x[i] += dx;
                                  y[i] += dy;
                                }
                              replace_dataset(f, "/gridpoints/x0", H5T_NATIVE_DOUBLE, x);
                              replace_dataset(f, "/gridpoints/y0", H5T_NATIVE_DOUBLE, y);
                            }),
                  "/blocks", "overlap (zones");
}

TEST(CaseFile, OverlapTestSeparatesTouchingFromOverlappingSquares) {
  // Two unit squares side by side (sharing the edge x = 1) are valid; pushed 1 mm into each other
  // they overlap; 1 mm apart they are valid again.
  for (double shift : {0.0, -1e-3, 1e-3}) {
    CaseSpec c = default_case();
    Model& m = c.model;
    m.gp = Gridpoints{};
    m.zones = Zones{};
    m.blocks = Blocks{};
    add_rect_block(m, 0, 0, 1, 1, 2, 2, BlockKind::Voussoir, 0);
    add_rect_block(m, 1 + shift, 0, 2 + shift, 1, 2, 2, BlockKind::Voussoir, 0);
    c.groups.clear();
    c.stages.resize(1);
    c.stages[0].kind = StageKind::Equilibrium;
    c.histories.clear();
    if (shift < 0) {
      try {
        validate_case(c);
        ADD_FAILURE() << "accepted overlapping squares";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("overlap"), std::string::npos) << e.what();
      }
    } else {
      EXPECT_NO_THROW(validate_case(c)) << "shift " << shift;
    }
  }
}

TEST(CaseFile, RejectsExtentsTheFileCannotHold) {
  // Found by fuzz_case_file: a damaged file declaring a huge extent made the reader allocate it.
  // A ring list (any length is valid in itself) declaring 2^40 entries, or 5e6 with no data stored, is refused
  // before any allocation.
  auto declare = [](hsize_t n) {
    return [n](hid_t f) {
      H5Ldelete(f, "/blocks/ring_gp", H5P_DEFAULT);
      hid_t s = H5Screate_simple(1, &n, nullptr);
      hid_t d = H5Dcreate2(f, "/blocks/ring_gp", H5T_NATIVE_INT32, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Dclose(d);
      H5Sclose(s);
    };
  };
  expect_rejected(corrupted("huge.h5", declare(hsize_t(1) << 40)), "/blocks/ring_gp", "more than a case can have");
  expect_rejected(corrupted("unstored.h5", declare(5000000)), "/blocks/ring_gp", "stores only 0 bytes");
}

TEST(CaseFile, FieldLoadsAreOptionalAndValidated) {
  // A case without field loads has no /field_loads dataset (files written before it existed look the
  // same) and reads back with none.
  {
    // The default Prestwood case asks for field loads (the paper's Figure 12): clear them here.
    CaseSpec c = default_case();
    c.field_loads.clear();
    const std::string p = temp_path("no_field_loads.h5");
    write_case(c, p);
    hid_t f = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_EQ(H5Lexists(f, "/field_loads", H5P_DEFAULT), 0);
    H5Fclose(f);
    EXPECT_TRUE(read_case(p).field_loads.empty());
  }
  // An empty dataset also means none.
  {
    const std::string p = corrupted("field_loads_empty.h5", [](hid_t f) {
      replace_dataset(f, "/field_loads", H5T_NATIVE_DOUBLE, std::vector<double>{});
    });
    EXPECT_TRUE(read_case(p).field_loads.empty());
    std::filesystem::remove(p);
  }
  expect_rejected(corrupted("field_loads_negative.h5",
                            [](hid_t f) { replace_dataset(f, "/field_loads", H5T_NATIVE_DOUBLE, std::vector<double>{1e5, -2e5}); }),
                  "/field_loads", "entry 1 must be positive");
  expect_rejected(corrupted("field_loads_order.h5",
                            [](hid_t f) { replace_dataset(f, "/field_loads", H5T_NATIVE_DOUBLE, std::vector<double>{2e5, 1e5}); }),
                  "/field_loads", "strictly increasing");
  expect_rejected(corrupted("field_loads_nan.h5",
                            [](hid_t f) {
                              replace_dataset(f, "/field_loads", H5T_NATIVE_DOUBLE,
                                              std::vector<double>{1e5, std::numeric_limits<double>::quiet_NaN()});
                            }),
                  "/field_loads", "not finite");
  // In memory too: write_case refuses what read_case would.
  CaseSpec c = read_case(good_file());
  c.field_loads = {3e5, 3e5};
  EXPECT_THROW(validate_case(c), InputError);
}
