// The integrator: central differences (paper eqs 9-11) with mass-proportional damping (eq 7) or
// local non-viscous damping (Cundall 1989), body forces and the time step of eq 12.
#include <algorithm>
#include <cmath>
#include <limits>

#include "archdem/kernels.hpp"

namespace archdem {

void body_forces(Model& m, std::span<const double> gravity_mass, std::span<double> fmag) {
  Gridpoints& p = m.gp;
  const double gx = m.gravity_x, gy = m.gravity_y;
  const bool with_mag = !fmag.empty();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double bx = gravity_mass[i] * gx + p.fx_load[i];
    const double by = gravity_mass[i] * gy + p.fy_load[i];
    p.fx[i] += bx;
    p.fy[i] += by;
    if (with_mag) fmag[i] += std::sqrt(bx * bx + by * by);
  }
}

double stable_timestep(std::span<const double> mass, std::span<const double> k, double factor) {
  double r = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < mass.size(); ++i)
    if (k[i] > 0 && mass[i] > 0) r = std::min(r, mass[i] / k[i]);
  return 2.0 * factor * std::sqrt(r);
}

namespace {

// One loop for both: the energy budget's terms are computed from the same values as the update, and
// the plain step pays nothing for them.
template <bool kWork>
MotionStats integrate_impl(Model& m, std::span<const double> inertial_mass, double dt, double alpha,
                           double local_alpha, const StepWork* work) {
  Gridpoints& p = m.gp;
  MotionStats st;
  // eq 9: D1 = 1 - alpha dt / 2, D2 = 1 / (1 + alpha dt / 2).
  const double d1 = 1.0 - 0.5 * alpha * dt;
  const double d2 = 1.0 / (1.0 + 0.5 * alpha * dt);
  const std::size_t n = p.size();
  double *w_body = nullptr, *w_support = nullptr, *w_zones = nullptr, *w_contacts = nullptr, *w_damp = nullptr;
  const double *gm = nullptr, *fzx = nullptr, *fzy = nullptr, *fx_load = p.fx_load.data(), *fy_load = p.fy_load.data();
  double gx = 0, gy = 0;
  if constexpr (kWork) {
    gm = work->gravity_mass;
    fzx = work->fzx;
    fzy = work->fzy;
    gx = work->gravity_x;
    gy = work->gravity_y;
    w_body = work->acc->w[kEnergyBodyWork].data();
    w_support = work->acc->w[kEnergyBoundaryWork].data();
    w_zones = work->acc->w[kEnergyZoneWork].data();
    w_contacts = work->acc->w[kEnergyContactWork].data();
    w_damp = work->acc->w[kEnergyDamping].data();
  }
  for (std::size_t i = 0; i < n; ++i) {
    const double mi = inertial_mass[i];
    const std::uint8_t fix = p.fix[i];
    const double fx_total = p.fx[i], fy_total = p.fy[i];
    double fx = fx_total, fy = fy_total;
    const double vx_old = p.vx[i], vy_old = p.vy[i];
    double vx, vy;
    if (fix & kFixX) {
      vx = p.vx_fix[i];
      p.rx[i] = -fx;  // the support supplies what the gridpoint does not get from its neighbours
    } else {
      if (local_alpha > 0 && vx_old != 0.0) fx -= local_alpha * std::abs(fx) * (vx_old > 0 ? 1.0 : -1.0);
      vx = (d1 * vx_old + fx / mi * dt) * d2;
      p.rx[i] = 0.0;
    }
    if (fix & kFixY) {
      vy = p.vy_fix[i];
      p.ry[i] = -fy;
    } else {
      if (local_alpha > 0 && vy_old != 0.0) fy -= local_alpha * std::abs(fy) * (vy_old > 0 ? 1.0 : -1.0);
      vy = (d1 * vy_old + fy / mi * dt) * d2;
      p.ry[i] = 0.0;
    }
    p.vx[i] = vx;
    p.vy[i] = vy;
    const double dx = vx * dt, dy = vy * dt;
    p.ux[i] += dx; p.uy[i] += dy;      // eq 10
    p.x[i] += dx;  p.y[i] += dy;       // eq 11
    if constexpr (kWork) {
      // Work over the step at the mean velocity (docs/theory.md, "Energy"): with it a free dof's
      // 1/2 m v^2 changes by exactly the work of its unbalanced force minus the damping's.
      const double ux = 0.5 * (vx_old + vx) * dt, uy = 0.5 * (vy_old + vy) * dt;
      const double bx = gm[i] * gx + fx_load[i];
      const double by = gm[i] * gy + fy_load[i];
      const double zx = fzx[i], zy = fzy[i];
      w_body[i] += bx * ux + by * uy;
      w_zones[i] -= zx * ux + zy * uy;
      // The unbalanced force is zones + contacts + body forces: the contacts' share is the rest.
      w_contacts[i] -= (fx_total - zx - bx) * ux + (fy_total - zy - by) * uy;
      // Supports: the reaction's work; free dofs: the damping force's (total minus effective force
      // for local damping, alpha m v_mid for mass-proportional damping: the same in exact arithmetic).
      const double damp_x = local_alpha > 0 ? fx_total - fx : alpha * mi * 0.5 * (vx_old + vx);
      const double damp_y = local_alpha > 0 ? fy_total - fy : alpha * mi * 0.5 * (vy_old + vy);
      w_support[i] += ((fix & kFixX) ? -fx_total * ux : 0.0) + ((fix & kFixY) ? -fy_total * uy : 0.0);
      w_damp[i] += ((fix & kFixX) ? 0.0 : damp_x * ux) + ((fix & kFixY) ? 0.0 : damp_y * uy);
    }
    const double move = std::max(std::abs(dx), std::abs(dy));
    if (!(move <= st.max_step_move)) {  // also catches NaN
      st.max_step_move = move;
      st.max_step_move_gp = static_cast<Index>(i);
      if (std::isnan(move)) st.max_step_move = std::numeric_limits<double>::infinity();
    }
    st.ke += 0.5 * mi * (vx * vx + vy * vy);
  }
  return st;
}

}  // namespace

MotionStats integrate(Model& m, std::span<const double> inertial_mass, double dt, double alpha, double local_alpha,
                      const StepWork* work) {
  if (work && work->acc) return integrate_impl<true>(m, inertial_mass, dt, alpha, local_alpha, work);
  return integrate_impl<false>(m, inertial_mass, dt, alpha, local_alpha, nullptr);
}

}  // namespace archdem
