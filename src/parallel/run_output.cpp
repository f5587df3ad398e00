#include "parallel/run_output.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "archdem/solver.hpp"
#include "io/results_writer.hpp"
#include "parallel/loading_monitor.hpp"
#include "parallel/decomposition.hpp"
#include "parallel/mpi_communicator.hpp"

namespace archdem {

RunCounts count_run(const Decomposition& d, MpiCommunicator& comm) {
  Decomposition& dd = const_cast<Decomposition&>(d);
  const Model& m = dd.local().model;
  // n[0..2]: all contacts, cracked, slipped; n[3..11] the same for each region; then cracked and
  // slipped per interface kind.
  constexpr int kByKind = 12;
  std::int64_t n[kByKind + 2 * kInterfaceKinds] = {};
  for (Index i : d.reported_contacts()) {
    const BlockKind ka = m.blocks.kind[m.contacts.block_a[i]], kb = m.blocks.kind[m.contacts.block_b[i]];
    const int r = 3 + 3 * static_cast<int>(contact_region(ka, kb));
    const int k = static_cast<int>(interface_kind(ka, kb));
    for (int o : {0, r}) {
      ++n[o];
      if (m.contacts.state[i] & kContactTension) ++n[o + 1];
      if (m.contacts.state[i] & kContactSlipPast) ++n[o + 2];
    }
    if (m.contacts.state[i] & kContactTension) ++n[kByKind + k];
    if (m.contacts.state[i] & kContactSlipPast) ++n[kByKind + kInterfaceKinds + k];
  }
  comm.sum(n);
  double umax = 0;
  for (Index i : d.reported_gridpoints()) umax = std::max(umax, std::hypot(m.gp.ux[i], m.gp.uy[i]));
  comm.max(std::span<double>(&umax, 1));
  RunCounts out{n[0], n[1], n[2], umax};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) out.region[r][k] = n[3 + 3 * r + k];
  for (int k = 0; k < kInterfaceKinds; ++k) {
    out.cracked_by_interface[k] = n[kByKind + k];
    out.slipped_by_interface[k] = n[kByKind + kInterfaceKinds + k];
  }
  return out;
}

void write_mesh(ResultsWriter& w, Decomposition& d) {
  const Model& m = d.local().model;
  std::vector<GlobalId> gid;
  std::vector<std::int64_t> conn;
  for (Index e : d.reported_zones()) {
    gid.push_back(m.zones.gid[e]);
    for (Index g : m.zones.gp[e]) conn.push_back(m.gp.gid[g]);
  }
  w.write_table("/mesh/zones", d.global_zones(), 3, gid, conn);
  gid.clear();
  std::vector<double> x0, y0;
  for (Index i : d.reported_gridpoints()) {
    gid.push_back(m.gp.gid[i]);
    x0.push_back(m.gp.x0[i]);
    y0.push_back(m.gp.y0[i]);
  }
  w.write_field("/mesh/x0", d.global_gridpoints(), gid, x0);
  w.write_field("/mesh/y0", d.global_gridpoints(), gid, y0);
  // Static topology for post-processing (archdem-report draws blocks and classifies contacts):
  // the block of every gridpoint and zone, and the kind of every block. Rank 0 holds the global
  // topology and writes all of it; the other ranks take part in the collective writes with nothing.
  const Model& gm = d.global().model;
  const bool root = w.rank() == 0;
  auto all_ids = [&](std::size_t n) {
    std::vector<GlobalId> ids;
    if (root)
      for (std::size_t i = 0; i < n; ++i) ids.push_back(static_cast<GlobalId>(i));
    return ids;
  };
  auto as_int64 = [&](const auto& src) {
    std::vector<std::int64_t> v;
    if (root)
      for (const auto& x : src) v.push_back(static_cast<std::int64_t>(x));
    return v;
  };
  w.write_field("/mesh/gp_block", gm.gp.size(), all_ids(gm.gp.size()), as_int64(gm.gp.block));
  w.write_field("/mesh/zone_block", gm.zones.size(), all_ids(gm.zones.size()), as_int64(gm.zones.block));
  w.write_field("/mesh/block_kind", gm.blocks.size(), all_ids(gm.blocks.size()), as_int64(gm.blocks.kind));
}

