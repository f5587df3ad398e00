#include "parallel/decomposition.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <tuple>
#include <type_traits>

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

}  // namespace

Decomposition::Decomposition(const CaseSpec& global, MpiCommunicator& comm, std::ostream* log,
                             DecompositionOptions opt, const Contacts* carry)
    : global_(global), comm_(comm), opt_(opt) {
  const Model& g = global_.model;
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
  zone_reporter_.resize(g.zones.size());
  for (std::size_t e = 0; e < g.zones.size(); ++e) {
    const auto& z = g.zones.gp[e];
    zone_reporter_[e] = part_.gp_owner[*std::min_element(z.begin(), z.end())];
  }
  block_reporter_.assign(g.blocks.size(), 0);
  for (std::size_t b = 0; b < g.blocks.size(); ++b) {
    if (g.blocks.ring_size(static_cast<Index>(b)) < 3)
      throw InputError("block " + std::to_string(b) + " has a boundary ring of fewer than 3 gridpoints");
    block_reporter_[b] = part_.gp_owner[g.blocks.ring_gp[g.blocks.ring_offset[b]]];
  }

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
  const std::size_t ngp = g.gp.size(), nz = g.zones.size(), nb = g.blocks.size();

  // Blocks: those with an owned gridpoint, and those within reach of them.
  std::vector<std::uint8_t> has_owned(nb, 0), held(nb, 0);
  for (std::size_t i = 0; i < ngp; ++i)
    if (part_.gp_owner[i] == me) has_owned[g.gp.block[i]] = 1;
  const auto boxes = block_boxes(g);
  // Contacts reach features up to 2 d from a corner (a rounded corner is measured from its arc, within
  // d of the corner point).
  const double reach = (2.0 + opt_.hold_margin) * g.rounding;
  for (std::size_t a = 0; a < nb; ++a) {
    if (!has_owned[a]) continue;
    held[a] = 1;
    const Box& A = boxes[a];
    for (std::size_t b = 0; b < nb; ++b)
      if (!held[b] && box_distance(A.xmin, A.xmax, A.ymin, A.ymax, boxes[b].xmin, boxes[b].xmax, boxes[b].ymin,
                                   boxes[b].ymax) <= reach)
        held[b] = 1;
  }
  // Zones touching an owned gridpoint; gridpoints of those zones and of the rings of held blocks.
  std::vector<std::uint8_t> zone_in(nz, 0), gp_in(ngp, 0);
  for (std::size_t e = 0; e < nz; ++e)
    for (Index v : g.zones.gp[e])
      if (part_.gp_owner[v] == me) zone_in[e] = 1;
  for (std::size_t e = 0; e < nz; ++e)
    if (zone_in[e])
      for (Index v : g.zones.gp[e]) gp_in[v] = 1;
  if (global_.params.zone_formulation == ZoneFormulation::NodalMixed) {
    // Second layer: every zone around a gridpoint of a first-layer zone, so that the nodal volumetric
    // strain of each of those gridpoints sums all its zones, in gid order, as on one rank. The second
    // layer's own forces land only on ghosts (which the halo overwrites), so no exchange is needed.
    std::vector<std::uint8_t> first = gp_in;
    for (std::size_t e = 0; e < nz; ++e)
      if (!zone_in[e])
        for (Index v : g.zones.gp[e])
          if (first[v]) zone_in[e] = 1;
    for (std::size_t e = 0; e < nz; ++e)
      if (zone_in[e])
        for (Index v : g.zones.gp[e]) gp_in[v] = 1;
  }
  for (std::size_t b = 0; b < nb; ++b)
    if (held[b])
      for (Index k = g.blocks.ring_offset[b]; k < g.blocks.ring_offset[b + 1]; ++k) gp_in[g.blocks.ring_gp[k]] = 1;

  gp_local_.assign(ngp, -1);
  block_local_.assign(nb, -1);
  std::vector<Index> zone_local(nz, -1);
  Index n = 0;
  for (std::size_t i = 0; i < ngp; ++i)
    if (gp_in[i]) gp_local_[i] = n++;
  Index nbl = 0;
  for (std::size_t b = 0; b < nb; ++b)
    if (held[b]) block_local_[b] = nbl++;
  Index nzl = 0;
  for (std::size_t e = 0; e < nz; ++e)
    if (zone_in[e]) zone_local[e] = nzl++;

  Model m;
  m.zone_materials = g.zone_materials;
  m.joint_materials = g.joint_materials;
  m.interface_joint = g.interface_joint;
  m.gravity_x = g.gravity_x;
  m.gravity_y = g.gravity_y;
  m.width = g.width;
  m.rounding = g.rounding;
  m.name = g.name;

  Gridpoints& p = m.gp;
  p.resize(static_cast<std::size_t>(n));
  owned_.assign(static_cast<std::size_t>(n), 0);
  std::vector<int> owner(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < ngp; ++i) {
    const Index l = gp_local_[i];
    if (l < 0) continue;
    p.gid[l] = g.gp.gid[i];
    p.x[l] = g.gp.x[i]; p.y[l] = g.gp.y[i];
    p.x0[l] = g.gp.x0[i]; p.y0[l] = g.gp.y0[i];
    p.ux[l] = g.gp.ux[i]; p.uy[l] = g.gp.uy[i];
    p.vx[l] = g.gp.vx[i]; p.vy[l] = g.gp.vy[i];
    p.mass[l] = g.gp.mass[i];
    p.fx[l] = g.gp.fx[i]; p.fy[l] = g.gp.fy[i];
    p.fx_load[l] = g.gp.fx_load[i]; p.fy_load[l] = g.gp.fy_load[i];
    p.fix[l] = g.gp.fix[i];
    p.vx_fix[l] = g.gp.vx_fix[i]; p.vy_fix[l] = g.gp.vy_fix[i];
    p.rx[l] = g.gp.rx[i]; p.ry[l] = g.gp.ry[i];
    p.block[l] = block_local_[g.gp.block[i]];
    owner[l] = part_.gp_owner[i];
    owned_[l] = owner[l] == me ? 1 : 0;
  }
  Zones& z = m.zones;
  z.resize(static_cast<std::size_t>(nzl));
  for (std::size_t e = 0; e < nz; ++e) {
    const Index l = zone_local[e];
    if (l < 0) continue;
    z.gid[l] = g.zones.gid[e];
    for (int k = 0; k < 3; ++k) z.gp[l][k] = gp_local_[g.zones.gp[e][k]];
    z.material[l] = g.zones.material[e];
    z.block[l] = block_local_[g.zones.block[e]];
    z.sxx[l] = g.zones.sxx[e]; z.syy[l] = g.zones.syy[e]; z.sxy[l] = g.zones.sxy[e]; z.szz[l] = g.zones.szz[e];
    z.state[l] = g.zones.state[e];
    z.area0[l] = g.zones.area0[e];
  }
  Blocks& B = m.blocks;
  ring_pos_.assign(static_cast<std::size_t>(n), -1);
  B.ring_offset.push_back(0);
  B.zone_offset.push_back(0);
  for (std::size_t b = 0; b < nb; ++b) {
    if (!held[b]) continue;
    B.gid.push_back(g.blocks.gid[b]);
    B.kind.push_back(g.blocks.kind[b]);
    B.material.push_back(g.blocks.material[b]);
    for (Index k = g.blocks.ring_offset[b]; k < g.blocks.ring_offset[b + 1]; ++k) {
      const Index l = gp_local_[g.blocks.ring_gp[k]];
      ring_pos_[l] = static_cast<Index>(B.ring_gp.size()) - B.ring_offset.back();
      B.ring_gp.push_back(l);
    }
    B.ring_offset.push_back(static_cast<Index>(B.ring_gp.size()));
    for (Index k = g.blocks.zone_offset[b]; k < g.blocks.zone_offset[b + 1]; ++k)
      if (zone_local[g.blocks.zone_list[k]] >= 0) B.zone_list.push_back(zone_local[g.blocks.zone_list[k]]);
    B.zone_offset.push_back(static_cast<Index>(B.zone_list.size()));
  }
  // Inverse ring map (normally built by detect_contacts; a restart steps before any detection).
  B.ring_pos.assign(static_cast<std::size_t>(n), -1);
  for (std::size_t k = 0; k < B.ring_gp.size(); ++k) B.ring_pos[B.ring_gp[k]] = static_cast<Index>(k);
  // Carried contacts (state of the contacts before a rebuild): those whose gridpoints are all local.
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < carry.size(); ++i)
    if (gp_local_[carry.corner[i]] >= 0 && gp_local_[carry.e0[i]] >= 0 && gp_local_[carry.e1[i]] >= 0 &&
        block_local_[carry.block_a[i]] >= 0 && block_local_[carry.block_b[i]] >= 0)
      keep.push_back(i);
  m.contacts.resize(keep.size());
  for (std::size_t k = 0; k < keep.size(); ++k)
    copy_contact(carry, keep[k], m.contacts, k, [&](Index v) { return gp_local_[v]; },
                 [&](Index v) { return block_local_[v]; });

  // The local case, assigned member by member: the solver holds references into it.
  local_.model = std::move(m);
  local_.params = global_.params;
  local_.stages = global_.stages;
  local_.history_interval = global_.history_interval;
  local_.field_interval = global_.field_interval;
  local_.field_loads = global_.field_loads;
  if (local_.groups.size() != global_.groups.size()) local_.groups.resize(global_.groups.size());
  for (std::size_t k = 0; k < global_.groups.size(); ++k) {
    local_.groups[k].name = global_.groups[k].name;
    std::vector<Index> l;
    for (Index v : global_.groups[k].gp)
      if (v >= 0 && static_cast<std::size_t>(v) < ngp && gp_local_[v] >= 0) l.push_back(gp_local_[v]);
    local_.groups[k].gp = std::move(l);
  }
  local_.histories = global_.histories;
  for (auto& h : local_.histories)
    if (h.gridpoint >= 0)
      h.gridpoint = static_cast<std::size_t>(h.gridpoint) < ngp ? gp_local_[h.gridpoint] : -1;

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
  const std::size_t na = arrays.size();
  std::size_t nstate = 0;
  for_each_gridpoint_state_member([&](const char*, auto, FieldRole) { ++nstate; });
  const std::size_t gfields = 1 + nstate + na;
  GlobalState out;
  std::vector<double> buf;
  for (std::size_t i = 0; i < m.gp.size(); ++i) {
    if (!owned_[i]) continue;
    const Gridpoints& p = m.gp;
    buf.push_back(static_cast<double>(p.gid[i]));
    for_each_gridpoint_state_field(p, [&](const char*, const auto& v, FieldRole) { buf.push_back(to_double(v[i])); });
    for (std::size_t a = 0; a < na; ++a) buf.push_back((*arrays[a])[i]);
  }
  auto all = comm_.allgatherv(std::span<const double>(buf));
  out.gp_arrays.assign(na, std::vector<double>(g.gp.size(), 0.0));
  for (std::size_t k = 0; k + gfields <= all.size(); k += gfields) {
    const double* r = &all[k];
    const auto i = static_cast<std::size_t>(r[0]);
    std::size_t f = 1;
    for_each_gridpoint_state_field(g.gp, [&](const char*, auto& v, FieldRole) {
      set_from_double(v[i], r[f++]);
    });
    for (std::size_t a = 0; a < na; ++a) out.gp_arrays[a][i] = r[1 + nstate + a];
  }
  buf.clear();
  for (Index e : reported_zones()) {
    const Zones& z = m.zones;
    buf.push_back(static_cast<double>(z.gid[e]));
    for_each_zone_state_field(z, [&](const char*, const auto& v, FieldRole) { buf.push_back(to_double(v[e])); });
  }
  all = comm_.allgatherv(std::span<const double>(buf));
  std::size_t zfields = 1;
  for_each_zone_state_member([&](const char*, auto, FieldRole) { ++zfields; });
  for (std::size_t k = 0; k + zfields <= all.size(); k += zfields) {
    const auto e = static_cast<std::size_t>(all[k]);
    std::size_t f = k + 1;
    for_each_zone_state_field(g.zones, [&](const char*, auto& v, FieldRole) {
      set_from_double(v[e], all[f++]);
    });
  }
  // Block arrays, by the block's reporting rank (every holder has the same values).
  const std::size_t nba = barrays.size();
  buf.clear();
  for (std::size_t b = 0; b < m.blocks.size(); ++b)
    if (block_reporter_[m.blocks.gid[b]] == comm_.rank()) {
      buf.push_back(static_cast<double>(m.blocks.gid[b]));
      for (std::size_t a = 0; a < nba; ++a) buf.push_back((*barrays[a])[b]);
    }
  all = comm_.allgatherv(std::span<const double>(buf));
  out.block_arrays.assign(nba, std::vector<double>(g.blocks.size(), 0.0));
  for (std::size_t k = 0; k + 1 + nba <= all.size(); k += 1 + nba)
    for (std::size_t a = 0; a < nba; ++a) out.block_arrays[a][static_cast<std::size_t>(all[k])] = all[k + 1 + a];
  // Contacts, by the owner of their corner, with global ids (= global indices).
  buf.clear();
  const Contacts& c = m.contacts;
  for (Index i : reported_contacts())
    for_each_contact_field(c, [&](const char*, const auto& v, FieldRole role) {
      if constexpr (std::is_same_v<typename std::decay_t<decltype(v)>::value_type, Index>)
        buf.push_back(static_cast<double>(role == FieldRole::Gridpoint ? m.gp.gid[v[i]]
                                          : role == FieldRole::Block   ? m.blocks.gid[v[i]]
                                                                       : v[i]));
      else
        buf.push_back(to_double(v[i]));
    });
  all = comm_.allgatherv(std::span<const double>(buf));
  constexpr std::size_t nfields = contact_field_count();
  const std::size_t nc = all.size() / nfields;
  Contacts gathered;  // in rank order; the global index of a gridpoint or block is its gid
  gathered.resize(nc);
  for (std::size_t k = 0; k < nc; ++k) {
    const double* r = &all[k * nfields];
    for_each_contact_field(gathered, [&](const char*, auto& v, FieldRole) {
      set_from_double(v[k], *r++);
    });
  }
  // A rank-independent order: by the persistence key (corner, block B).
  std::vector<std::size_t> order(nc);
  for (std::size_t k = 0; k < nc; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return std::tie(gathered.corner[a], gathered.block_b[a]) < std::tie(gathered.corner[b], gathered.block_b[b]);
  });
  Contacts& carry = out.contacts;
  carry.resize(nc);
  for (std::size_t k = 0; k < nc; ++k)
    copy_contact(gathered, order[k], carry, k, [](Index v) { return v; }, [](Index v) { return v; });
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
