#include "parallel/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#include "archdem/contact_detection.hpp"
#include "parallel/mpi_communicator.hpp"

namespace archdem {

namespace {

double box_distance(double axmin, double axmax, double aymin, double aymax, double bxmin, double bxmax,
                    double bymin, double bymax) {
  const double dx = std::max(0.0, std::max(axmin - bxmax, bxmin - axmax));
  const double dy = std::max(0.0, std::max(aymin - bymax, bymin - aymax));
  return std::hypot(dx, dy);
}

// Copies contact `i` of `from` to position `k` of `to`, mapping gridpoints and blocks.
template <class MapGp, class MapBlock>
void copy_contact(const Contacts& from, std::size_t i, Contacts& to, std::size_t k, MapGp gp, MapBlock blk) {
  for_each_contact_member([&](const char*, auto member, FieldRole role) {
    const auto v = (from.*member)[i];
    if constexpr (std::is_same_v<std::decay_t<decltype(v)>, Index>)
      (to.*member)[k] = role == FieldRole::Gridpoint ? gp(v) : role == FieldRole::Block ? blk(v) : v;
    else
      (to.*member)[k] = v;
  });
}

// Field values travel as doubles in the gathers: exact for the integer fields (indices, gids, bits and
// enums are far below 2^53).
template <class T>
double to_double(T v) {
  if constexpr (std::is_enum_v<T>)
    return static_cast<double>(static_cast<std::underlying_type_t<T>>(v));
  else
    return static_cast<double>(v);
}
template <class T>
void set_from_double(T& out, double v) {
  if constexpr (std::is_enum_v<T>)
    out = static_cast<T>(static_cast<std::underlying_type_t<T>>(v));
  else
    out = static_cast<T>(v);
}

// Blocks B with rings up to this size keep a contact on every rank that owns any of B's ring
// gridpoints: for them the facing edge is cheap to hold whole, and update_contact_geometry searches
// small rings (<= 5) whole every step.
constexpr Index kWholeRing = 16;

void check_gid_is_index(const Model& g) {
  for (std::size_t i = 0; i < g.gp.size(); ++i)
    if (g.gp.gid[i] != static_cast<GlobalId>(i))
      throw InputError("decomposition: gridpoint " + std::to_string(i) + " has gid " + std::to_string(g.gp.gid[i]) +
                       " (the global case must have gid == index)");
  for (std::size_t i = 0; i < g.zones.size(); ++i)
    if (g.zones.gid[i] != static_cast<GlobalId>(i))
      throw InputError("decomposition: zone " + std::to_string(i) + " has gid != index");
  for (std::size_t i = 0; i < g.blocks.size(); ++i)
    if (g.blocks.gid[i] != static_cast<GlobalId>(i))
      throw InputError("decomposition: block " + std::to_string(i) + " has gid != index");
}

// The rank that reports each zone: the owner of its lowest-gid gridpoint.
std::vector<int> zone_reporters(const Model& g, const std::vector<int>& gp_owner) {
  std::vector<int> reporter(g.zones.size());
  for (std::size_t e = 0; e < g.zones.size(); ++e) {
    const auto& z = g.zones.gp[e];
    reporter[e] = gp_owner[*std::min_element(z.begin(), z.end())];
  }
  return reporter;
}

// The rank that reports each block: the owner of its ring's first gridpoint.
std::vector<int> block_reporters(const Model& g, const std::vector<int>& gp_owner) {
  std::vector<int> reporter(g.blocks.size(), 0);
  for (std::size_t b = 0; b < g.blocks.size(); ++b) {
    if (g.blocks.ring_size(static_cast<Index>(b)) < 3)
      throw InputError("block " + std::to_string(b) + " has a boundary ring of fewer than 3 gridpoints");
    reporter[b] = gp_owner[g.blocks.ring_gp[g.blocks.ring_offset[b]]];
  }
  return reporter;
}

// The state of the owned gridpoints into g (by gid), and the per-gridpoint `arrays` as global arrays.
std::vector<std::vector<double>> gather_gridpoints(MpiCommunicator& comm, const Model& m, const std::vector<std::uint8_t>& owned,
                                                   std::span<const std::vector<double>* const> arrays, Gridpoints& g) {
  const std::size_t na = arrays.size();
  std::size_t nstate = 0;
  for_each_gridpoint_state_member([&](const char*, auto, FieldRole) { ++nstate; });
  const std::size_t gfields = 1 + nstate + na;
  std::vector<double> buf;
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    if (!owned[i]) continue;
    const Gridpoints& p = m.gp;
    buf.push_back(static_cast<double>(p.gid[i]));
    for_each_gridpoint_state_field(p, [&](const char*, const auto& v, FieldRole) { buf.push_back(to_double(v[i])); });
    for (std::size_t a = 0; a < na; ++a) buf.push_back((*arrays[a])[i]);
  }
  const auto all = comm.allgatherv(std::span<const double>(buf));
  std::vector<std::vector<double>> out(na, std::vector<double>(g.size(), 0.0));
  for (std::size_t k = 0; k + gfields <= all.size(); k += gfields) {
    const double* r = &all[k];
    const auto i = static_cast<std::size_t>(r[0]);
    std::size_t f = 1;
    for_each_gridpoint_state_field(g, [&](const char*, auto& v, FieldRole) { set_from_double(v[i], r[f++]); });
    for (std::size_t a = 0; a < na; ++a) out[a][i] = r[1 + nstate + a];
  }
  return out;
}

// The state of the `reported` zones into g (by gid).
void gather_zones(MpiCommunicator& comm, const Zones& z, const std::vector<Index>& reported, Zones& g) {
  std::vector<double> buf;
  for (Index e : reported) {
    buf.push_back(static_cast<double>(z.gid[e]));
    for_each_zone_state_field(z, [&](const char*, const auto& v, FieldRole) { buf.push_back(to_double(v[e])); });
  }
  const auto all = comm.allgatherv(std::span<const double>(buf));
  std::size_t zfields = 1;
  for_each_zone_state_member([&](const char*, auto, FieldRole) { ++zfields; });
  for (std::size_t k = 0; k + zfields <= all.size(); k += zfields) {
    const auto e = static_cast<std::size_t>(all[k]);
    std::size_t f = k + 1;
    for_each_zone_state_field(g, [&](const char*, auto& v, FieldRole) { set_from_double(v[e], all[f++]); });
  }
}

// Block arrays, by the block's reporting rank (every holder has the same values), as global arrays.
std::vector<std::vector<double>> gather_block_arrays(MpiCommunicator& comm, const Blocks& blocks, const std::vector<int>& reporter,
                                                     std::span<const std::vector<double>* const> barrays, std::size_t nglobal) {
  const std::size_t nba = barrays.size();
  std::vector<double> buf;
  for (std::size_t b = 0; b < blocks.size(); ++b)
    if (reporter[blocks.gid[b]] == comm.rank()) {
      buf.push_back(static_cast<double>(blocks.gid[b]));
      for (std::size_t a = 0; a < nba; ++a) buf.push_back((*barrays[a])[b]);
    }
  const auto all = comm.allgatherv(std::span<const double>(buf));
  std::vector<std::vector<double>> out(nba, std::vector<double>(nglobal, 0.0));
  for (std::size_t k = 0; k + 1 + nba <= all.size(); k += 1 + nba)
    for (std::size_t a = 0; a < nba; ++a) out[a][static_cast<std::size_t>(all[k])] = all[k + 1 + a];
  return out;
}

// The `reported` contacts of every rank with global ids (= global indices), in rank order.
Contacts gather_contacts(MpiCommunicator& comm, const Model& m, const std::vector<Index>& reported) {
  std::vector<double> buf;
  const Contacts& c = m.contacts;
  for (Index i : reported)
    for_each_contact_field(c, [&](const char*, const auto& v, FieldRole role) {
      if constexpr (std::is_same_v<typename std::decay_t<decltype(v)>::value_type, Index>)
        buf.push_back(static_cast<double>(role == FieldRole::Gridpoint ? m.gp.gid[v[i]]
                                          : role == FieldRole::Block   ? m.blocks.gid[v[i]]
                                                                       : v[i]));
      else
        buf.push_back(to_double(v[i]));
    });
  const auto all = comm.allgatherv(std::span<const double>(buf));
  constexpr std::size_t nfields = contact_field_count();
  const std::size_t nc = all.size() / nfields;
  Contacts gathered;
  gathered.resize(nc);
  for (std::size_t k = 0; k < nc; ++k) {
    const double* r = &all[k * nfields];
    for_each_contact_field(gathered, [&](const char*, auto& v, FieldRole) { set_from_double(v[k], *r++); });
  }
  return gathered;
}

// The contacts in a rank-independent order: by the persistence key (corner, block B).
Contacts in_key_order(const Contacts& gathered) {
  const std::size_t nc = gathered.size();
  std::vector<std::size_t> order(nc);
  for (std::size_t k = 0; k < nc; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::tie(gathered.corner[a], gathered.block_b[a]) < std::tie(gathered.corner[b], gathered.block_b[b]);
  });
  Contacts sorted;
  sorted.resize(nc);
  for (std::size_t k = 0; k < nc; ++k)
    copy_contact(gathered, order[k], sorted, k, [](Index v) { return v; }, [](Index v) { return v; });
  return sorted;
}

