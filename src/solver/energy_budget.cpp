// The energy budget's exact totals, the stored energies and the budget by name (energy_budget.hpp).
#include "archdem/energy_budget.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace archdem {

namespace {
bool is_owned(std::span<const std::uint8_t> owned, std::size_t i) { return owned.empty() || owned[i] != 0; }
}  // namespace

// The fixed-point scale: a power of two that puts E_ref, a generous bound of the energies of a step
// (the largest nodal weight or load times the gridpoint count times the model's diagonal, or, without
// loads, 1e-6 of the largest zone's E x area per gridpoint, the energy of a 0.1 % strain), at 2^60
// units. Then a gridpoint's work in one step is resolved to 2^-60 E_ref. Resolution matters because
// the terms of a run coming to rest shrink below any grid, and rounding drops them with a bias (the
// damping's are all positive): at 2^-52 E_ref the elastic column's budget closed to 6e-9 of the work,
// at 2^-60 to 4e-13. A rank's integer partial of one ratio-check interval can hold 2 E_ref (beyond, or
// for a single term beyond 2^61 units, the budget is marked unknown), the totals any amount (two
// words). Global maxima and integer counts: the same scale on every rank and for every partition.
void EnergyBudget::start(const Model& m, std::span<const double> gravity_mass, std::span<const std::uint8_t> owned,
                         std::int64_t step, Communicator& comm) {
  const Gridpoints& p = m.gp;
  const double g = std::hypot(m.gravity_x, m.gravity_y);
  const double inf = std::numeric_limits<double>::infinity();
  double mx[6] = {0.0, 0.0, -inf, -inf, -inf, -inf};  // weight or load, E x area, x, -x, y, -y
  std::int64_t count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!is_owned(owned, i)) continue;
    ++count;
    mx[0] = std::max(mx[0], gravity_mass[i] * g + std::abs(p.fx_load[i]) + std::abs(p.fy_load[i]));
    mx[2] = std::max(mx[2], p.x[i]);
    mx[3] = std::max(mx[3], -p.x[i]);
    mx[4] = std::max(mx[4], p.y[i]);
    mx[5] = std::max(mx[5], -p.y[i]);
  }
  for (std::size_t e = 0; e < m.zones.size(); ++e)
    mx[1] = std::max(mx[1], m.zone_materials[m.zones.material[e]].young * std::abs(m.zones.area0[e]));
  comm.max(std::span<double>(mx, 6));
  comm.sum(std::span<std::int64_t>(&count, 1));
  const double diag = count > 0 ? std::hypot(mx[2] + mx[3], mx[4] + mx[5]) : 0.0;
  const double n = static_cast<double>(std::max<std::int64_t>(count, 1));
  double e_ref = std::max(mx[0] * n * diag, 1e-6 * mx[1] * n);
  if (!(e_ref > 0) || !std::isfinite(e_ref)) e_ref = 1.0;
  const std::int64_t exponent = 60 - std::ilogb(e_ref);
  words.assign(kStateSize, 0);
  words[0] = exponent;
  words[1] = step;
  scale_ = std::ldexp(1.0, static_cast<int>(exponent));
  partial_ = {};
}

bool EnergyBudget::resume() {
  if (words.size() != kStateSize) return false;
  scale_ = std::ldexp(1.0, static_cast<int>(words[0]));
  return true;
}

void EnergyBudget::add_mass_change(const Gridpoints& p, std::span<const double> old_mass,
                                   std::span<const double> new_mass, std::span<const std::uint8_t> owned) {
  if (scale_ > 0 && old_mass.size() == p.size()) accumulate_mass_change(p, old_mass, new_mass, owned, scale_, partial_);
}

void EnergyBudget::local(const Contacts& c, std::span<const std::uint8_t> owned, std::int64_t* v) {
  flush_gridpoint_work(work, owned, scale_, partial_);
  flush_contact_work(c, contact_slip, contact_release, owned, scale_, partial_);
  for (int k = 0; k < kEnergyChannels; ++k) v[k] = partial_.v[k];
  v[kEnergyChannels] = partial_.out_of_range;
  partial_ = {};
}

