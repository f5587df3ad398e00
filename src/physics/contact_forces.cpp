// The contact kernel: relative motion at each point contact -> Coulomb-slip law -> forces on the
// corner gridpoint and, by linear interpolation, on the gridpoints of the facing edge (paper 2.2).
#include <algorithm>
#include <cmath>
#include <vector>

#include "archdem/contact_law.hpp"
#include "archdem/kernels.hpp"

namespace archdem {

void contact_forces(Model& m, double dt, std::span<double> fmag, std::span<double> dissipated,
                    std::span<double> released) {
  Contacts& c = m.contacts;
  Gridpoints& p = m.gp;
  const bool with_mag = !fmag.empty();
  const std::size_t nc = c.size();
  const bool with_dissipation = !dissipated.empty() && released.size() == dissipated.size();
  // tan(phi), tan(phi_res), tan(psi) once per joint material; the table only grows (no allocation in
  // the steady state).
  static thread_local std::vector<JointLawConstants> law;
  law.resize(m.joint_materials.size());
  for (std::size_t j = 0; j < law.size(); ++j) law[j] = joint_law_constants(m.joint_materials[j]);
  for (std::size_t i = 0; i < nc; ++i) {
    const Index a = c.corner[i], b0 = c.e0[i], b1 = c.e1[i];
    const double xi = c.xi[i];
    const double nx = c.nx[i], ny = c.ny[i];
    const double tx = -ny, ty = nx;  // tangent: normal turned +90 degrees
    // Velocity of block B at the contact point, linear along the edge.
    const double vbx = (1.0 - xi) * p.vx[b0] + xi * p.vx[b1];
    const double vby = (1.0 - xi) * p.vy[b0] + xi * p.vy[b1];
    const double dus = ((p.vx[a] - vbx) * tx + (p.vy[a] - vby) * ty) * dt;
    double length = c.length[i];
    if (length != c.length_target[i]) {  // after a re-detection: follow the new length (kernels.hpp)
      const double target = c.length_target[i];
      length += (target - length) * (1.0 / kContactLengthRelaxationSteps);
      if (std::abs(target - length) <= 1e-9 * target) length = target;
      c.length[i] = length;
    }
    ContactLawState s{c.fn[i], c.fs[i], c.us[i], c.state[i], c.failed[i], c.dilation[i]};
    coulomb_slip(m.joint_materials[c.joint[i]], law[c.joint[i]], length, c.gap_ref[i] - c.gap[i], dus, s);
    c.fn[i] = s.fn; c.fs[i] = s.fs; c.us[i] = s.us; c.state[i] = s.state; c.failed[i] = s.failed;
    c.dilation[i] = s.dilation;
    if (with_dissipation) {
      dissipated[i] += s.dissipated;
      released[i] += s.released;
    }
    // Force on block A (compression pushes A away from B along n).
    const double fx = s.fn * nx + s.fs * tx;
    const double fy = s.fn * ny + s.fs * ty;
    p.fx[a] += fx;
    p.fy[a] += fy;
    p.fx[b0] -= (1.0 - xi) * fx;
    p.fy[b0] -= (1.0 - xi) * fy;
    if (b1 != b0) {
      p.fx[b1] -= xi * fx;
      p.fy[b1] -= xi * fy;
    }
    if (with_mag) {
      const double f = std::sqrt(fx * fx + fy * fy);
      fmag[a] += f;
      fmag[b0] += (1.0 - xi) * f;
      if (b1 != b0) fmag[b1] += xi * f;
    }
  }
}

void nodal_stiffness_contacts(const Model& m, std::span<double> k) {
  // A contact couples the corner with the two edge gridpoints: Gershgorin row sums are bounded by
  // 2 (kn + ks) L at the corner and at each edge gridpoint (weights <= 1, xi changes as blocks move).
  const Contacts& c = m.contacts;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const JointMaterial& j = m.joint_materials[c.joint[i]];
    const double kc = 2.0 * (j.kn + j.ks) * std::max(c.length[i], c.length_target[i]);  // bound over the lag
    k[c.corner[i]] += kc;
    k[c.e0[i]] += kc;
    if (c.e1[i] != c.e0[i]) k[c.e1[i]] += kc;
  }
}

}  // namespace archdem
