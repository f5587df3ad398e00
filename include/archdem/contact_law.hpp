#pragma once
// The contact law: Coulomb slip with tensile strength, cohesion, friction, dilation and residual
// strengths after failure (paper eqs 3-5). Stateless: all history lives in the arguments.
#include <cstdint>

#include "archdem/materials.hpp"

namespace archdem {

struct ContactLawState {
  double fn = 0;   // normal force, compression positive, N/m
  double fs = 0;   // shear force along the contact tangent, N/m
  double us = 0;   // accumulated shear displacement, m (for reports)
  std::uint8_t state = 0;   // ContactState bits
  std::uint8_t failed = 0;  // 1 once strengths are residual
  double dilation = 0;      // accumulated dilatant normal displacement |dus_plastic| tan(psi), m
  // Outputs of one update, J/m: the work the contact's forces absorbed over the step by the trapezoidal
  // rule minus the change of its spring energy (docs/theory.md, "Energy"), split by cause: `dissipated`
  // when it slips (friction work), `released` when its forces drop to zero (an opening, a broken bond:
  // the energy it held, and the rule's error at the jump). Exactly 0 in elastic steps.
  double dissipated = 0;
  double released = 0;
};

// One update. `overlap` = gap_ref - gap (m, positive = closing beyond the stress-free gap);
// `dus` = shear displacement increment this step (m); `length` = contact length (m).
// Normal force is total (fn = kn * (overlap + dilation) * length), shear incremental
// (dfs = -ks * dus * length). Details and the failure logic: docs/theory-contacts.md.
void coulomb_slip(const JointMaterial& j, double length, double overlap, double dus, ContactLawState& s);

// How much further a contact must close (m) before coulomb_slip gives it any force: positive while it
// is open by more than that, -inf while it may carry force or change state at any opening (an intact
// bond with tensile strength: it breaks once pulled beyond it). A never-bonded contact (tension 0) is
// marked failed by the first open step; the margin already counts the residual tension it then holds. `overlap` and `dilation` as in
// coulomb_slip. The twin of coulomb_slip's no-force branches (test ContactLaw.OpenMarginAgreesWithTheLaw);
// update_contact_geometry lets a contact with a positive margin sleep.
double open_margin(const JointMaterial& j, bool failed, double overlap, double dilation);

// Trigonometric constants of a joint material, computed once per material (not per contact per step).
struct JointLawConstants {
  double tan_phi = 0, tan_phi_res = 0, tan_psi = 0;
};
JointLawConstants joint_law_constants(const JointMaterial& j);

// The same update with the constants of j precomputed (bitwise the same result).
void coulomb_slip(const JointMaterial& j, const JointLawConstants& k, double length, double overlap, double dus,
                  ContactLawState& s);

}  // namespace archdem
