#pragma once
// The energy budget of a run (UDEC's energy accounting, docs/theory.md "Energy"): the work each force
// family does on the gridpoints, step by step, and the energy the zones and contacts store. Physics
// kernels only; the solver sums them over ranks (Solver::flush_energy, Solver::record_histories).
//
// Work terms are summed in fixed point: a term e (J/m) becomes the integer round(e * scale), scale a
// power of two, and integers add exactly in any order. So the totals depend neither on the partition
// nor on where a run was interrupted: the histories stay bitwise identical for every rank count and
// across restarts, like every other history.
#include <cstdint>
#include <span>
#include <vector>

#include "archdem/fixed_point.hpp"
#include "archdem/model.hpp"

namespace archdem {

// Accumulated channels (J/m, per unit width; absorbed work counts positive).
enum EnergyChannel : int {
  kEnergyBodyWork,      // work of gravity and applied loads on the gridpoints
  kEnergyBoundaryWork,  // work of the supports and prescribed velocities (the platen) on the model
  kEnergyZoneWork,      // work absorbed by the zones (stored strain energy + plastic work)
  kEnergyContactWork,   // work absorbed by the contacts (stored spring energy + slip + any energy
                        // the contact model itself creates or destroys)
  kEnergyDamping,       // dissipated by the (mass-proportional or local) damping
  kEnergyContactSlip,   // dissipated by Coulomb slip
  kEnergyContactRelease,  // released by contacts that open or whose bond breaks (their held energy)
  kEnergyMassScaling,   // kinetic energy added when density scaling changed inertial masses
  kEnergyChannels
};
// State energies, summed at each history record.
enum EnergyStore : int { kEnergyKinetic, kEnergyZoneStrain, kEnergyContactStrain, kEnergyStores };

const char* energy_channel_name(int channel);  // "energy_body_work", ...
const char* energy_store_name(int store);      // "energy_kinetic", ...

// Per-rank integer partial sums of the channels (reset when the solver sums them over ranks).
struct EnergyPartials {
  std::int64_t v[kEnergyChannels] = {};
  std::int64_t out_of_range = 0;  // terms beyond the fixed-point range (a diverging run): not added
};

// round(x) half away from zero (fixed_point.hpp). Beyond +-2^61 (or NaN) the term is not
// representable: 0, counted in `out_of_range` (the budget then reports NaN; the run's instability check
// names the cause).
inline std::int64_t energy_round(double x, std::int64_t& out_of_range) {
  if (!(x > -2.3e18 && x < 2.3e18)) [[unlikely]] {
    ++out_of_range;
    return 0;
  }
  return round_half_away_in_range(x);
}

// Work of one interval between two sums over ranks, accumulated per gridpoint in plain doubles (the
// step's kernels add to them; a gridpoint's sequence of terms is the same on any partition, so are its
// sums) and turned into fixed point once per interval by flush_gridpoint_work. Channels as above
// (body, boundary, zones, contacts, damping), index = EnergyChannel.
struct GridpointWork {
  static constexpr int kChannels = kEnergyDamping + 1;
  std::vector<double> w[kChannels];
  void assign(std::size_t n) {
    for (auto& v : w) v.assign(n, 0.0);
  }
  void assign_if_resized(std::size_t n) {  // zero when the gridpoints changed (only right after a flush)
    if (w[0].size() != n) assign(n);
  }
};

// What integrate() needs to add a step's work to a GridpointWork: the zones' share of the unbalanced
// force (the forces as the zone kernel left them), the real masses that carry gravity, gravity.
struct StepWork {
  const double* fzx = nullptr;
  const double* fzy = nullptr;
  const double* gravity_mass = nullptr;
  double gravity_x = 0, gravity_y = 0;
  GridpointWork* acc = nullptr;
};

// The interval's sums of the owned gridpoints (owned[i] != 0; all when empty) and of the contacts whose
// corner is owned, in fixed point, into `acc`; the per-gridpoint and per-contact sums are reset.
void flush_gridpoint_work(GridpointWork& w, std::span<const std::uint8_t> owned, double scale, EnergyPartials& acc);
void flush_contact_work(const Contacts& c, std::vector<double>& slip, std::vector<double>& release,
                        std::span<const std::uint8_t> owned, double scale, EnergyPartials& acc);

// Kinetic energy that a change of inertial masses (old -> new) gives the free dofs of owned gridpoints.
void accumulate_mass_change(const Gridpoints& p, std::span<const double> old_mass, std::span<const double> new_mass,
                            std::span<const std::uint8_t> owned, double scale, EnergyPartials& acc);

// Stored energies, J/m: elastic strain energy of zone e (current area, its material's E and nu; the
// elastic part of an elasto-plastic zone's stress), spring energy of contact i (fn^2 / 2 kn L +
// fs^2 / 2 ks L), kinetic energy of gridpoint i's free dofs.
double zone_strain_energy(const Model& m, std::size_t e);
double contact_strain_energy(const Model& m, std::size_t i);
double free_kinetic_energy(const Gridpoints& p, std::span<const double> inertial_mass, std::size_t i);

}  // namespace archdem
