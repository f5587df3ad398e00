#pragma once
// The physics kernels of one explicit step, as loops over structure-of-arrays data.
// No MPI, no I/O, no allocation. Summation order into each gridpoint is fixed: zones in index order
// (= global-id order), then contacts in index order, then body forces. This is what makes results
// independent of the partition (docs/parallel.md).
#include <span>
#include <vector>

#include "archdem/case.hpp"
#include "archdem/energy.hpp"
#include "archdem/model.hpp"

namespace archdem {

// Work arrays of the nodal-mixed zone kernel, owned by the caller and reused every step (the kernel
// only resizes them, so the steady state does not allocate).
struct ZoneScratch {
  std::vector<double> ev_gp;    // per gridpoint: sum of A e_v over its zones, then the nodal mean e_v
  std::vector<double> area_gp;  // per gridpoint: sum of A over its zones
  std::vector<double> grad;     // per zone: velocity gradient lxx, lxy, lyx, lyy (pass 1 -> pass 2)
};

// Zone kinematics and stresses: strain increment and rotation from velocities (t - dt/2) on the current
// geometry, Jaumann stress rotation, the zone law, and nodal forces -A sigma grad(N) added to gp.fx/fy.
// When `fmag` is not empty, the magnitude of each force contribution is added to fmag[gp] (for the
// unbalanced-force ratio).
// ZoneFormulation::NodalMixed (docs/theory-zone-laws.md, "Nodal mixed discretization"): the volumetric
// part of each zone's strain increment is replaced by the mean of its three gridpoints' area-weighted
// volumetric increments, which removes the volumetric locking of constant-strain triangles under
// isochoric plastic flow. A gridpoint's mean is exact only when all its zones are in the model: the
// decomposition holds a second layer of zones for this (docs/parallel.md).
void zone_stress_and_forces(Model& m, double dt, std::span<double> fmag, ZoneFormulation f, ZoneScratch& s);

// Contact forces: relative displacement increment at each contact from velocities, Coulomb-slip law,
// forces to the corner gridpoint and, by linear interpolation, to the two gridpoints of the facing edge.
// Each step a contact's `length` first moves 1/kContactLengthRelaxationSteps of the way to its
// `length_target` (first-order lag, time constant 100 steps). Why: the normal force is total,
// kn overlap L, so a length changed by a re-detection would change the force in one step and ring the
// corner (a ring-joint end doubled its share of the joint at a re-detection: 0.5 m/s oscillation).
// 100 steps is some 30 periods of the stiffest local mode (about 3.5 steps at the stable step), so the
// change reaches the corner quasi-statically, and it is short against the thousands of steps between
// re-detections of a quasi-static stage. docs/theory-contacts.md section 3.
inline constexpr double kContactLengthRelaxationSteps = 100.0;
// `dissipated`, `released` (empty, or one entry per contact): each contact's coulomb_slip outputs of
// this step (ContactLawState, J/m) are added to them (the energy budget's per-contact sums).
void contact_forces(Model& m, double dt, std::span<double> fmag, std::span<double> dissipated = {},
                    std::span<double> released = {});

// Gravity and applied loads (body forces use the real, unscaled mass `gravity_mass`).
void body_forces(Model& m, std::span<const double> gravity_mass, std::span<double> fmag);

// Nodal stiffness upper bound (Gershgorin row sums) from zones and from contacts (paper eq 12: K_N).
void nodal_stiffness_zones(const Model& m, std::span<double> k);
void nodal_stiffness_contacts(const Model& m, std::span<double> k);

// Lumped gridpoint masses from zone densities and areas (rho A / 3 per corner), per unit width.
void lumped_masses(const Model& m, std::span<double> mass);

// Time step of eq 12: dt = 2 f_R min_i sqrt(m_i / k_i) over gridpoints with k_i > 0.
double stable_timestep(std::span<const double> mass, std::span<const double> k, double factor);

// Open contacts sleep (update_contact_geometry with travel; docs/theory-contacts.md, "Sleeping open
// contacts"). The gap between A's rounded corner and B's rounded boundary changes by at most
// kContactSleepLipschitz times the largest displacement of a gridpoint: the corner point moves by that
// displacement, a rounded corner's arc by at most about 4x it (its tangent points by the move plus the
// change of d' plus d' times the turn of the edge, its bulge by d' times the change of the turning
// angle, d' <= half the shorter edge), B's rounded boundary likewise; about 10 in all, 16 with room
// (the unit test measures at most 1.6 on displaced Voronoi cells). An open contact with margin M (the
// closure the law needs before the force is non-zero) then cannot close before the solver's travel
// (a bound on the largest displacement since, sqrt(2) x the sum of the per-step maximum-norm moves)
// has grown by M / 16. A rounded corner that may switch between being measured from its arc and from
// its point (only farther than 2d from B, docs/theory-contacts.md) can jump by up to d: then the margin
// counts d less.
inline constexpr double kContactSleepLipschitz = 16.0;

struct MotionStats {
  double max_step_move = 0;  // largest |dx| of one gridpoint this step, m
  Index max_step_move_gp = -1;
  double ke = 0;             // kinetic energy per unit width, J/m
};

// Central-difference update (eqs 9-11) with mass-proportional damping alpha (eq 7), or local damping
// when local_alpha > 0, prescribed velocities on fixed dofs, reactions on fixed dofs.
// With `work` set, each gridpoint's work of the step is added to work->acc (energy.hpp, StepWork).
MotionStats integrate(Model& m, std::span<const double> inertial_mass, double dt, double alpha,
                      double local_alpha, const StepWork* work = nullptr);

}  // namespace archdem
