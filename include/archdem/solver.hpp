#pragma once
// The solver: the explicit step (one short function, a timer per phase) and the stages of a case.
#include <array>
#include <chrono>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "archdem/case.hpp"
#include "archdem/communicator.hpp"
#include "archdem/damping_servo.hpp"
#include "archdem/energy.hpp"
#include "archdem/energy_budget.hpp"
#include "archdem/kernels.hpp"
#include "archdem/load_monitor.hpp"
#include "archdem/overlap_stats.hpp"

namespace archdem {

struct EndOfStepMax;  // src/solver/end_of_step_max.hpp

enum Phase { kPhaseHaloForward, kPhaseZones, kPhaseContacts, kPhaseIntegrate, kPhaseReduce, kPhaseDetect,
             kPhaseCount };
const char* phase_name(int p);

struct StageResult {
  std::string name;
  std::int64_t steps = 0;
  bool reached = false;     // equilibrium reached / loading criterion met
  double final_ratio = 0;
  std::string stop_reason;  // "equilibrium", "displacement limit", "load drop", "step limit"
};

struct History {
  std::string name;
  std::vector<double> values;
};

// Hooks a parallel run plugs in; the serial solver leaves them empty.
// With hooks set, the solver treats gridpoints it does not own as ghosts: their forces, masses and
// motion are never trusted (they are overwritten by halo_forward, called right after integration),
// they take no part in the time step, the instability check or any global sum (docs/parallel.md).
struct SolverHooks {
  std::function<void(Model&)> halo_forward;   // ghost gridpoint state (x, v, u) up to date
  std::function<void(Model&)> after_detect;   // rebuild halo after re-detection
  std::function<bool(Index)> owns_gridpoint;  // which gridpoints this rank owns (all when empty)
  // Called (collectively) before every re-detection. May replace the local model (new gridpoint and
  // block sets); then it maps each per-gridpoint array in `gp_arrays` (indexed by the old local
  // gridpoints) onto the new local gridpoints by global id and returns true.
  std::function<bool(Model&, std::span<std::vector<double>* const> gp_arrays)> before_detect;
};

// What a run needs, besides the model, to continue exactly where it was (checkpoint / restart).
// Per-gridpoint and per-block arrays follow the (local) model's order.
struct SolverState {
  std::int64_t step = 0, remaps = 0;
  double time = 0, dt = 0, alpha = 0, ratio = 1, ke = 0, peak_load = 0, disp_at_peak = 0;
  double drop_since = -1;  // platen travel at which the load-drop condition began to hold (-1: not now)
  // Loading stages: the load smoothed over platen travel (Solver::smoothed_load) and the travel of its
  // last update (-1: no sample yet).
  double load_smooth = 0, load_smooth_at = -1;
  double peak_raw = 0;  // largest raw load sample of the loading stage
  // Global maxima of the adaptive-damping terms of the last step: the fixed-point scale of the next
  // step's damping sums (docs/parallel.md, "Reductions per step"). 0: none (the first step re-sums).
  std::array<double, 2> damping_bound{};
  // Upper bound of the adaptive damping coefficient after the first equilibrium: 2 omega_1, critical
  // damping of the fundamental mode (Solver::alpha_cap); 0 before it is known.
  double alpha_cap = 0;
  // Sum over steps of sqrt(2) x the largest maximum-norm move of a gridpoint: a bound on any gridpoint's
  // displacement between two steps, the clock of sleeping open contacts (update_contact_geometry), m.
  double travel = 0;
  std::vector<double> gravity_mass, inertial_mass;  // per gridpoint
  std::vector<double> uacc;                                            // per block
  std::vector<History> histories;
  // The energy budget (Solver::energy_total): [scale exponent, first step counted (-1: a term went out
  // of range, the budget is unknown), then per channel the high and the low word of its fixed-point
  // total]. Empty: not known (an older checkpoint).
  std::vector<std::int64_t> energy;
};

class Solver {
 public:
  Solver(CaseSpec& c, Communicator& comm, SolverHooks hooks = {});
  // Restart: the model (with its contacts) and `state` continue a run; no initialisation, no
  // detection (after_detect is called to let a parallel run filter the contacts).
  Solver(CaseSpec& c, Communicator& comm, SolverHooks hooks, const SolverState& state);
  SolverState state() const;