void EnergyBudget::apply(const std::int64_t* v) {
  bool overflow = v[kEnergyChannels] != 0;
  for (int k = 0; k < kEnergyChannels; ++k)
    overflow = overflow || v[k] > (std::int64_t{1} << 61) || v[k] < -(std::int64_t{1} << 61);
  if (overflow) words[1] = -1;
  if (words[1] < 0) return;
  for (int k = 0; k < kEnergyChannels; ++k) {
    std::int64_t& hi = words[2 + k];
    std::int64_t& lo = words[2 + kEnergyChannels + k];
    lo += v[k];
    const std::int64_t carry = lo >> kLowBits;  // floor division by 2^40
    hi += carry;
    lo -= carry * (std::int64_t{1} << kLowBits);
  }
}

void EnergyBudget::flush(const Contacts& c, std::span<const std::uint8_t> owned, Communicator& comm) {
  std::int64_t v[kWords];
  local(c, owned, v);
  comm.sum(std::span<std::int64_t>(v, kWords));
  apply(v);
}

double EnergyBudget::total(int channel) const {
  if (words.size() != kStateSize) return 0.0;
  if (words[1] < 0) return std::numeric_limits<double>::quiet_NaN();  // out of range: unknown
  const int e = static_cast<int>(words[0]);
  return std::ldexp(static_cast<double>(words[2 + channel]), kLowBits - e) +
         std::ldexp(static_cast<double>(words[2 + kEnergyChannels + channel]), -e);
}

void stored_energies(const Model& m, std::span<const double> inertial_mass, std::span<const std::uint8_t> owned,
                     Communicator& comm, double* out) {
  const Zones& z = m.zones;
  const Contacts& c = m.contacts;
  const Gridpoints& p = m.gp;
  auto zone_owned = [&](std::size_t e) {
    const auto& g = z.gp[e];
    Index low = g[0];
    for (int k = 1; k < 3; ++k)
      if (p.gid[g[k]] < p.gid[low]) low = g[k];
    return is_owned(owned, static_cast<std::size_t>(low));
  };
  ExactSum sums(kEnergyStores);
  for (int pass = 0; pass < 2; ++pass) {
    auto take = [&](int q, double v) { pass == 0 ? sums.observe(q, v) : sums.add(q, v); };
    for (std::size_t i = 0; i < p.size(); ++i)
      if (is_owned(owned, i)) take(kEnergyKinetic, free_kinetic_energy(p, inertial_mass, i));
    for (std::size_t e = 0; e < z.size(); ++e)
      if (zone_owned(e)) take(kEnergyZoneStrain, zone_strain_energy(m, e));
    for (std::size_t i = 0; i < c.size(); ++i)
      if (is_owned(owned, static_cast<std::size_t>(c.corner[i]))) take(kEnergyContactStrain, contact_strain_energy(m, i));
    if (pass == 0) sums.agree_scale(comm);
  }
  sums.finish(comm, std::span<double>(out, kEnergyStores));
}

// zone_dissipated: zone work - zone strain energy (plastic work). contact_generated: contact strain
// energy + slip + release - contact work, what the contact model created (by re-detections and length
// changes) or lost at contacts that closed between two steps; 0 for a conservative model.
// balance_error: supplied - absorbed - kinetic (round-off).
std::vector<std::pair<std::string, double>> energy_budget_summary(std::span<const double, kEnergyChannels> ch,
                                                                  std::span<const double, kEnergyStores> st) {
  std::vector<std::pair<std::string, double>> out;
  auto name = [](const char* n) { return std::string(n).substr(7); };  // without "energy_"
  for (int k = 0; k < kEnergyChannels; ++k) out.emplace_back(name(energy_channel_name(k)), ch[k]);
  for (int k = 0; k < kEnergyStores; ++k) out.emplace_back(name(energy_store_name(k)), st[k]);
  out.emplace_back("zone_dissipated", ch[kEnergyZoneWork] - st[kEnergyZoneStrain]);
  out.emplace_back("contact_generated",
                   st[kEnergyContactStrain] + ch[kEnergyContactSlip] + ch[kEnergyContactRelease] -
                       ch[kEnergyContactWork]);
  out.emplace_back("balance_error", ch[kEnergyBodyWork] + ch[kEnergyBoundaryWork] + ch[kEnergyMassScaling] -
                                        (st[kEnergyKinetic] + ch[kEnergyZoneWork] + ch[kEnergyContactWork] +
                                         ch[kEnergyDamping]));
  return out;
}

}  // namespace archdem
