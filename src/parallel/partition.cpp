#include "parallel/partition.hpp"

#include <metis.h>

#include <algorithm>
#include <string>
#include <utility>

namespace archdem {

std::vector<int> gridpoint_owners(const Model& m, const std::vector<int>& zone_part) {
  std::vector<int> owner(m.gp.size(), -1);
  // Zones are in gid order, so the first zone seen at a gridpoint is its lowest-gid zone.
  for (std::size_t e = 0; e < m.zones.size(); ++e)
    for (Index g : m.zones.gp[e])
      if (owner[g] < 0) owner[g] = zone_part[e];
  return owner;
}

// A contact step (geometry update + law) costs about four zone steps: measured on the Prestwood
// default case, 7.1 s for 512 contacts against 4.0 s for 1103 zones over 40000 steps.
constexpr idx_t kContactWeight = 4;

Partition partition_model(const Model& m, int parts) {
  Partition p;
  p.parts = parts;
  const std::size_t nz = m.zones.size();
  if (parts < 1) throw InputError("partition: number of parts must be >= 1");
  if (static_cast<std::size_t>(parts) > nz)
    throw InputError("partition: " + std::to_string(parts) + " ranks for a model of only " + std::to_string(nz) +
                     " zones");
  // Zones of each gridpoint, in zone order.
  std::vector<Index> first_zone(m.gp.size(), -1);
  std::vector<std::vector<Index>> gp_zones(m.gp.size());
  for (std::size_t e = 0; e < nz; ++e)
    for (Index g : m.zones.gp[e]) {
      gp_zones[g].push_back(static_cast<Index>(e));
      if (first_zone[g] < 0) first_zone[g] = static_cast<Index>(e);
    }
  std::vector<idx_t> weight(nz, 1);
  std::vector<std::pair<idx_t, idx_t>> edges;
  for (const auto& zs : gp_zones)
    for (std::size_t i = 0; i < zs.size(); ++i)
      for (std::size_t j = i + 1; j < zs.size(); ++j) {
        edges.emplace_back(zs[i], zs[j]);
        edges.emplace_back(zs[j], zs[i]);
      }
  const Contacts& c = m.contacts;
  for (std::size_t k = 0; k < c.size(); ++k) {
    const idx_t za = first_zone[c.corner[k]];
    if (za < 0) continue;
    weight[za] += kContactWeight;
    for (Index e : {c.e0[k], c.e1[k]}) {
      const idx_t zb = first_zone[e];
      if (zb < 0 || zb == za) continue;
      edges.emplace_back(za, zb);
      edges.emplace_back(zb, za);
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());

  std::vector<idx_t> part(nz, 0);
  if (parts > 1) {
    std::vector<idx_t> xadj(nz + 1, 0), adjncy(edges.size());
    for (const auto& e : edges) ++xadj[e.first + 1];
    for (std::size_t v = 0; v < nz; ++v) xadj[v + 1] += xadj[v];
    for (std::size_t k = 0; k < edges.size(); ++k) adjncy[k] = edges[k].second;  // edges sorted by source
    idx_t nv = static_cast<idx_t>(nz), ncon = 1, np = parts, cut = 0;
    idx_t options[METIS_NOPTIONS];
    METIS_SetDefaultOptions(options);
    options[METIS_OPTION_SEED] = 1;        // deterministic partition for a given model
    options[METIS_OPTION_NUMBERING] = 0;
    options[METIS_OPTION_CONTIG] = 0;
    const int rc = METIS_PartGraphKway(&nv, &ncon, xadj.data(), adjncy.data(), weight.data(), nullptr, nullptr,
                                       &np, nullptr, nullptr, options, &cut, part.data());
    if (rc != METIS_OK) throw RunError("METIS_PartGraphKway failed with code " + std::to_string(rc));
    p.edge_cut = cut;
  }
  p.zone_part.assign(part.begin(), part.end());
  std::vector<double> load(parts, 0.0);
  double total = 0;
  for (std::size_t e = 0; e < nz; ++e) {
    load[p.zone_part[e]] += static_cast<double>(weight[e]);
    total += static_cast<double>(weight[e]);
  }
  p.imbalance = total > 0 ? *std::max_element(load.begin(), load.end()) / (total / parts) : 1.0;
  p.gp_owner = gridpoint_owners(m, p.zone_part);
  return p;
}

}  // namespace archdem