  // Masses, initial contact detection, time step. Called by the constructor.
  void initialise();
  // One explicit step. When `measure` is set, the unbalanced-force ratio of this step is computed.
  void step(bool measure);
  // Runs stage steps first_step, first_step + 1, ... (first_step > 1 resumes an interrupted stage:
  // no stage set-up); at most step_budget of them when >= 0.
  StageResult run_stage(const StageSpec& s, std::int64_t step_budget = -1, std::int64_t first_step = 1);
  std::vector<StageResult> run_all(std::int64_t max_steps = -1);

  double dt() const { return dt_; }
  double time() const { return time_; }
  std::int64_t steps() const { return step_; }
  double ratio() const { return ratio_; }
  double alpha() const { return damping_.alpha; }
  // The adaptive damping's upper bound 2 omega_1 (1/s) set at the end of the first equilibrium stage
  // from Rayleigh's quotient of the self-weight deflection; 0 until then (docs/theory.md, "Damping").
  double alpha_cap() const { return damping_.cap; }
  double kinetic_energy() const { return ke_; }
  // The energy budget (docs/theory.md, "Energy"), J/m per unit width: the total of a channel since
  // energy_from_step(), summed over ranks at the last ratio check or history record (collective
  // flush_energy() brings it up to date). Stored energies are in the histories (energy_store_name).
  // NaN once a term went beyond the fixed-point range (energy_from_step() is then -1).
  double energy_total(int channel) const;
  std::int64_t energy_from_step() const { return energy_.from_step(step_); }
  void flush_energy();  // collective
  // The budget at the last history record, by name (J/m): the channels, the stored energies, and
  // zone_dissipated (zone work - zone strain energy: plastic work), contact_generated (contact strain
  // energy + slip + release - contact work: what the contact model created, by re-detections and
  // length changes, or lost at contacts that closed between two steps; 0 for a conservative model)
  // and balance_error (supplied - absorbed - kinetic; round-off).
  // Meaningful as a balance when energy_from_step() is 0 (a run restarted from a checkpoint written
  // before the budget existed counts from the restart, its stored energies from the start).
  std::vector<std::pair<std::string, double>> energy_budget() const;
  const std::vector<History>& histories() const { return histories_; }
  const std::array<double, kPhaseCount>& phase_seconds() const { return phase_s_; }
  std::int64_t remaps() const { return remaps_; }
  // Deepest contact overlap (-gap, m) seen at the re-detections since the run (or its restart) began,
  // and the step: the contact geometry assumes overlaps below the rounding length d (a rounded
  // corner sunk deeper can reach past B's rounded corner). Observation only: the run is unchanged.
  double max_overlap() const { return overlap_.max; }
  std::int64_t max_overlap_step() const { return overlap_.step; }
  double max_overlap_at_peak() const { return overlap_.at_peak; }  // max_overlap() when the peak was set
  // Steps whose damping sums outgrew the last step's bound and were summed again (two more collectives).
  std::int64_t damping_resums() const { return damping_.resums; }
  // Load on a group (full width, N): minus the sum of the y reactions, positive when pushing down.
  double group_load_y(const std::string& group);
  double group_displacement_y(const std::string& group);  // mean uy of the group, m
  // The load of the loading group smoothed over platen travel (exponential mean over a travel of
  // kLoadSmoothFraction of the stage's displacement limit, docs/theory.md "Peak load"): single-sample
  // spikes of the contact chatter do not set the peak or the load-drop stop. N, full width.
  double smoothed_load() const { return load_.smooth; }
  double load() const { return load_.raw; }  // raw load of the latest check of a loading stage, N
  // Peak of smoothed_load() in the current loading stage, and the largest raw sample.
  double peak_load() const { return load_.peak; }
  double peak_load_raw() const { return load_.peak_raw; }
  double displacement_at_peak() const { return load_.travel_at_peak; }
  std::function<void(const StageSpec&, const Solver&)> progress;  // called at every ratio check
  // Called (on every rank) after the stop criteria of every ratio check at stage step k with
  // k % ratio_interval == 0 that did not end the stage; returning true interrupts the stage at once
  // (stop_reason "interrupted", no end-of-stage actions). Checkpoints are taken here.
  std::function<bool(const StageSpec&, std::int64_t k)> at_check;

