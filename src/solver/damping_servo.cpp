// The adaptive damping's servo and its upper bound (damping_servo.hpp).
#include "archdem/damping_servo.hpp"

#include <algorithm>
#include <cmath>

namespace archdem {

// Adaptive mass-proportional damping, Cundall's servo ("auto" damping of UDEC): alpha is adjusted
// every step so that the power absorbed by damping, P = sum alpha m v^2, stays at a fixed share of
// the rate of change of kinetic energy, E' = sum |v . F - alpha m v^2| (per degree of freedom, from
// eq 7), over free dofs. In steady motion (a platen driven at constant velocity) E' -> 0 and alpha
// falls, so damping does not resist the loading itself (docs/theory.md, "Damping").
// One pass and one integer-sum collective: the fixed-point scale comes from the last step's global
// maxima (`bound`, from the end-of-step max); when a term outgrew it, a re-sum at a fresh scale
// (docs/parallel.md, "Reductions per step"). Each term is evaluated once.
void DampingServo::update(const Gridpoints& p, std::span<const double> inertial_mass,
                          std::span<const std::uint8_t> owned, double dt, Communicator& comm) {
  const std::size_t n = p.size();
  term_a_.resize(n);
  term_b_.resize(n);
  ExactSum sums(2);
  sums.scale_from_bound(bound);
  double* ta = term_a_.data();
  double* tb = term_b_.data();
  const double a = alpha;
  const double* mass = inertial_mass.data();
  const double* vx = p.vx.data();
  const double* vy = p.vy.data();
  const double* fx = p.fx.data();
  const double* fy = p.fy.data();
  const std::uint8_t* fixv = p.fix.data();
  const bool all_owned = owned.empty();
  const std::uint8_t* own_mask = owned.data();
  for (std::size_t i = 0; i < n; ++i) {
    // A fixed dof and a ghost gridpoint contribute a zero term: no change to the sums or maxima.
    const std::uint8_t fix = fixv[i];
    const double free_x = (fix & kFixX) ? 0.0 : 1.0, free_y = (fix & kFixY) ? 0.0 : 1.0;
    const double own = (all_owned || own_mask[i] != 0) ? 1.0 : 0.0;
    const double dx = a * mass[i] * vx[i] * vx[i];
    const double dy = a * mass[i] * vy[i] * vy[i];
    // damping power, |rate of change of kinetic energy|
    ta[i] = own * (free_x * dx + free_y * dy);
    tb[i] = own * (free_x * std::abs(vx[i] * fx[i] - dx) + free_y * std::abs(vy[i] * fy[i] - dy));
  }
  sums.observe_and_add(0, std::span<const double>(ta, n));
  sums.observe_and_add(1, std::span<const double>(tb, n));
  double out[2];
  if (!sums.finish_bounded(comm, out)) {
    ++resums;
    sums.agree_scale(comm);
    for (std::size_t i = 0; i < n; ++i) {
      sums.add(0, ta[i]);
      sums.add(1, tb[i]);
    }
    sums.finish(comm, out);
  }
  bound = {sums.local_max(0), sums.local_max(1)};  // global in the end-of-step max
  const double alpha_min = kFloor / dt;
  const double alpha_max = cap > 0 ? std::max(alpha_min, std::min(1.9 / dt, cap)) : 1.9 / dt;
  if (alpha < alpha_min) alpha = alpha_min;
  if (out[0] > kShare * out[1]) alpha /= kGain;
  else alpha *= kGain;
  alpha = std::clamp(alpha, alpha_min, alpha_max);
}

// Rayleigh's quotient with the static deflection u under self-weight as the trial shape (K u = F_g):
// omega_1^2 ~ u.K u / u.M u = sum m_g (g . u) / sum m |u|^2 over free dofs (m_g the real masses that
// carry gravity, m the inertial ones). An upper bound of the fundamental frequency, within 1 % for a
// bar under its own weight (sqrt(2.5) against pi/2 times c/L). Damping above 2 omega_1 overdamps every
// mode and only adds viscous resistance: with one global coefficient, a local self-excited oscillation
// (e.g. at a junction of Voronoi cells) drove the servo to 40x that and the force alpha m v on the fill
// moving with the platen into the measured load (docs/validation.md section 5).
void DampingServo::set_cap(const Model& m, std::span<const double> gravity_mass,
                           std::span<const double> inertial_mass, std::span<const std::uint8_t> owned,
                           Communicator& comm) {
  const Gridpoints& p = m.gp;
  const double gx = m.gravity_x, gy = m.gravity_y;
  auto terms = [&](std::size_t i, double& work, double& inertia) {
    work = inertia = 0;
    if (!owned.empty() && owned[i] == 0) return;
    if (!(p.fix[i] & kFixX)) { work += gravity_mass[i] * gx * p.ux[i]; inertia += inertial_mass[i] * p.ux[i] * p.ux[i]; }
    if (!(p.fix[i] & kFixY)) { work += gravity_mass[i] * gy * p.uy[i]; inertia += inertial_mass[i] * p.uy[i] * p.uy[i]; }
  };
  ExactSum s(2);
  for (std::size_t i = 0; i < p.size(); ++i) {
    double w, in;
    terms(i, w, in);
    s.observe(0, w);
    s.observe(1, in);
  }
  s.agree_scale(comm);
  for (std::size_t i = 0; i < p.size(); ++i) {
    double w, in;
    terms(i, w, in);
    s.add(0, w);
    s.add(1, in);
  }
  double out[2];
  s.finish(comm, out);
  if (out[0] > 0 && out[1] > 0 && std::isfinite(out[0] / out[1])) cap = 2.0 * std::sqrt(out[0] / out[1]);
}

}  // namespace archdem
