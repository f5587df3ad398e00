#pragma once
// The energy budget of a run (docs/theory.md, "Energy"): the fixed-point totals of the work channels
// (energy.hpp), kept exact over any number of intervals, ranks and restarts.
//
// The step's kernels add each gridpoint's and contact's work of the interval to plain doubles (`work`,
// `contact_slip`, `contact_release`); at every ratio check, history record and re-detection (the same
// steps on any partition and across restarts) they become this rank's integers (local), which are
// summed over ranks (by the caller's collective, or flush) and added to the totals (apply).
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "archdem/communicator.hpp"
#include "archdem/energy.hpp"
#include "archdem/model.hpp"

namespace archdem {

class EnergyBudget {
 public:
  // An interval's integers: the channels, then the count of terms out of the fixed-point range.
  static constexpr int kWords = kEnergyChannels + 1;
  // Totals as high and low words: total = hi 2^40 + lo, |lo| < 2^40 after each apply, so neither word
  // can overflow in any run.
  static constexpr int kLowBits = 40;
  static constexpr std::size_t kStateSize = 2 + 2 * kEnergyChannels;

  // SolverState::energy: [scale exponent, first step counted (-1: a term went out of range, the budget
  // is unknown), then per channel the high word, then per channel the low word]. Saved and restored.
  std::vector<std::int64_t> words;
  // The interval's sums the kernels add to (reset by local()).
  GridpointWork work;
  std::vector<double> contact_slip, contact_release;

  // Totals zero from `step` on, at the fixed-point scale of the model (collective).
  void start(const Model& m, std::span<const double> gravity_mass, std::span<const std::uint8_t> owned,
             std::int64_t step, Communicator& comm);
  // After `words` were restored: the scale from them. False when they are not a budget (empty: an
  // older checkpoint), which the caller then starts.
  bool resume();
  // The kinetic energy a change of inertial masses gives (density scaling at re-detections); nothing
  // before start() or when the gridpoints changed with the masses.
  void add_mass_change(const Gridpoints& p, std::span<const double> old_mass, std::span<const double> new_mass,
                       std::span<const std::uint8_t> owned);
  // This rank's integers of the interval into v[kWords] (owned gridpoints, contacts whose corner is
  // owned); the interval's sums reset.
  void local(const Contacts& c, std::span<const std::uint8_t> owned, std::int64_t* v);
  // v: the integers of local() summed over ranks, added to the totals. A term or an interval beyond
  // the fixed-point range is not physics (a diverging run, which the instability check reports): the
  // budget is then marked unknown for good.
  void apply(const std::int64_t* v);
  void flush(const Contacts& c, std::span<const std::uint8_t> owned, Communicator& comm);  // collective
  // The total of a channel, J/m: NaN once unknown, 0 without a budget.
  double total(int channel) const;
  // The first step counted (`current_step` without a budget), -1 when unknown.
  std::int64_t from_step(std::int64_t current_step) const { return words.empty() ? current_step : words[1]; }

 private:
  EnergyPartials partial_;
  double scale_ = 0;  // 2^words[0]: fixed-point units per J/m
};

// The stored energies (kinetic, zone strain, contact strain; J/m) into out[kEnergyStores]: exact sums
// over the owned gridpoints, the zones whose lowest-gid gridpoint is owned and the contacts whose corner
// is (each entity once, on any partition). Collective.
void stored_energies(const Model& m, std::span<const double> inertial_mass, std::span<const std::uint8_t> owned,
                     Communicator& comm, double* out);

// The budget by name (J/m) from the channel totals and the stored energies: the channels, the stored
// energies, and zone_dissipated, contact_generated and balance_error (Solver::energy_budget).
std::vector<std::pair<std::string, double>> energy_budget_summary(std::span<const double, kEnergyChannels> channels,
                                                                  std::span<const double, kEnergyStores> stores);

}  // namespace archdem