// The global entities a rank holds (1 = held), and their local indices (-1: not held).
struct HeldSet {
  std::vector<std::uint8_t> block, zone, gp;
};
struct LocalIndex {
  std::vector<Index> gp, block, zone;
  Index gridpoints = 0, blocks = 0, zones = 0;
};

// Blocks with a gridpoint owned by rank `me`, and those within `reach` of them.
template <class Box>
std::vector<std::uint8_t> held_blocks(const Model& g, const std::vector<int>& gp_owner, int me, const std::vector<Box>& boxes,
                                      double reach) {
  const std::size_t nb = g.blocks.size();
  std::vector<std::uint8_t> has_owned(nb, 0), held(nb, 0);
  for (std::size_t i = 0; i < g.gp.size(); ++i)
    if (gp_owner[i] == me) has_owned[g.gp.block[i]] = 1;
  for (std::size_t a = 0; a < nb; ++a) {
    if (!has_owned[a]) continue;
    held[a] = 1;
    const Box& A = boxes[a];
    for (std::size_t b = 0; b < nb; ++b)
      if (!held[b] && box_distance(A.xmin, A.xmax, A.ymin, A.ymax, boxes[b].xmin, boxes[b].xmax, boxes[b].ymin,
                                   boxes[b].ymax) <= reach)
        held[b] = 1;
  }
  return held;
}