 private:
  // The phases of step(), in order.
  std::span<double> clear_forces(bool measure);  // returns the force magnitudes to fill (measure steps)
  void zone_forces(std::span<double> fmag);
  void contact_geometry_and_forces(std::span<double> fmag);
  void compute_ratio_and_alpha(bool measure);
  void ratio_pass1();
  MotionStats integrate_step();
  void measure_owned_motion(MotionStats& motion) const;
  bool accumulate_remap_motion();
  EndOfStepMax end_of_step_max(bool measure, const MotionStats& motion, bool remap_due);
  void finish_ratio(const EndOfStepMax& eos);
  bool reduce_end_of_step(bool measure, const MotionStats& motion, bool remap_due);  // true: remap due
  void redetect();
  // A parallel run sums the kinetic energy of a measure step exactly (a serial one takes integrate's).
  bool exact_kinetic_energy(bool measure) const { return hooks_.owns_gridpoint && measure; }
  double kinetic_term(std::size_t i) const;

  // Stages.
  const GridpointGroup* start_stage(const StageSpec& s, bool resume);  // returns the loading group
  // The stop criteria of a ratio check; true when the stage ends (r.reached, r.stop_reason set).
  bool stage_check(const StageSpec& s, StageResult& r);
  // Loading stages, at every ratio check: the raw and smoothed load, the peak; returns the travel.
  double sample_load(const StageSpec& s);
  void hold_platen(const GridpointGroup& load);

  void update_timestep();
  void record_histories();
  void record_energy_histories();  // collective, called by record_histories
  void add_missing_energy_histories();  // restart from a checkpoint written before the budget existed
  // Instability guard: `worst` is the maximum over ranks of instability_measure (end-of-step max).
  double instability_measure(double max_move, Index gp) const;
  void check_motion(double max_move, Index gp, double worst);
  void size_gridpoint_arrays();
  // From a mask refreshed whenever the local model changes (size_gridpoint_arrays): the hot loops
  // must not call a std::function per gridpoint.
  bool owned(std::size_t i) const { return owned_mask_.empty() || owned_mask_[i] != 0; }
  std::span<const std::uint8_t> owned_span() const { return owned_mask_; }
  void check_materials() const;
  // f(member of the solver, member of SolverState) for every restartable scalar and the histories:
  // one list for state() and the restart constructor (solver.cpp).
  template <class Self, class State, class F>
  static void for_each_state_field(Self& solver, State& state, F&& f);

  CaseSpec& c_;
  Model& m_;
  Communicator& comm_;
  SolverHooks hooks_;
  std::vector<double> gravity_mass_, inertial_mass_, stiffness_, fmag_, uacc_;
  std::vector<std::uint8_t> owned_mask_;  // empty: every gridpoint is owned (serial)
  ZoneScratch zone_scratch_;              // work arrays of the zone kernel (nodal mixed discretization)
  std::vector<double> unstable_move_;  // per gridpoint: a move per step beyond this is an instability
  double dt_ = 0, time_ = 0, ratio_ = 1, ke_ = 0, travel_ = 0;
  std::int64_t step_ = 0, remaps_ = 0;
  std::vector<History> histories_;
  std::array<double, kPhaseCount> phase_s_{};
  // The stage policies (their own units): the damping servo, the loading stage's load and its drop
  // stop, the energy budget, the overlap statistics.
  DampingServo damping_;
  LoadMonitor load_;
  LoadDropStop load_drop_;
  EnergyBudget energy_;
  OverlapStats overlap_;
  // The unbalanced-force ratio (docs/parallel.md, "Reductions per step"): on measure steps the local
  // parts (largest unbalanced force, typical force sum and count) wait for the end of the step, where
  // they join the kinetic energy.
  double fmax_ = 0;
  ExactSum measure_sums_{3};  // typical force, count, kinetic energy
  std::vector<double> fz_x_, fz_y_;  // the step's zone forces (the energy budget's zone work)
};

}  // namespace archdem
