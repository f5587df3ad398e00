#include "io/checkpoint.hpp"

#include <hdf5.h>

#include <cstdio>
#include <sstream>
#include <type_traits>

namespace archdem {

namespace {

struct H5 {
  hid_t id;
  herr_t (*close)(hid_t);
  ~H5() {
    if (id >= 0) close(id);
  }
};

template <class T>
hid_t h5type() {
  if constexpr (std::is_enum_v<T>) return h5type<std::underlying_type_t<T>>();  // e.g. ContactType: uint8
  else if constexpr (std::is_same_v<T, double>) return H5T_NATIVE_DOUBLE;
  else if constexpr (std::is_same_v<T, std::uint8_t>) return H5T_NATIVE_UINT8;
  else if constexpr (std::is_same_v<T, std::int32_t>) return H5T_NATIVE_INT32;
  else if constexpr (std::is_same_v<T, std::int64_t>) return H5T_NATIVE_INT64;
  else static_assert(sizeof(T) == 0, "checkpoint: no HDF5 type for this field");
}

template <class T>
void put(hid_t f, const std::string& name, const std::vector<T>& v) {
  const hsize_t n = v.size();
  H5 space{H5Screate_simple(1, &n, nullptr), H5Sclose};
  H5 lcpl{H5Pcreate(H5P_LINK_CREATE), H5Pclose};
  H5Pset_create_intermediate_group(lcpl.id, 1);
  H5 d{H5Dcreate2(f, name.c_str(), h5type<T>(), space.id, lcpl.id, H5P_DEFAULT, H5P_DEFAULT), H5Dclose};
  if (d.id < 0 || (n > 0 && H5Dwrite(d.id, h5type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0))
    throw RunError("checkpoint: cannot write " + name);
}

template <class T>
std::vector<T> get(hid_t f, const std::string& name, std::size_t expect, const std::string& file) {
  H5 d{H5Dopen2(f, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (d.id < 0) throw InputError("checkpoint '" + file + "': missing dataset " + name);
  H5 space{H5Dget_space(d.id), H5Sclose};
  const hssize_t n = H5Sget_simple_extent_npoints(space.id);
  if (n < 0 || static_cast<std::size_t>(n) != expect)
    throw InputError("checkpoint '" + file + "': dataset " + name + " has " + std::to_string(n) + " values, expected " +
                     std::to_string(expect));
  std::vector<T> v(expect);
  if (expect > 0 && H5Dread(d.id, h5type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw InputError("checkpoint '" + file + "': cannot read " + name);
  return v;
}

std::size_t length(hid_t f, const std::string& name, const std::string& file) {
  H5 d{H5Dopen2(f, name.c_str(), H5P_DEFAULT), H5Dclose};
  if (d.id < 0) throw InputError("checkpoint '" + file + "': missing dataset " + name);
  H5 space{H5Dget_space(d.id), H5Sclose};
  return static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.id));
}

std::vector<std::int64_t> scalars(const Checkpoint& c) {
  return {kCheckpointFormatVersion, static_cast<std::int64_t>(c.gridpoints), static_cast<std::int64_t>(c.zones),
          static_cast<std::int64_t>(c.blocks), c.stage_index, c.stage_step, c.solver.step, c.solver.remaps,
          static_cast<std::int64_t>(c.contacts.size()), static_cast<std::int64_t>(c.done_stages.size()),
          static_cast<std::int64_t>(c.solver.histories.size())};
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

}  // namespace

void checkpoint_from_model(const Model& m, Checkpoint& ck) {
  ck.gridpoints = m.gp.size();
  ck.zones = m.zones.size();
  ck.blocks = m.blocks.size();
  ck.gp = m.gp;
  ck.zones_state = m.zones;
}

void checkpoint_to_model(const Checkpoint& ck, Model& m) {
  if (ck.gridpoints != m.gp.size() || ck.zones != m.zones.size() || ck.blocks != m.blocks.size())
    throw InputError("checkpoint is for a model of " + std::to_string(ck.gridpoints) + " gridpoints, " +
                     std::to_string(ck.zones) + " zones, " + std::to_string(ck.blocks) + " blocks; the case has " +
                     std::to_string(m.gp.size()) + ", " + std::to_string(m.zones.size()) + ", " +
                     std::to_string(m.blocks.size()));
  for_each_gridpoint_state_member([&](const char*, auto member, FieldRole) { m.gp.*member = ck.gp.*member; });
  for_each_zone_state_member([&](const char*, auto member, FieldRole) { m.zones.*member = ck.zones_state.*member; });
}

namespace {

void write_solver(hid_t h, const SolverState& s) {
  put(h, "/solver/doubles",
      std::vector<double>{s.time, s.dt, s.alpha, s.ratio, s.ke, s.peak_load, s.disp_at_peak, s.drop_since,
                          s.damping_bound[0], s.damping_bound[1], s.load_smooth, s.load_smooth_at, s.peak_raw,
                          s.alpha_cap, s.travel});
  put(h, "/solver/gravity_mass", s.gravity_mass);
  put(h, "/solver/inertial_mass", s.inertial_mass);
  put(h, "/solver/uacc", s.uacc);
  put(h, "/solver/energy", s.energy);
}

// One dataset per history, and their names as one newline-separated text.
void write_histories(hid_t h, const std::vector<History>& histories) {
  std::vector<std::string> names;
  for (std::size_t k = 0; k < histories.size(); ++k) {
    names.push_back(histories[k].name);
    put(h, "/histories/" + std::to_string(k), histories[k].values);
  }
  const std::string hn = joined(names);
  put(h, "/histories/names", std::vector<std::uint8_t>(hn.begin(), hn.end()));
}

// A field visitor that writes each field under `group`, as the type it has in the model.
struct FieldWriter {
  hid_t h;
  std::string group;
  template <class V>
  void operator()(const char* name, const V& v, FieldRole) const {
    put(h, group + name, v);
  }
};

// Stage results as columns; names and stop reasons as one text, two lines per stage.
void write_stage_results(hid_t h, const std::vector<StageResult>& done) {
  std::vector<std::int64_t> st_steps;
  std::vector<std::uint8_t> st_reached;
  std::vector<double> st_ratio;
  std::vector<std::string> st_text;
  for (const auto& r : done) {
    st_steps.push_back(r.steps);
    st_reached.push_back(r.reached ? 1 : 0);
    st_ratio.push_back(r.final_ratio);
    st_text.push_back(r.name);
    st_text.push_back(r.stop_reason);
  }
  put(h, "/stages/steps", st_steps);
  put(h, "/stages/reached", st_reached);
  put(h, "/stages/final_ratio", st_ratio);
  const std::string tx = joined(st_text);
  put(h, "/stages/text", std::vector<std::uint8_t>(tx.begin(), tx.end()));
}

}  // namespace

// Written to a temporary file and renamed, so that a run killed while writing keeps its last checkpoint.
void write_checkpoint(const Checkpoint& ck, const std::string& path) {
  const std::string tmp = path + ".tmp";
  {
    H5 f{H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose};
    if (f.id < 0) throw RunError("cannot create checkpoint '" + tmp + "'");
    const hid_t h = f.id;
    put(h, "/scalars", scalars(ck));
    write_solver(h, ck.solver);
    write_histories(h, ck.solver.histories);
    for_each_gridpoint_state_field(ck.gp, FieldWriter{h, "/gridpoints/"});
    for_each_zone_state_field(ck.zones_state, FieldWriter{h, "/zones/"});
    for_each_contact_field(ck.contacts, FieldWriter{h, "/contacts/"});
    write_stage_results(h, ck.done_stages);
    put(h, "/monitor", ck.monitor);
    if (H5Fflush(h, H5F_SCOPE_GLOBAL) < 0) throw RunError("cannot flush checkpoint '" + tmp + "'");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw RunError("cannot rename '" + tmp + "' to '" + path + "'");
}

namespace {

// The entry counts of /scalars that size the other datasets.
struct CheckpointCounts {
  std::size_t contacts = 0, stages = 0, histories = 0;
};

CheckpointCounts read_scalars(hid_t h, const std::string& path, Checkpoint& ck) {
  const auto sc = get<std::int64_t>(h, "/scalars", 11, path);
  if (sc[0] != kCheckpointFormatVersion)
    throw InputError("checkpoint '" + path + "': format " + std::to_string(sc[0]) + ", expected " +
                     std::to_string(kCheckpointFormatVersion));
  ck.gridpoints = static_cast<std::size_t>(sc[1]);
  ck.zones = static_cast<std::size_t>(sc[2]);
  ck.blocks = static_cast<std::size_t>(sc[3]);
  ck.stage_index = sc[4];
  ck.stage_step = sc[5];
  ck.solver.step = sc[6];
  ck.solver.remaps = sc[7];
  return {static_cast<std::size_t>(sc[8]), static_cast<std::size_t>(sc[9]), static_cast<std::size_t>(sc[10])};
}

void read_solver_doubles(hid_t h, const std::string& path, SolverState& s) {
  // 8 values before the damping-sum bounds were added (then 0: the first step re-sums, exact as well).
  const std::size_t nd = length(h, "/solver/doubles", path);
  // 13 before the damping cap (then 0: no cap, as that run had); 14 before sleeping contacts (then 0,
  // with every contact awake: the forces are the same).
  if (nd != 8 && nd != 10 && nd != 13 && nd != 14 && nd != 15)
    throw InputError("checkpoint '" + path + "': /solver/doubles has " + std::to_string(nd) + " values, expected 15");
  const auto d = get<double>(h, "/solver/doubles", nd, path);
  s.time = d[0]; s.dt = d[1]; s.alpha = d[2]; s.ratio = d[3]; s.ke = d[4]; s.peak_load = d[5]; s.disp_at_peak = d[6]; s.drop_since = d[7];
  if (nd >= 10) s.damping_bound = {d[8], d[9]};
  if (nd >= 13) { s.load_smooth = d[10]; s.load_smooth_at = d[11]; s.peak_raw = d[12]; }
  if (nd >= 14) s.alpha_cap = d[13];
  if (nd >= 15) s.travel = d[14];
}

void read_solver_arrays(hid_t h, const std::string& path, const Checkpoint& ck, SolverState& s) {
  s.gravity_mass = get<double>(h, "/solver/gravity_mass", ck.gridpoints, path);
  s.inertial_mass = get<double>(h, "/solver/inertial_mass", ck.gridpoints, path);
  s.uacc = get<double>(h, "/solver/uacc", ck.blocks, path);
  // Absent in checkpoints written before the energy budget: the budget then starts at the restart.
  if (H5Lexists(h, "/solver/energy", H5P_DEFAULT) > 0)
    s.energy = get<std::int64_t>(h, "/solver/energy", length(h, "/solver/energy", path), path);
}

void read_histories(hid_t h, const std::string& path, std::size_t nh, SolverState& s) {
  const auto hn = get<std::uint8_t>(h, "/histories/names", length(h, "/histories/names", path), path);
  const auto names = split(std::string(hn.begin(), hn.end()));
  if (names.size() != nh) throw InputError("checkpoint '" + path + "': history names do not match");
  for (std::size_t k = 0; k < nh; ++k) {
    const std::string ds = "/histories/" + std::to_string(k);
    s.histories.push_back({names[k], get<double>(h, ds, length(h, ds, path), path)});
  }
}

// A field visitor that reads each field of `group` (n entries) as the type it has in the model (the
// type it was written with).
struct FieldReader {
  hid_t h;
  const std::string& path;
  std::string group;
  std::size_t n;
  template <class V>
  void operator()(const char* name, V& v, FieldRole) const {
    using T = typename V::value_type;
    // Written before contacts could sleep: none asleep.
    if (group == "/contacts/" && std::string(name) == "wake" && H5Lexists(h, (group + name).c_str(), H5P_DEFAULT) <= 0) {
      v.assign(n, T{});
      return;
    }
    v = get<T>(h, group + name, n, path);
  }
};

void check_contact_indices(const Checkpoint& ck, const std::string& path) {
  const Contacts& c = ck.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    for (Index g : {c.corner[i], c.e0[i], c.e1[i]})
      if (g < 0 || static_cast<std::size_t>(g) >= ck.gridpoints)
        throw InputError("checkpoint '" + path + "': contact gridpoint out of range");
    for (Index b : {c.block_a[i], c.block_b[i]})
      if (b < 0 || static_cast<std::size_t>(b) >= ck.blocks) throw InputError("checkpoint '" + path + "': contact block out of range");
  }
}

std::vector<StageResult> read_stage_results(hid_t h, const std::string& path, std::size_t ns) {
  const auto st_steps = get<std::int64_t>(h, "/stages/steps", ns, path);
  const auto st_reached = get<std::uint8_t>(h, "/stages/reached", ns, path);
  const auto st_ratio = get<double>(h, "/stages/final_ratio", ns, path);
  const auto tx = get<std::uint8_t>(h, "/stages/text", length(h, "/stages/text", path), path);
  const auto text = split(std::string(tx.begin(), tx.end()));
  std::vector<StageResult> out;
  for (std::size_t k = 0; k < ns; ++k) {
    StageResult r;
    r.steps = st_steps[k];
    r.reached = st_reached[k] != 0;
    r.final_ratio = st_ratio[k];
    if (2 * k + 1 < text.size()) {
      r.name = text[2 * k];
      r.stop_reason = text[2 * k + 1];
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace

// Read in this order, which decides which error a damaged file reports first.
Checkpoint read_checkpoint(const std::string& path) {
  H5 f{H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (f.id < 0) throw InputError("cannot open checkpoint '" + path + "'");
  const hid_t h = f.id;
  Checkpoint ck;
  const CheckpointCounts n = read_scalars(h, path, ck);
  read_solver_doubles(h, path, ck.solver);
  read_solver_arrays(h, path, ck, ck.solver);
  read_histories(h, path, n.histories, ck.solver);
  ck.gp.resize(ck.gridpoints);
  for_each_gridpoint_state_field(ck.gp, FieldReader{h, path, "/gridpoints/", ck.gridpoints});
  for_each_zone_state_field(ck.zones_state, FieldReader{h, path, "/zones/", ck.zones});
  for_each_contact_field(ck.contacts, FieldReader{h, path, "/contacts/", n.contacts});
  check_contact_indices(ck, path);
  ck.done_stages = read_stage_results(h, path, n.stages);
  if (H5Lexists(h, "/monitor", H5P_DEFAULT) > 0) ck.monitor = get<double>(h, "/monitor", length(h, "/monitor", path), path);
  return ck;
}

}  // namespace archdem