// Every gridpoint of the held zones is held.
void hold_zone_gridpoints(const Model& g, HeldSet& h) {
  for (std::size_t e = 0; e < g.zones.size(); ++e)
    if (h.zone[e])
      for (Index v : g.zones.gp[e]) h.gp[v] = 1;
}

// Zones touching an owned gridpoint (and under the nodal-mixed formulation a second layer), and the
// gridpoints of those zones and of the rings of the held blocks.
void hold_zones_and_gridpoints(const Model& g, const std::vector<int>& gp_owner, int me, bool nodal_mixed, HeldSet& h) {
  const std::size_t nz = g.zones.size();
  h.zone.assign(nz, 0);
  h.gp.assign(g.gp.size(), 0);
  for (std::size_t e = 0; e < nz; ++e)
    for (Index v : g.zones.gp[e])
      if (gp_owner[v] == me) h.zone[e] = 1;
  hold_zone_gridpoints(g, h);
  if (nodal_mixed) {
    // Second layer: every zone around a gridpoint of a first-layer zone, so that the nodal volumetric
    // strain of each of those gridpoints sums all its zones, in gid order, as on one rank. The second
    // layer's own forces land only on ghosts (which the halo overwrites), so no exchange is needed.
    const std::vector<std::uint8_t> first = h.gp;
    for (std::size_t e = 0; e < nz; ++e)
      if (!h.zone[e])
        for (Index v : g.zones.gp[e])
          if (first[v]) h.zone[e] = 1;
    hold_zone_gridpoints(g, h);
  }
  for (std::size_t b = 0; b < g.blocks.size(); ++b)
    if (h.block[b])
      for (Index k = g.blocks.ring_offset[b]; k < g.blocks.ring_offset[b + 1]; ++k) h.gp[g.blocks.ring_gp[k]] = 1;
}

