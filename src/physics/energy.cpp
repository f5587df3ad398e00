// The energy budget's kernels (include/archdem/energy.hpp; docs/theory.md, "Energy").
#include "archdem/energy.hpp"

#include <algorithm>
#include <cmath>

namespace archdem {

namespace {
// |v|^2 over the free dofs of gridpoint i (a fixed dof's motion is prescribed: no kinetic energy of
// its own in the budget, its work is the support's).
inline double free_speed2(const Gridpoints& p, std::size_t i) {
  double v2 = 0.0;
  if (!(p.fix[i] & kFixX)) v2 += p.vx[i] * p.vx[i];
  if (!(p.fix[i] & kFixY)) v2 += p.vy[i] * p.vy[i];
  return v2;
}
}  // namespace

const char* energy_channel_name(int channel) {
  static const char* names[] = {"energy_body_work", "energy_boundary_work", "energy_zone_work",
                                "energy_contact_work", "energy_damping", "energy_contact_slip",
                                "energy_contact_release", "energy_mass_scaling"};
  return names[channel];
}

const char* energy_store_name(int store) {
  static const char* names[] = {"energy_kinetic", "energy_zone_strain", "energy_contact_strain"};
  return names[store];
}

void flush_gridpoint_work(GridpointWork& w, std::span<const std::uint8_t> owned, double scale, EnergyPartials& acc) {
  const bool all = owned.empty();
  for (int k = 0; k < GridpointWork::kChannels; ++k) {
    std::vector<double>& v = w.w[k];
    std::int64_t sum = 0;
    for (std::size_t i = 0; i < v.size(); ++i)
      if (all || owned[i]) sum += energy_round(v[i] * scale, acc.out_of_range);
    acc.v[k] += sum;
    std::fill(v.begin(), v.end(), 0.0);
  }
}

void flush_contact_work(const Contacts& c, std::vector<double>& slip, std::vector<double>& release,
                        std::span<const std::uint8_t> owned, double scale, EnergyPartials& acc) {
  std::int64_t s = 0, r = 0;
  const bool all = owned.empty();
  const std::size_t n = std::min({c.size(), slip.size(), release.size()});
  for (std::size_t i = 0; i < n; ++i) {
    if (slip[i] == 0.0 && release[i] == 0.0) continue;
    if (!all && !owned[c.corner[i]]) continue;
    s += energy_round(slip[i] * scale, acc.out_of_range);
    r += energy_round(release[i] * scale, acc.out_of_range);
  }
  acc.v[kEnergyContactSlip] += s;
  acc.v[kEnergyContactRelease] += r;
  std::fill(slip.begin(), slip.end(), 0.0);
  std::fill(release.begin(), release.end(), 0.0);
}

void accumulate_mass_change(const Gridpoints& p, std::span<const double> old_mass, std::span<const double> new_mass,
                            std::span<const std::uint8_t> owned, double scale, EnergyPartials& acc) {
  std::int64_t sum = 0;
  const bool all = owned.empty();
  for (std::size_t i = 0; i < p.size() && i < old_mass.size() && i < new_mass.size(); ++i) {
    if (!all && !owned[i]) continue;
    const double dm = new_mass[i] - old_mass[i];
    if (dm == 0.0) continue;
    sum += energy_round(0.5 * dm * free_speed2(p, i) * scale, acc.out_of_range);
  }
  acc.v[kEnergyMassScaling] += sum;
}

double zone_strain_energy(const Model& m, std::size_t e) {
  const Zones& z = m.zones;
  const auto& g = z.gp[e];
  const double* x = m.gp.x.data();
  const double* y = m.gp.y.data();
  const double area = 0.5 * ((x[g[1]] - x[g[0]]) * (y[g[2]] - y[g[0]]) - (x[g[2]] - x[g[0]]) * (y[g[1]] - y[g[0]]));
  const ZoneMaterial& mat = m.zone_materials[z.material[e]];
  if (!(mat.young > 0)) return 0.0;
  // Isotropic elasticity, with the out-of-plane stress of plane strain: w = sigma : C^-1 : sigma / 2.
  const double sx = z.sxx[e], sy = z.syy[e], sz = z.szz[e], txy = z.sxy[e], nu = mat.poisson;
  const double w = (sx * sx + sy * sy + sz * sz - 2.0 * nu * (sx * sy + sy * sz + sz * sx) +
                    2.0 * (1.0 + nu) * txy * txy) /
                   (2.0 * mat.young);
  return w * area;
}

double contact_strain_energy(const Model& m, std::size_t i) {
  const Contacts& c = m.contacts;
  const JointMaterial& j = m.joint_materials[c.joint[i]];
  const double l = c.length[i];
  double e = 0.0;
  if (j.kn * l > 0) e += 0.5 * c.fn[i] * c.fn[i] / (j.kn * l);
  if (j.ks * l > 0) e += 0.5 * c.fs[i] * c.fs[i] / (j.ks * l);
  return e;
}

double free_kinetic_energy(const Gridpoints& p, std::span<const double> inertial_mass, std::size_t i) {
  return 0.5 * inertial_mass[i] * free_speed2(p, i);
}

}  // namespace archdem
