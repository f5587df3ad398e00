// The deepest contact overlap at re-detections (overlap_stats.hpp).
#include "archdem/overlap_stats.hpp"

#include <algorithm>
#include <span>

namespace archdem {

void OverlapStats::observe(const Contacts& c, std::int64_t step_now, Communicator& comm) {
  double deepest = 0.0;
  for (const double g : c.gap) deepest = std::max(deepest, -g);
  comm.max(std::span<double>(&deepest, 1));
  if (deepest > max) {
    max = deepest;
    step = step_now;
  }
}

}  // namespace archdem