// Held entities numbered in global order.
std::vector<Index> number_held(const std::vector<std::uint8_t>& held, Index& count) {
  std::vector<Index> local(held.size(), -1);
  count = 0;
  for (std::size_t i = 0; i < held.size(); ++i)
    if (held[i]) local[i] = count++;
  return local;
}

LocalIndex local_indices(const HeldSet& h) {
  LocalIndex idx;
  idx.gp = number_held(h.gp, idx.gridpoints);
  idx.block = number_held(h.block, idx.blocks);
  idx.zone = number_held(h.zone, idx.zones);
  return idx;
}

// A model with the global model's materials and constants, and no entities.
Model model_constants(const Model& g) {
  Model m;
  m.zone_materials = g.zone_materials;
  m.joint_materials = g.joint_materials;
  m.interface_joint = g.interface_joint;
  m.gravity_x = g.gravity_x;
  m.gravity_y = g.gravity_y;
  m.width = g.width;
  m.rounding = g.rounding;
  m.name = g.name;
  return m;
}

// The held gridpoints with their state; owner[l]: rank owning local gridpoint l.
void copy_gridpoints(const Gridpoints& g, const LocalIndex& idx, const std::vector<int>& gp_owner, Gridpoints& p,
                     std::vector<int>& owner) {
  p.resize(static_cast<std::size_t>(idx.gridpoints));
  owner.assign(static_cast<std::size_t>(idx.gridpoints), 0);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const Index l = idx.gp[i];
    if (l < 0) continue;
    p.gid[l] = g.gid[i];
    p.x[l] = g.x[i]; p.y[l] = g.y[i];
    p.x0[l] = g.x0[i]; p.y0[l] = g.y0[i];
    p.ux[l] = g.ux[i]; p.uy[l] = g.uy[i];
    p.vx[l] = g.vx[i]; p.vy[l] = g.vy[i];
    p.mass[l] = g.mass[i];
    p.fx[l] = g.fx[i]; p.fy[l] = g.fy[i];
    p.fx_load[l] = g.fx_load[i]; p.fy_load[l] = g.fy_load[i];
    p.fix[l] = g.fix[i];
    p.vx_fix[l] = g.vx_fix[i]; p.vy_fix[l] = g.vy_fix[i];
    p.rx[l] = g.rx[i]; p.ry[l] = g.ry[i];
    p.block[l] = idx.block[g.block[i]];
    owner[l] = gp_owner[i];
  }
}

void copy_zones(const Zones& g, const LocalIndex& idx, Zones& z) {
  z.resize(static_cast<std::size_t>(idx.zones));
  for (std::size_t e = 0; e < g.size(); ++e) {
    const Index l = idx.zone[e];
    if (l < 0) continue;
    z.gid[l] = g.gid[e];
    for (int k = 0; k < 3; ++k) z.gp[l][k] = idx.gp[g.gp[e][k]];
    z.material[l] = g.material[e];
    z.block[l] = idx.block[g.block[e]];
    z.sxx[l] = g.sxx[e]; z.syy[l] = g.syy[e]; z.sxy[l] = g.sxy[e]; z.szz[l] = g.szz[e];
    z.state[l] = g.state[e];
    z.area0[l] = g.area0[e];
  }
}

