#pragma once
// A case: the model plus what to do with it (stages, histories, numerical parameters).
// This is what the case file (HDF5, see docs/case-format.md) holds and what archdem-mpi runs.
#include <cstdint>
#include <string>
#include <vector>

#include "archdem/model.hpp"

namespace archdem {

enum class DampingKind : std::uint8_t { Adaptive = 0, Local = 1, None = 2 };

// How zones take the volumetric strain: nodal mixed discretization (Detournay's NMD as in Itasca's
// codes; the default) or the plain constant-strain triangle (locks under isochoric plastic flow).
enum class ZoneFormulation : std::uint8_t { NodalMixed = 0, ConstantStrain = 1 };

// Numerical (non-physical) parameters. Defaults and reasons in docs/theory.md; never tuned per case.
struct SolverParams {
  double timestep_factor = 0.9;     // f_R of eq 12 applied to the Gershgorin nodal-stiffness bound
  DampingKind damping = DampingKind::Adaptive;
  double local_damping = 0.8;       // alpha of local non-viscous damping (Cundall 1989)
  double remap_fraction = 0.25;     // remap when accumulated corner motion > fraction * rounding (eq 6)
  double density_scaling = 0.0;     // 0 = real masses; > 0 = target time step for mass scaling, s
  ZoneFormulation zone_formulation = ZoneFormulation::NodalMixed;
  std::int64_t ratio_interval = 10; // steps between convergence checks
};

// A named set of gridpoints (e.g. "platen_top", "base").
struct GridpointGroup {
  std::string name;
  std::vector<Index> gp;
};

enum class StageKind : std::uint8_t { Equilibrium = 0, Loading = 1 };

struct StageSpec {
  std::string name;                 // e.g. "gravity", "platen"
  StageKind kind = StageKind::Equilibrium;
  double ratio_tolerance = 1e-5;    // equilibrium: stop when the unbalanced-force ratio is below this
  std::int64_t max_steps = 1000000; // step budget of the stage
  // Loading: prescribed velocity on the gridpoints of group `load_group`.
  std::string load_group;
  double velocity_x = 0.0, velocity_y = 0.0;  // m/s
  bool prescribe_x = true;          // false: only y is prescribed, x stays free (e.g. a smooth platen)
  double max_displacement = 0.0;    // stop when the loaded group moved this far, m (0 = no limit)
  double load_drop = 0.0;           // stop when load fell this fraction below its peak (0 = never)
  bool reset_displacements = false; // zero displacements at stage start (loading from equilibrium)
};

enum class HistoryKind : std::uint8_t {
  GroupReactionY = 0,   // sum of reactions on a group, y (full width, N)
  GroupReactionX = 1,
  GroupDisplacementY = 2,  // mean displacement of a group, m
  GroupDisplacementX = 3,
  GridpointUy = 4,      // displacement of one gridpoint, m
  GridpointUx = 5,
  UnbalancedRatio = 6,
  Time = 7,
  Step = 8,
  DampingAlpha = 9,     // mass-proportional damping coefficient alpha of the step, 1/s
};

struct HistorySpec {
  std::string name;     // dataset name under /histories
  HistoryKind kind = HistoryKind::Step;
  std::string group;    // for Group* kinds
  Index gridpoint = -1; // for Gridpoint* kinds
};

struct CaseSpec {
  Model model;
  SolverParams params;
  std::vector<GridpointGroup> groups;
  std::vector<StageSpec> stages;
  std::vector<HistorySpec> histories;
  std::int64_t history_interval = 100;  // steps between history records
  std::int64_t field_interval = 0;      // steps between field outputs (0 = end of each stage only)
  // Fields also when the peak load of a loading stage first reaches each of these (N, full width,
  // increasing; empty = none).
  std::vector<double> field_loads;

  const GridpointGroup* group(const std::string& n) const {
    for (const auto& g : groups)
      if (g.name == n) return &g;
    return nullptr;
  }
};

}  // namespace archdem
