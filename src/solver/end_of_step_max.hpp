#pragma once
// The values of the end-of-step max: one collective max per step (docs/parallel.md, "Reductions per
// step"). Every step reduces the fields from `instability` to `max_move`; a measure step (ratio check)
// also `fmax` and `measure_max`. The layout is that of the reduced buffer: consecutive doubles in this
// order.
#include <cstddef>
#include <span>
#include <type_traits>

namespace archdem {

struct EndOfStepMax {
  double instability;       // Solver::instability_measure of the worst gridpoint (-inf: none moved too far)
  double remap;             // 1 when a block's accumulated motion passed the remap limit
  double damping_bound[2];  // largest damping terms (power, |dE/dt|): the next step's sum scale
  double max_move;          // largest maximum-norm move of an owned gridpoint in this step, m
  // Measure steps only:
  double fmax;              // largest unbalanced force
  double measure_max[3];    // largest terms of the typical-force sum, the count and the kinetic energy

  static constexpr std::size_t kEveryStep = 5, kMeasureStep = 9;
  std::span<double> span(bool measure) { return {&instability, measure ? kMeasureStep : kEveryStep}; }
};

static_assert(std::is_standard_layout_v<EndOfStepMax> && sizeof(EndOfStepMax) == 9 * sizeof(double));
static_assert(offsetof(EndOfStepMax, max_move) == 4 * sizeof(double) &&
              offsetof(EndOfStepMax, fmax) == 5 * sizeof(double) &&
              offsetof(EndOfStepMax, measure_max) == 6 * sizeof(double));

}  // namespace archdem