// The held blocks with their rings and held zones; ring_pos[l]: position of local gridpoint l in its
// block's ring, or -1.
void copy_blocks(const Blocks& g, const LocalIndex& idx, Blocks& B, std::vector<Index>& ring_pos) {
  ring_pos.assign(static_cast<std::size_t>(idx.gridpoints), -1);
  B.ring_offset.push_back(0);
  B.zone_offset.push_back(0);
  for (std::size_t b = 0; b < g.size(); ++b) {
    if (idx.block[b] < 0) continue;
    B.gid.push_back(g.gid[b]);
    B.kind.push_back(g.kind[b]);
    B.material.push_back(g.material[b]);
    for (Index k = g.ring_offset[b]; k < g.ring_offset[b + 1]; ++k) {
      const Index l = idx.gp[g.ring_gp[k]];
      ring_pos[l] = static_cast<Index>(B.ring_gp.size()) - B.ring_offset.back();
      B.ring_gp.push_back(l);
    }
    B.ring_offset.push_back(static_cast<Index>(B.ring_gp.size()));
    for (Index k = g.zone_offset[b]; k < g.zone_offset[b + 1]; ++k)
      if (idx.zone[g.zone_list[k]] >= 0) B.zone_list.push_back(idx.zone[g.zone_list[k]]);
    B.zone_offset.push_back(static_cast<Index>(B.zone_list.size()));
  }
  // Inverse ring map (normally built by detect_contacts; a restart steps before any detection).
  B.ring_pos.assign(static_cast<std::size_t>(idx.gridpoints), -1);
  for (std::size_t k = 0; k < B.ring_gp.size(); ++k) B.ring_pos[B.ring_gp[k]] = static_cast<Index>(k);
}

// Carried contacts (state of the contacts before a rebuild): those whose gridpoints are all local.
void carry_contacts(const Contacts& carry, const LocalIndex& idx, Contacts& out) {
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < carry.size(); ++i)
    if (idx.gp[carry.corner[i]] >= 0 && idx.gp[carry.e0[i]] >= 0 && idx.gp[carry.e1[i]] >= 0 &&
        idx.block[carry.block_a[i]] >= 0 && idx.block[carry.block_b[i]] >= 0)
      keep.push_back(i);
  out.resize(keep.size());
  for (std::size_t k = 0; k < keep.size(); ++k)
    copy_contact(carry, keep[k], out, k, [&](Index v) { return idx.gp[v]; }, [&](Index v) { return idx.block[v]; });
}

// The local gridpoints of a group (entries out of range are dropped; validate_case refuses them).
std::vector<Index> local_group(const std::vector<Index>& global_gp, const std::vector<Index>& gp_local) {
  std::vector<Index> l;
  for (Index v : global_gp)
    if (v >= 0 && static_cast<std::size_t>(v) < gp_local.size() && gp_local[v] >= 0) l.push_back(gp_local[v]);
  return l;
}

// The local case, assigned member by member: the solver holds references into it.
void assign_local_case(const CaseSpec& global, Model&& m, const std::vector<Index>& gp_local, CaseSpec& local) {
  local.model = std::move(m);
  local.params = global.params;
  local.stages = global.stages;
  local.history_interval = global.history_interval;
  local.field_interval = global.field_interval;
  local.field_loads = global.field_loads;
  if (local.groups.size() != global.groups.size()) local.groups.resize(global.groups.size());
  for (std::size_t k = 0; k < global.groups.size(); ++k) {
    local.groups[k].name = global.groups[k].name;
    local.groups[k].gp = local_group(global.groups[k].gp, gp_local);
  }
  local.histories = global.histories;
  for (auto& h : local.histories)
    if (h.gridpoint >= 0) h.gridpoint = static_cast<std::size_t>(h.gridpoint) < gp_local.size() ? gp_local[h.gridpoint] : -1;
}

}  // namespace