void write_fields(ResultsWriter& w, Decomposition& d, MpiCommunicator& comm, const std::string& group,
                  const Solver& s) {
  const Model& m = d.local().model;
  {
    const auto idx = d.reported_gridpoints();
    std::vector<GlobalId> gid;
    for (Index i : idx) gid.push_back(m.gp.gid[i]);
    const std::size_t n = d.global_gridpoints();
    auto put = [&](const char* name, const std::vector<double>& src) {
      std::vector<double> v;
      v.reserve(idx.size());
      for (Index i : idx) v.push_back(src[i]);
      w.write_field(group + "/gridpoints/" + name, n, gid, v);
    };
    put("x", m.gp.x); put("y", m.gp.y); put("ux", m.gp.ux); put("uy", m.gp.uy); put("vx", m.gp.vx); put("vy", m.gp.vy);
  }
  {
    const auto idx = d.reported_zones();
    std::vector<GlobalId> gid;
    for (Index e : idx) gid.push_back(m.zones.gid[e]);
    const std::size_t n = d.global_zones();
    auto put = [&](const char* name, const std::vector<double>& src) {
      std::vector<double> v;
      for (Index e : idx) v.push_back(src[e]);
      w.write_field(group + "/zones/" + name, n, gid, v);
    };
    put("sxx", m.zones.sxx); put("syy", m.zones.syy); put("sxy", m.zones.sxy); put("szz", m.zones.szz);
    std::vector<std::uint8_t> st;
    for (Index e : idx) st.push_back(m.zones.state[e]);
    w.write_field(group + "/zones/state", n, gid, st);
  }
  {
    // Contacts have no fixed ids: their place is their rank in the global key order.
    const auto idx = d.reported_contacts();
    std::vector<std::int64_t> keys;
    for (Index i : idx) {
      keys.push_back(m.gp.gid[m.contacts.corner[i]]);
      keys.push_back(m.blocks.gid[m.contacts.block_b[i]]);
    }
    const auto all = comm.allgatherv(std::span<const std::int64_t>(keys));
    std::vector<std::pair<std::int64_t, std::int64_t>> sorted;
    for (std::size_t k = 0; k + 1 < all.size(); k += 2) sorted.emplace_back(all[k], all[k + 1]);
    std::sort(sorted.begin(), sorted.end());
    std::vector<GlobalId> pos;
    for (std::size_t k = 0; k < idx.size(); ++k)
      pos.push_back(std::lower_bound(sorted.begin(), sorted.end(), std::make_pair(keys[2 * k], keys[2 * k + 1])) -
                    sorted.begin());
    const std::size_t n = sorted.size();
    const Contacts& c = m.contacts;
    auto put = [&](const char* name, auto get) {
      std::vector<double> v;
      for (Index i : idx) v.push_back(get(i));
      w.write_field(group + "/contacts/" + name, n, pos, v);
    };
    put("corner", [&](Index i) { return static_cast<double>(m.gp.gid[c.corner[i]]); });
    put("block_b", [&](Index i) { return static_cast<double>(m.blocks.gid[c.block_b[i]]); });
    put("fn", [&](Index i) { return c.fn[i]; });
    put("fs", [&](Index i) { return c.fs[i]; });
    put("us", [&](Index i) { return c.us[i]; });
    put("gap", [&](Index i) { return c.gap[i]; });
    put("nx", [&](Index i) { return c.nx[i]; });
    put("ny", [&](Index i) { return c.ny[i]; });
    std::vector<std::uint8_t> st;
    for (Index i : idx) st.push_back(c.state[i]);
    w.write_field(group + "/contacts/state", n, pos, st);
  }
  w.set_attribute(group, "step", static_cast<double>(s.steps()));
  w.set_attribute(group, "time", s.time());
}

std::vector<std::size_t> crossed_field_loads(const std::vector<double>& loads, double peak_before, double peak_now) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < loads.size(); ++i)
    if (peak_before < loads[i] && loads[i] <= peak_now) out.push_back(i);
  return out;
}

std::string field_load_group(double load) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "/fields/load_%.6gkN", load * 1e-3);
  return buf;
}

}  // namespace archdem
