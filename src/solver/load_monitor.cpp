// Loading-stage policies: the smoothed load, its peak and the load-drop stop (load_monitor.hpp).
#include "archdem/load_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace archdem {

void LoadMonitor::reset() {
  peak = 0;
  peak_raw = 0;
  travel_at_peak = 0;
  smooth = 0;
  smooth_at = -1;
}

bool LoadMonitor::sample(double load, double travel, double displacement_limit) {
  raw = load;
  peak_raw = std::max(peak_raw, raw);
  const double window = kLoadSmoothFraction * displacement_limit;
  if (smooth_at < 0 || !(window > 0)) {
    smooth = raw;
  } else {
    smooth += (raw - smooth) * std::min(1.0, std::abs(travel - smooth_at) / window);
  }
  smooth_at = travel;
  if (!(smooth > peak)) return false;
  peak = smooth;
  travel_at_peak = travel;
  return true;
}

bool LoadDropStop::fires(const StageSpec& s, double load, double peak, double travel) {
  const bool below = s.load_drop > 0 && peak > 0 && load < (1.0 - s.load_drop) * peak &&
                     travel >= kLoadDropMinTravel * s.max_displacement;
  if (!below) {
    since = -1;
    return false;
  }
  if (since < 0) since = travel;
  return travel - since >= kLoadDropPersistTravel * s.max_displacement;
}

}  // namespace archdem
