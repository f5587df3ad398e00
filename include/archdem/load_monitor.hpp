#pragma once
// Loading-stage policies on the load of the loading group: its smoothed value and peak (LoadMonitor)
// and the load-drop stop (LoadDropStop). Pure functions of the samples the solver passes in, taken at
// the ratio checks (docs/theory.md, "Peak load").
#include "archdem/case.hpp"

namespace archdem {

// The load used for the peak and the load-drop stop is an exponential mean over this share of the
// displacement limit (0.1 mm of a 40 mm limit): the chatter spikes of the platen reaction last under a
// micrometre of travel (one history sample) and would otherwise set the peak (Voronoi fills: spikes
// of +25 % over the curve); the curve itself changes little over 0.1 mm near the peak.
constexpr double kLoadSmoothFraction = 0.0025;
// The load-drop stop is armed only after the loaded group has travelled this share of the stage's
// displacement limit: the velocity jump at the start of loading gives a short load spike whose decay
// is not a collapse.
constexpr double kLoadDropMinTravel = 0.05;
// ... and it fires only once the load has stayed below the threshold over this share of the limit
// (0.8 mm of a 40 mm limit): single downward spikes of the contact chatter last far less.
constexpr double kLoadDropPersistTravel = 0.02;

// The raw load, the load smoothed over travel, and the peak of the smoothed load, N (full width).
// Travel is the loaded group's displacement magnitude, m. Saved in SolverState (all but `raw`).
struct LoadMonitor {
  double raw = 0;          // the latest sample
  double smooth = 0;       // exponential mean over a travel of kLoadSmoothFraction x the limit
  double smooth_at = -1;   // travel of the latest sample (-1: no sample in this stage yet)
  double peak = 0;         // largest `smooth` of the stage
  double peak_raw = 0;     // largest raw sample of the stage
  double travel_at_peak = 0;

  // A new loading stage: no samples, no peak (`raw` stays the last stage's until the first sample).
  void reset();
  // One sample at a ratio check; `displacement_limit` sets the smoothing window (none when it is 0:
  // the smoothed load is the raw one). The first sample of a stage is taken as it is; later ones
  // move the mean by the travel since the previous one over the window (at most all the way).
  // Returns true when the sample set a new peak.
  bool sample(double load, double travel, double displacement_limit);
};

// The load-drop stop: fires once the smoothed load has stayed below (1 - load_drop) x peak over a
// travel of kLoadDropPersistTravel x the displacement limit, counted only from a travel of
// kLoadDropMinTravel x the limit on. Saved in SolverState (`since`).
struct LoadDropStop {
  double since = -1;  // travel at which the drop condition began to hold (-1: it does not hold now)

  void reset() { since = -1; }
  // At a ratio check of loading stage `s` (load_drop, max_displacement), with the smoothed load, its
  // peak and the travel: true when the stage stops for the drop. A check where the condition fails
  // disarms it.
  bool fires(const StageSpec& s, double load, double peak, double travel);
};

}  // namespace archdem
