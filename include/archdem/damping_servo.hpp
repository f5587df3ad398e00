#pragma once
// The adaptive mass-proportional damping (docs/theory.md, "Damping"): Cundall's servo of the damping
// coefficient alpha, and its upper bound 2 omega_1 set once the self-weight deflection is known.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "archdem/communicator.hpp"
#include "archdem/model.hpp"

namespace archdem {

class DampingServo {
 public:
  // Target share of damping power in the rate of change of kinetic energy, gain per step, the floor
  // of alpha in units of 1/dt, and the start value alpha dt.
  static constexpr double kShare = 1.0;
  static constexpr double kGain = 1.02;
  static constexpr double kFloor = 1e-4;
  static constexpr double kStart = 0.19;

  // Saved in SolverState (alpha, damping_bound, alpha_cap).
  double alpha = 0;  // the coefficient, 1/s
  // Maxima of the two damping terms of the last step, over ranks once the end-of-step max has made them
  // global: the fixed-point scale of the next step's sums (docs/parallel.md, "Reductions per step").
  // 0: none (the next step sums twice).
  std::array<double, 2> bound{};
  double cap = 0;  // upper bound of alpha, 2 omega_1 (1/s); 0 until set_cap
  std::int64_t resums = 0;  // steps whose sums outgrew `bound` and were summed again (not saved)

  // The servo starts overdamped (alpha dt = kStart): a load switched on at rest (gravity) would otherwise
  // overshoot its static response by up to 2x while alpha climbs, and crack joints that the static
  // state does not crack. The servo brings alpha down to its level within a few hundred steps.
  void start(double dt) { alpha = kStart / dt; }
  // Damping that is not adaptive: no coefficient, no sums.
  void disable() {
    alpha = 0;
    bound = {0.0, 0.0};
  }
  // One step of the servo (collective: one integer sum, two more when a term outgrew `bound`): alpha
  // moves by kGain towards damping power = kShare x |dE/dt|, within [kFloor / dt, min(1.9 / dt, cap)].
  // Sums over the free dofs of the owned gridpoints (owned[i] != 0; all when empty). Leaves this rank's
  // maxima of the terms in `bound`, for the caller's end-of-step max.
  void update(const Gridpoints& p, std::span<const double> inertial_mass, std::span<const std::uint8_t> owned,
              double dt, Communicator& comm);
  // cap = 2 omega_1 from Rayleigh's quotient of the current displacements, taken as the self-weight
  // deflection (collective). Unchanged when the quotient is not positive and finite.
  void set_cap(const Model& m, std::span<const double> gravity_mass, std::span<const double> inertial_mass,
               std::span<const std::uint8_t> owned, Communicator& comm);

 private:
  std::vector<double> term_a_, term_b_;  // per-gridpoint terms of the two sums (one evaluation)
};

}  // namespace archdem
