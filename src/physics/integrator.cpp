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

MotionStats integrate(Model& m, std::span<const double> inertial_mass, double dt, double alpha,
                      double local_alpha) {
  Gridpoints& p = m.gp;
  MotionStats st;
  // eq 9: D1 = 1 - alpha dt / 2, D2 = 1 / (1 + alpha dt / 2).
  const double d1 = 1.0 - 0.5 * alpha * dt;
  const double d2 = 1.0 / (1.0 + 0.5 * alpha * dt);
  const std::size_t n = p.size();
  for (std::size_t i = 0; i < n; ++i) {
    const double mi = inertial_mass[i];
    const std::uint8_t fix = p.fix[i];
    double fx = p.fx[i], fy = p.fy[i];
    double vx, vy;
    if (fix & kFixX) {
      vx = p.vx_fix[i];
      p.rx[i] = -fx;  // the support supplies what the gridpoint does not get from its neighbours
    } else {
      if (local_alpha > 0 && p.vx[i] != 0.0) fx -= local_alpha * std::abs(fx) * (p.vx[i] > 0 ? 1.0 : -1.0);
      vx = (d1 * p.vx[i] + fx / mi * dt) * d2;
      p.rx[i] = 0.0;
    }
    if (fix & kFixY) {
      vy = p.vy_fix[i];
      p.ry[i] = -fy;
    } else {
      if (local_alpha > 0 && p.vy[i] != 0.0) fy -= local_alpha * std::abs(fy) * (p.vy[i] > 0 ? 1.0 : -1.0);
      vy = (d1 * p.vy[i] + fy / mi * dt) * d2;
      p.ry[i] = 0.0;
    }
    p.vx[i] = vx;
    p.vy[i] = vy;
    const double dx = vx * dt, dy = vy * dt;
    p.ux[i] += dx; p.uy[i] += dy;      // eq 10
    p.x[i] += dx;  p.y[i] += dy;       // eq 11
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

}  // namespace archdem
