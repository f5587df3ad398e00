// Coulomb-slip joint law of a point contact (paper 2.2, eqs 3-5; UDEC's "joint area contact
// Coulomb slip" model). Equations and the failure logic: docs/theory-contacts.md.
#include <cmath>
#include <limits>

#include "archdem/contact_law.hpp"
#include "archdem/model.hpp"

namespace archdem {

JointLawConstants joint_law_constants(const JointMaterial& j) {
  JointLawConstants k;
  k.tan_phi = std::tan(deg2rad(j.friction_deg));
  k.tan_phi_res = std::tan(deg2rad(j.friction_res_deg));
  k.tan_psi = std::tan(deg2rad(j.dilation_deg));
  return k;
}

double open_margin(const JointMaterial& j, bool failed, double overlap, double dilation) {
  // No force while kn (overlap + dilation) L < -ft L, ft the tension it still holds (the branches of
  // coulomb_slip below with s.failed or ft = 0). A never-bonded contact (tension 0) that opens is
  // marked failed in that very step, and from then on holds the residual tension: so ft = tension_res
  // in both cases, or the margin would count tension_res / kn too much.
  if (!failed && j.tension != 0.0) return -std::numeric_limits<double>::infinity();
  return -overlap - dilation - j.tension_res / j.kn;
}

void coulomb_slip(const JointMaterial& j, double length, double overlap, double dus, ContactLawState& s) {
  coulomb_slip(j, joint_law_constants(j), length, overlap, dus, s);
}

void coulomb_slip(const JointMaterial& j, const JointLawConstants& k, double length, double overlap, double dus,
                  ContactLawState& s) {
  s.us += dus;
  s.dissipated = 0.0;
  s.released = 0.0;
  // Energy a contact whose forces drop to zero this step (it opens, or its bond breaks) dissipates: the
  // work its springs absorb over the step by the trapezoidal rule (the mean of the old force and zero
  // over the step's displacement) plus the energy they held. For the total-form normal spring that is
  // fn_old (overlap_new + dilation) / 2 (the old overlap cancels), for the shear spring
  // fs_old^2 / 2 ks L - fs_old dus / 2. Elastic steps dissipate nothing under that rule, exactly.
  auto released = [&](double fn_trial) {
    const double ks_l = j.ks * length, kn_l = j.kn * length;
    double e = kn_l > 0 ? 0.5 * s.fn * fn_trial / kn_l : 0.0;
    if (ks_l > 0) e += 0.5 * s.fs * s.fs / ks_l - 0.5 * s.fs * dus;
    return e;
  };
  // Normal: total form, so the normal force follows the geometry exactly (no drift). Dilation from
  // earlier slip adds to the closure the joint has to accommodate.
  double fn = j.kn * (overlap + s.dilation) * length;
  const double ft = s.failed ? j.tension_res : j.tension;
  if (!s.failed && fn < -ft * length) {
    // Tension beyond the bond strength: the bond breaks, the gap opens.
    s.released = released(fn);
    s.fn = 0.0;
    s.fs = 0.0;
    s.failed = 1;
    s.state = static_cast<std::uint8_t>((s.state | kContactTension | kContactOpen) & ~kContactSlipNow);
    return;
  }
  // A broken (or never bonded, ft = 0) contact transmits no tension beyond its residual strength:
  // with f_t,res = 0 any separation carries nothing.
  if ((s.failed || ft == 0.0) && (ft == 0.0 ? fn <= 0.0 : fn < -ft * length)) {
    if (s.fn != 0.0 || s.fs != 0.0) s.released = released(fn);
    s.fn = 0.0;
    s.fs = 0.0;
    s.state = static_cast<std::uint8_t>((s.state | kContactOpen) & ~kContactSlipNow);
    return;
  }
  s.state = static_cast<std::uint8_t>(s.state & ~kContactOpen);

  // Shear: incremental elastic predictor, Coulomb limit with the normal force of this step.
  const double ks_l = j.ks * length;
  double fs = s.fs - ks_l * dus;
  const double c = s.failed ? j.cohesion_res : j.cohesion;
  const double tan_phi = s.failed ? k.tan_phi_res : k.tan_phi;
  const double fs_max = c * length + fn * tan_phi;
  if (std::abs(fs) > fs_max) {
    const double excess = std::abs(fs) - fs_max;  // plastic part of the trial force
    fs = std::copysign(fs_max, fs);
    // Work the shear force absorbed over dus (trapezoidal: the mean of the old and new force, the rule
    // under which an elastic step stores exactly what it absorbs) minus the change of stored energy.
    if (ks_l > 0) s.dissipated = -0.5 * (s.fs + fs) * dus - 0.5 * (fs * fs - s.fs * s.fs) / ks_l;
    s.state = static_cast<std::uint8_t>(s.state | kContactSlipNow | kContactSlipPast);
    s.failed = 1;  // strengths are residual from the next step on
    if (j.dilation_deg != 0.0 && ks_l > 0.0) {
      // UDEC dilation: du_n = |dus_plastic| tan(psi) with |dus_plastic| = excess / (ks L); the joint
      // wants to open, so under confinement the normal force rises by kn L du_n.
      const double dun = excess / ks_l * k.tan_psi;
      s.dilation += dun;
      fn += j.kn * dun * length;
    }
  } else {
    s.state = static_cast<std::uint8_t>(s.state & ~kContactSlipNow);
  }
  s.fn = fn;
  s.fs = fs;
}

}  // namespace archdem