Decomposition::Decomposition(const CaseSpec& global, MpiCommunicator& comm, std::ostream* log,
                             DecompositionOptions opt, const Contacts* carry)
    : global_(global), comm_(comm), opt_(opt) {
  const Model& g = global_.model;
  check_gid_is_index(g);
  global_.model.contacts.clear();  // contacts come from detection on the local models

  const int np = comm_.size();
  part_.parts = np;
  std::vector<std::int32_t> zone_part(g.zones.size(), 0);
  if (np > 1) {
    // Rank 0 partitions (after the initial detection, for the contact edges) and broadcasts.
    bool failed = false;
    std::string what;
    if (comm_.rank() == 0) {
      try {
        if (!opt_.zone_part.empty()) {
          if (opt_.zone_part.size() != g.zones.size()) throw InputError("imposed partition: one rank per zone");
          for (int r : opt_.zone_part)
            if (r < 0 || r >= np) throw InputError("imposed partition: rank out of range");
          part_.zone_part = opt_.zone_part;
        } else {
          Model m = g;
          detect_contacts(m, true);
          part_ = partition_model(m, np);
        }
        std::copy(part_.zone_part.begin(), part_.zone_part.end(), zone_part.begin());
      } catch (const std::exception& e) {
        failed = true;
        what = e.what();
      }
    }
    if (comm_.any(failed)) throw InputError(comm_.rank() == 0 ? what : "partition failed on rank 0");
    comm_.broadcast(zone_part);
    std::vector<std::int32_t> stats{static_cast<std::int32_t>(part_.edge_cut),
                                    static_cast<std::int32_t>(std::lround(part_.imbalance * 1e6))};
    comm_.broadcast(stats);
    part_.edge_cut = stats[0];
    part_.imbalance = stats[1] * 1e-6;
    part_.zone_part.assign(zone_part.begin(), zone_part.end());
    part_.gp_owner = gridpoint_owners(g, part_.zone_part);
  } else {
    part_.zone_part.assign(g.zones.size(), 0);
    part_.gp_owner.assign(g.gp.size(), 0);
  }
  for (std::size_t i = 0; i < g.gp.size(); ++i)
    if (part_.gp_owner[i] < 0)
      throw InputError("gridpoint " + std::to_string(i) + " belongs to no zone");
  zone_reporter_ = zone_reporters(g, part_.gp_owner);
  block_reporter_ = block_reporters(g, part_.gp_owner);

  build_local(carry ? *carry : Contacts{});

  {  // collective on every rank, printed where a log is given
    double counts[3] = {static_cast<double>(local_.model.zones.size()), static_cast<double>(halo_.ghosts()),
                        static_cast<double>(local_.model.blocks.size())};
    comm_.max(counts);
    if (log && comm_.rank() == 0)
      *log << "partition: " << np << " rank(s), " << g.zones.size() << " zones, " << g.gp.size()
           << " gridpoints, edge cut " << part_.edge_cut << ", load imbalance " << part_.imbalance
           << "; per rank at most " << counts[0] << " zones (owned + ghost), " << counts[1] << " ghost gridpoints, "
           << counts[2] << " blocks held\n";
  }
}

Decomposition::~Decomposition() = default;

SolverHooks Decomposition::hooks() {
  SolverHooks h;
  h.halo_forward = [this](Model& m) { halo_forward(m); };
  h.after_detect = [this](Model& m) { after_detect(m); };
  h.owns_gridpoint = [this](Index i) { return owns_gridpoint(i); };
  h.before_detect = [this](Model& m, std::span<std::vector<double>* const> a) { return before_detect(m, a); };
  return h;
}

std::vector<Decomposition::Box> Decomposition::block_boxes(const Model& m) const {
  std::vector<Box> out(m.blocks.size());
  for (std::size_t b = 0; b < m.blocks.size(); ++b) {
    Box bx{INFINITY, -INFINITY, INFINITY, -INFINITY};
    for (Index k = m.blocks.ring_offset[b]; k < m.blocks.ring_offset[b + 1]; ++k) {
      const Index gp = m.blocks.ring_gp[k];
      bx.xmin = std::min(bx.xmin, m.gp.x[gp]);
      bx.xmax = std::max(bx.xmax, m.gp.x[gp]);
      bx.ymin = std::min(bx.ymin, m.gp.y[gp]);
      bx.ymax = std::max(bx.ymax, m.gp.y[gp]);
    }
    out[b] = bx;
  }
  return out;
}

