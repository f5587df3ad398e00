#pragma once
// Partition of a model over ranks: METIS k-way on the zone graph (docs/parallel.md, "Partition").
#include <cstdint>
#include <vector>

#include "archdem/model.hpp"

namespace archdem {

struct Partition {
  int parts = 1;
  std::vector<int> zone_part;  // rank owning each zone (global index)
  std::vector<int> gp_owner;   // rank owning each gridpoint: the part of its lowest-gid zone
  std::int64_t edge_cut = 0;   // summed weight of the graph edges between parts
  double imbalance = 1.0;      // largest part weight / mean part weight
};

// Vertices are zones (weight 1 plus 4 per contact whose corner has this as its first zone: contact work), edges join
// zones sharing a gridpoint and zones joined through a contact of m.contacts (call after the initial
// detection). Deterministic (fixed METIS seed). parts == 1 makes no METIS call.
Partition partition_model(const Model& m, int parts);

// Gridpoint owners from zone parts (lowest-gid zone of each gridpoint).
std::vector<int> gridpoint_owners(const Model& m, const std::vector<int>& zone_part);

}  // namespace archdem
