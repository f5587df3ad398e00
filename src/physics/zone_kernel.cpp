// The zone kernel: constant-strain triangles on the current configuration (large displacements of
// blocks, small strain within a zone), FLAC/UDEC style. Equations in docs/theory.md, "Zones".
#include <cmath>
#include <vector>

#include "archdem/kernels.hpp"
#include "archdem/zone_law.hpp"
#include "physics/mohr_coulomb_trial.hpp"

namespace archdem {

namespace {
// Shape-function gradients of a triangle: dN_i/dx = (y_j - y_k) / 2A, dN_i/dy = (x_k - x_j) / 2A.
struct TriangleGradients {
  double area;
  double bx[3], by[3];
};

inline TriangleGradients gradients(const double* x, const double* y, const std::array<Index, 3>& g) {
  const double xa = x[g[0]], ya = y[g[0]], xb = x[g[1]], yb = y[g[1]], xc = x[g[2]], yc = y[g[2]];
  const double two_a = (xb - xa) * (yc - ya) - (xc - xa) * (yb - ya);
  const double inv = 1.0 / two_a;
  TriangleGradients t;
  t.area = 0.5 * two_a;
  t.bx[0] = (yb - yc) * inv; t.by[0] = (xc - xb) * inv;
  t.bx[1] = (yc - ya) * inv; t.by[1] = (xa - xc) * inv;
  t.bx[2] = (ya - yb) * inv; t.by[2] = (xb - xa) * inv;
  return t;
}
// Velocity gradient L = sum_i v_i (x) grad N_i of a zone: lxx, lxy, lyx, lyy.
struct VelocityGradient {
  double xx = 0, xy = 0, yx = 0, yy = 0;
};
inline VelocityGradient velocity_gradient(const double* vx, const double* vy, const std::array<Index, 3>& g,
                                          const TriangleGradients& t) {
  VelocityGradient l;
  for (int i = 0; i < 3; ++i) {
    l.xx += vx[g[i]] * t.bx[i];
    l.xy += vx[g[i]] * t.by[i];
    l.yx += vy[g[i]] * t.bx[i];
    l.yy += vy[g[i]] * t.by[i];
  }
  return l;
}
}  // namespace

void zone_stress_and_forces(Model& m, double dt, std::span<double> fmag, ZoneFormulation f, ZoneScratch& s) {
  Zones& z = m.zones;
  Gridpoints& p = m.gp;
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* vx = p.vx.data();
  const double* vy = p.vy.data();
  double* fx = p.fx.data();
  double* fy = p.fy.data();
  const bool with_mag = !fmag.empty();
  const bool mixed = f == ZoneFormulation::NodalMixed;
  const std::size_t nz = z.size();
  // Law constants once per material (materials were checked when the solver was set up); the table
  // only grows, so the steady state does not allocate.
  static thread_local std::vector<ZoneLawConstants> law;
  law.resize(m.zone_materials.size());
  for (std::size_t k = 0; k < law.size(); ++k) law[k] = zone_law_constants(m.zone_materials[k]);

  const double* ev_node = nullptr;
  if (mixed) {
    // Pass 1: velocity gradients, and the area-weighted volumetric strain rate gathered at gridpoints
    // (zones in index order, so each gridpoint's sum has one order on any partition).
    s.ev_gp.assign(p.size(), 0.0);
    s.area_gp.assign(p.size(), 0.0);
    s.grad.resize(4 * nz);
    double* ev = s.ev_gp.data();
    double* ar = s.area_gp.data();
    double* gr = s.grad.data();
    for (std::size_t e = 0; e < nz; ++e) {
      const auto& g = z.gp[e];
      const TriangleGradients t = gradients(x, y, g);
      const VelocityGradient l = velocity_gradient(vx, vy, g, t);
      gr[4 * e] = l.xx; gr[4 * e + 1] = l.xy; gr[4 * e + 2] = l.yx; gr[4 * e + 3] = l.yy;
      const double a_ev = t.area * (l.xx + l.yy);
      for (int i = 0; i < 3; ++i) {
        ev[g[i]] += a_ev;
        ar[g[i]] += t.area;
      }
    }
    // Branch-free (a gridpoint of no zone divides by 1 and keeps its 0), so that the loop can be
    // vectorised: a division that depends on a branch cannot be.
    for (std::size_t i = 0; i < p.size(); ++i) {
      const bool has = ar[i] > 0;
      const double q = ev[i] / (has ? ar[i] : 1.0);
      ev[i] = has ? q : ev[i];
    }
    ev_node = ev;
  }

  for (std::size_t e = 0; e < nz; ++e) {
    const auto& g = z.gp[e];
    // Pass 2 recomputes the shape gradients (a few flops and one division) rather than storing seven
    // more doubles per zone from pass 1.
    const TriangleGradients t = gradients(x, y, g);
    // Velocity gradient (t - dt/2) on the geometry at t.
    VelocityGradient l;
    if (mixed) {
      const double* gr = s.grad.data() + 4 * e;
      l = {gr[0], gr[1], gr[2], gr[3]};
    } else {
      l = velocity_gradient(vx, vy, g, t);
    }
    const double lxx = l.xx, lxy = l.xy, lyx = l.yx, lyy = l.yy;
    Stress2D st{z.sxx[e], z.syy[e], z.sxy[e], z.szz[e]};
    // Jaumann rotation of the stress by the zone's rigid rotation increment (counter-clockwise).
    const double w = 0.5 * (lyx - lxy) * dt;
    const double sxx = st.xx, syy = st.yy, sxy = st.xy;
    st.xx = sxx - 2.0 * sxy * w;
    st.yy = syy + 2.0 * sxy * w;
    st.xy = sxy + (sxx - syy) * w;
    StrainIncrement de{lxx * dt, lyy * dt, 0.5 * (lxy + lyx) * dt};
    if (mixed) {
      // Swap the zone's own volumetric rate for the mean of its gridpoints' (in-plane isotropic part:
      // plane strain, e_zz = 0); the deviatoric part stays the zone's own.
      const double ev_mix = (ev_node[g[0]] + ev_node[g[1]] + ev_node[g[2]]) * (1.0 / 3.0);
      const double shift = 0.5 * (ev_mix - (lxx + lyy)) * dt;
      de.xx += shift;
      de.yy += shift;
    }
    const ZoneLawConstants& k = law[z.material[e]];
    std::uint8_t now = kZoneElastic;
    if (k.law == ZoneLaw::Elastic) {  // inline: most zones of a bridge are elastic masonry
      const double lambda_vol = k.lame * (de.xx + de.yy);
      st.xx += lambda_vol + k.two_g * de.xx;
      st.yy += lambda_vol + k.two_g * de.yy;
      st.xy += k.two_g * de.xy;
      st.zz += lambda_vol;
    } else if (k.law == ZoneLaw::MohrCoulomb) {
      // Inline: the trial and yield test here (the backfill's zones are mostly elastic), the return out
      // of line (mohr_coulomb_trial.hpp).
      now = detail::mohr_coulomb_update(k, de, st);
    } else {
      now = zone_law(k, de, st);
    }
    z.sxx[e] = st.xx; z.syy[e] = st.yy; z.sxy[e] = st.xy; z.szz[e] = st.zz;
    // "Now" bits are this step's; "past" bits accumulate (kZoneShearNow << 2 == kZoneShearPast).
    z.state[e] = static_cast<std::uint8_t>((z.state[e] & (kZoneShearPast | kZoneTensionPast)) | now | (now << 2));
    // Nodal forces: f_i = -A sigma grad(N_i), per unit width.
    for (int i = 0; i < 3; ++i) {
      const double gfx = -t.area * (st.xx * t.bx[i] + st.xy * t.by[i]);
      const double gfy = -t.area * (st.xy * t.bx[i] + st.yy * t.by[i]);
      fx[g[i]] += gfx;
      fy[g[i]] += gfy;
      if (with_mag) fmag[g[i]] += std::sqrt(gfx * gfx + gfy * gfy);
    }
  }
}

void lumped_masses(const Model& m, std::span<double> mass) {
  std::fill(mass.begin(), mass.end(), 0.0);
  const Zones& z = m.zones;
  for (std::size_t e = 0; e < z.size(); ++e) {
    const auto t = gradients(m.gp.x.data(), m.gp.y.data(), z.gp[e]);
    const double third = m.zone_materials[z.material[e]].density * t.area / 3.0;
    for (Index g : z.gp[e]) mass[g] += third;
  }
}

void nodal_stiffness_zones(const Model& m, std::span<double> k) {
  // Gershgorin bound of the assembled CST stiffness: row sums of |K_ij| are bounded by
  // A (lambda + 2G) (|N_i,x| + |N_i,y|) sum_j (|N_j,x| + |N_j,y|), so omega_max^2 <= max_i k_i / m_i.
  const Zones& z = m.zones;
  for (std::size_t e = 0; e < z.size(); ++e) {
    const auto t = gradients(m.gp.x.data(), m.gp.y.data(), z.gp[e]);
    const double pm = m.zone_materials[z.material[e]].p_modulus();
    double sum = 0;
    for (int j = 0; j < 3; ++j) sum += std::abs(t.bx[j]) + std::abs(t.by[j]);
    for (int i = 0; i < 3; ++i)
      k[z.gp[e][i]] += t.area * pm * (std::abs(t.bx[i]) + std::abs(t.by[i])) * sum;
  }
}

}  // namespace archdem