void Decomposition::build_local(const Contacts& carry) {
  const Model& g = global_.model;
  const int me = comm_.rank();
  // Contacts reach features up to 2 d from a corner (a rounded corner is measured from its arc, within
  // d of the corner point).
  const double reach = (2.0 + opt_.hold_margin) * g.rounding;
  HeldSet held;
  held.block = held_blocks(g, part_.gp_owner, me, block_boxes(g), reach);
  hold_zones_and_gridpoints(g, part_.gp_owner, me, global_.params.zone_formulation == ZoneFormulation::NodalMixed, held);
  LocalIndex idx = local_indices(held);

  Model m = model_constants(g);
  std::vector<int> owner;
  copy_gridpoints(g.gp, idx, part_.gp_owner, m.gp, owner);
  owned_.assign(owner.size(), 0);
  for (std::size_t l = 0; l < owner.size(); ++l) owned_[l] = owner[l] == me ? 1 : 0;
  copy_zones(g.zones, idx, m.zones);
  copy_blocks(g.blocks, idx, m.blocks, ring_pos_);
  carry_contacts(carry, idx, m.contacts);
  gp_local_ = std::move(idx.gp);
  block_local_ = std::move(idx.block);
  assign_local_case(global_, std::move(m), gp_local_, local_);
  halo_.build(comm_, local_.model.gp.gid, owner);
}

void Decomposition::after_detect(Model& m) {
  // Keep the contacts that touch, or may touch before the next detection, a gridpoint this rank owns:
  // the corner, or a gridpoint of block B's ring near the facing edge. Between detections the facing
  // edge can only move by the relative motion the remap trigger allows (< 2 remap_fraction rounding),
  // so the window spans at least two ring edges on each side and at least one rounding length.
  Contacts& c = m.contacts;
  const Blocks& B = m.blocks;
  const Gridpoints& p = m.gp;
  const double reach = m.rounding;
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < c.size(); ++i) {
    bool mine = owns_gridpoint(c.corner[i]) || owns_gridpoint(c.e0[i]) || owns_gridpoint(c.e1[i]);
    const Index b = c.block_b[i];
    const Index off = B.ring_offset[b], len = B.ring_size(b);
    if (len <= kWholeRing)  // small rings: update_contact_geometry may pick any of B's edges
      for (Index k = off; k < off + len && !mine; ++k) mine = owns_gridpoint(B.ring_gp[k]);
    for (int dir = -1; dir <= 1 && !mine; dir += 2) {
      Index pos = ring_pos_[dir < 0 ? c.e0[i] : c.e1[i]];
      if (pos < 0) break;  // not a ring gridpoint: cannot happen for a detected contact
      double walked = 0;
      for (Index steps = 1; steps < len && !mine; ++steps) {
        const Index next = ((pos + dir) % len + len) % len;
        const Index a = B.ring_gp[off + pos], v = B.ring_gp[off + next];
        walked += std::hypot(p.x[v] - p.x[a], p.y[v] - p.y[a]);
        mine = owns_gridpoint(v);
        pos = next;
        if (steps >= 2 && walked >= reach) break;
      }
    }
    if (mine) keep.push_back(i);
  }
  if (keep.size() == c.size()) return;
  Contacts f;
  f.resize(keep.size());
  for (std::size_t k = 0; k < keep.size(); ++k)
    copy_contact(c, keep[k], f, k, [](Index v) { return v; }, [](Index v) { return v; });
  c = std::move(f);
}

