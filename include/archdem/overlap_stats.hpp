#pragma once
// The deepest contact overlap seen at re-detections: the contact geometry assumes overlaps below the
// rounding length d (a rounded corner sunk deeper can reach past B's rounded corner). Observation
// only: the run does not depend on it, and it is not saved (it restarts with a run).
#include <cstdint>

#include "archdem/communicator.hpp"
#include "archdem/model.hpp"

namespace archdem {

struct OverlapStats {
  double max = 0;           // deepest overlap (-gap), m
  std::int64_t step = -1;   // the step it was seen at (-1: none yet)
  double at_peak = 0;       // `max` when the loading stage's peak load was last set

  // After a detection at `step_now` (collective, one max): a ghost's contacts are its owner's too, so
  // the maximum over ranks is exact.
  void observe(const Contacts& c, std::int64_t step_now, Communicator& comm);
  void mark_peak() { at_peak = max; }
};

}  // namespace archdem
