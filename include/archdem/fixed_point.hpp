#pragma once
// Rounding to the integer grid of the exact (fixed-point) sums: ExactSum (communicator.hpp) and the
// energy budget (energy.hpp). Integers add exactly in any order, which is what makes those sums
// independent of the partition.
#include <cstdint>

namespace archdem {

// round(x) half away from zero for |x| < 9.2e18, without the library call: truncate, then step away
// from zero when the (exact) fractional part is at least one half, as 0/1 flags so that no branch
// depends on the data. The callers handle x out of that range (and NaN) themselves.
inline std::int64_t round_half_away_in_range(double x) {
  const auto i = static_cast<std::int64_t>(x);
  const double frac = x - static_cast<double>(i);  // exact: the fraction bits of x
  return i + static_cast<std::int64_t>(frac >= 0.5) - static_cast<std::int64_t>(frac <= -0.5);
}

}  // namespace archdem