bool Decomposition::held_set_sufficient() {
  const Model& m = local_.model;
  const int me = comm_.rank();
  // Every block's bounding box, each reported by one rank (which holds the whole ring, exact).
  const auto boxes = block_boxes(m);
  std::vector<double> mine;
  for (std::size_t b = 0; b < m.blocks.size(); ++b)
    if (block_reporter_[m.blocks.gid[b]] == me) {
      const Box& x = boxes[b];
      mine.insert(mine.end(), {static_cast<double>(m.blocks.gid[b]), x.xmin, x.xmax, x.ymin, x.ymax});
    }
  const auto all = comm_.allgatherv(std::span<const double>(mine));
  // Contacts reach features up to 2 d from a corner (src/contact: a rounded corner is measured from its
  // arc, within d of the corner point); the slack covers the round-off allowance and the box test.
  const double reach = 2.0 * m.rounding * (1.0 + 1e-6) + 1e-12;
  bool ok = true;
  std::vector<std::uint8_t> has_owned(m.blocks.size(), 0);
  for (std::size_t i = 0; i < m.gp.size(); ++i)
    if (owned_[i]) has_owned[m.gp.block[i]] = 1;
  for (std::size_t b = 0; b < m.blocks.size() && ok; ++b) {
    if (!has_owned[b]) continue;
    const Box& A = boxes[b];
    for (std::size_t k = 0; k + 4 < all.size() + 0 && ok; k += 5) {
      const auto gb = static_cast<std::size_t>(all[k]);
      if (block_local_[gb] >= 0) continue;
      if (box_distance(A.xmin, A.xmax, A.ymin, A.ymax, all[k + 1], all[k + 2], all[k + 3], all[k + 4]) <= reach)
        ok = false;
    }
  }
  return !comm_.any(!ok);
}

Decomposition::GlobalState Decomposition::gather(const Model& m,
                                                 std::span<const std::vector<double>* const> arrays,
                                                 std::span<const std::vector<double>* const> barrays) {
  Model& g = global_.model;
  GlobalState out;
  out.gp_arrays = gather_gridpoints(comm_, m, owned_, arrays, g.gp);
  gather_zones(comm_, m.zones, reported_zones(), g.zones);
  out.block_arrays = gather_block_arrays(comm_, m.blocks, block_reporter_, barrays, g.blocks.size());
  out.contacts = in_key_order(gather_contacts(comm_, m, reported_contacts()));
  return out;
}

std::vector<double> Decomposition::gridpoint_array_to_local(const std::vector<double>& global) const {
  const Gridpoints& p = local_.model.gp;
  std::vector<double> v(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) v[i] = global.at(static_cast<std::size_t>(p.gid[i]));
  return v;
}

std::vector<double> Decomposition::block_array_to_local(const std::vector<double>& global) const {
  const Blocks& b = local_.model.blocks;
  std::vector<double> v(b.size());
  for (std::size_t i = 0; i < b.size(); ++i) v[i] = global.at(static_cast<std::size_t>(b.gid[i]));
  return v;
}

bool Decomposition::before_detect(Model& m, std::span<std::vector<double>* const> arrays) {
  if (held_set_sufficient()) return false;
  // Gather the whole state by gid from the reporting ranks, then build the local model anew.
  std::vector<const std::vector<double>*> in(arrays.begin(), arrays.end());
  GlobalState g = gather(m, in, {});
  build_local(g.contacts);
  for (std::size_t a = 0; a < arrays.size(); ++a) *arrays[a] = gridpoint_array_to_local(g.gp_arrays[a]);
  ++rebuilds_;
  return true;
}

std::vector<Index> Decomposition::reported_gridpoints() const {
  std::vector<Index> out;
  for (std::size_t i = 0; i < owned_.size(); ++i)
    if (owned_[i]) out.push_back(static_cast<Index>(i));
  return out;
}

std::vector<Index> Decomposition::reported_zones() const {
  std::vector<Index> out;
  const Zones& z = local_.model.zones;
  for (std::size_t e = 0; e < z.size(); ++e)
    if (zone_reporter_[static_cast<std::size_t>(z.gid[e])] == comm_.rank()) out.push_back(static_cast<Index>(e));
  return out;
}

std::vector<Index> Decomposition::reported_contacts() const {
  std::vector<Index> out;
  const Contacts& c = local_.model.contacts;
  for (std::size_t i = 0; i < c.size(); ++i)
    if (owns_gridpoint(c.corner[i])) out.push_back(static_cast<Index>(i));
  return out;
}

}  // namespace archdem
