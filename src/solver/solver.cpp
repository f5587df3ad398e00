// The solver: the step and the stages. Physics in src/physics (kernels.hpp), detection in
// src/contact, communication behind Communicator / SolverHooks.
#include "archdem/solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "archdem/contact_detection.hpp"
#include "archdem/kernels.hpp"
#include "archdem/zone_law.hpp"
#include "solver/end_of_step_max.hpp"

namespace archdem {

namespace {
// Servo of the adaptive damping (docs/theory.md, "Damping"): target share of damping power in the
// rate of change of kinetic energy, gain per step, and the floor of alpha in units of 1/dt.
constexpr double kAutoDampingShare = 1.0;
constexpr double kAutoDampingGain = 1.02;
constexpr double kAutoDampingFloor = 1e-4;
constexpr double kAutoDampingStart = 0.19;
// The load-drop stop is armed only after the loaded group has travelled this share of the stage's
// displacement limit: the velocity jump at the start of loading gives a short load spike whose decay
// is not a collapse.
constexpr double kLoadDropMinTravel = 0.05;
// ... and it fires only once the load has stayed below the threshold over this share of the limit
// (0.8 mm of a 40 mm limit): single downward spikes of the contact chatter last far less.
constexpr double kLoadDropPersistTravel = 0.02;
// The load used for the peak and the load-drop stop is an exponential mean over this share of the
// displacement limit (0.1 mm of a 40 mm limit): the chatter spikes of the platen reaction last under a
// micrometre of travel (one history sample) and would otherwise set the peak (Voronoi fills: spikes
// of +25 % over the curve); the curve itself changes little over 0.1 mm near the peak.
constexpr double kLoadSmoothFraction = 0.0025;
using Clock = std::chrono::steady_clock;
struct PhaseTimer {
  double& acc;
  Clock::time_point t0 = Clock::now();
  ~PhaseTimer() { acc += std::chrono::duration<double>(Clock::now() - t0).count(); }
};
}  // namespace

const char* phase_name(int p) {
  static const char* names[] = {"halo-forward", "zones", "contacts", "integrate", "reductions", "detection"};
  static_assert(sizeof(names) / sizeof(names[0]) == kPhaseCount);
  return names[p];
}

Solver::Solver(CaseSpec& c, Communicator& comm, SolverHooks hooks)
    : c_(c), m_(c.model), comm_(comm), hooks_(std::move(hooks)) {
  check_materials();
  initialise();
}

// The kernels use precomputed law constants and do not check materials per zone and step: check
// them once here (the same InputErrors the laws raise).
void Solver::check_materials() const {
  for (const ZoneMaterial& zm : m_.zone_materials) check_zone_material(zm);
}

Solver::Solver(CaseSpec& c, Communicator& comm, SolverHooks hooks, const SolverState& st)
    : c_(c), m_(c.model), comm_(comm), hooks_(std::move(hooks)) {
  const std::size_t n = m_.gp.size();
  if (st.gravity_mass.size() != n || st.inertial_mass.size() != n ||
      st.uacc.size() != m_.blocks.size())
    throw InputError("restart state does not match the model (" + std::to_string(n) + " gridpoints, " +
                     std::to_string(m_.blocks.size()) + " blocks)");
  check_materials();
  gravity_mass_ = st.gravity_mass;
  size_gridpoint_arrays();
  inertial_mass_ = st.inertial_mass;
  uacc_ = st.uacc;
  for_each_state_field(*this, st, [](auto& member, const auto& saved) { member = saved; });
  if (hooks_.after_detect) hooks_.after_detect(m_);
  if (energy_.size() == 2 + 2 * kEnergyChannels) {
    energy_scale_ = std::ldexp(1.0, static_cast<int>(energy_[0]));
  } else {
    start_energy_budget();  // an older checkpoint: the budget counts from here (energy_from_step)
  }
  // The histories of an older checkpoint lack the energy ones: NaN for the records before.
  const std::size_t records = histories_.empty() ? 0 : histories_[0].values.size();
  auto ensure = [&](const char* name) {
    for (const History& h : histories_)
      if (h.name == name) return;
    histories_.push_back({name, std::vector<double>(records, std::numeric_limits<double>::quiet_NaN())});
  };
  for (int k = 0; k < kEnergyChannels; ++k) ensure(energy_channel_name(k));
  for (int k = 0; k < kEnergyStores; ++k) ensure(energy_store_name(k));
}

SolverState Solver::state() const {
  SolverState st;
  for_each_state_field(*this, st, [](const auto& member, auto& saved) { saved = member; });
  st.gravity_mass = gravity_mass_;
  st.inertial_mass = inertial_mass_;
  st.uacc = uacc_;
  return st;
}

// THE list of the solver's restartable values besides the per-gridpoint and per-block arrays (which
// the restart constructor checks against the model): f(solver member, SolverState member). state()
// and the restart constructor both go through it, so a value cannot be saved without being restored
// (session 4: the smoothed-load filter and the raw maximum were saved but not restored).
template <class Self, class State, class F>
void Solver::for_each_state_field(Self& sv, State& st, F&& f) {
  f(sv.step_, st.step);
  f(sv.remaps_, st.remaps);
  f(sv.time_, st.time);
  f(sv.dt_, st.dt);
  f(sv.alpha_, st.alpha);
  f(sv.ratio_, st.ratio);
  f(sv.ke_, st.ke);
  f(sv.peak_load_, st.peak_load);
  f(sv.disp_at_peak_, st.disp_at_peak);
  f(sv.drop_since_, st.drop_since);
  f(sv.load_smooth_, st.load_smooth);
  f(sv.load_smooth_at_, st.load_smooth_at);
  f(sv.peak_raw_, st.peak_raw);
  f(sv.damping_bound_, st.damping_bound);
  f(sv.alpha_cap_, st.alpha_cap);
  f(sv.travel_, st.travel);
  f(sv.histories_, st.histories);
  f(sv.energy_, st.energy);
}

void Solver::initialise() {
  const std::size_t n = m_.gp.size();
  gravity_mass_.assign(n, 0.0);
  lumped_masses(m_, gravity_mass_);
  m_.gp.mass = gravity_mass_;
  size_gridpoint_arrays();
  {
    PhaseTimer t{phase_s_[kPhaseDetect]};
    detect_contacts(m_, true);
    if (hooks_.after_detect) hooks_.after_detect(m_);
  }
  update_timestep();
  // The servo starts overdamped (alpha dt = 0.19): a load switched on at rest (gravity) would otherwise
  // overshoot its static response by up to 2x while alpha climbs, and crack joints that the static
  // state does not crack. The servo brings alpha down to its level within a few hundred steps.
  alpha_ = kAutoDampingStart / dt_;
  start_energy_budget();
  histories_.clear();
  histories_.push_back({"step", {}});
  histories_.push_back({"time", {}});
  for (const auto& h : c_.histories) histories_.push_back({h.name, {}});
  for (int k = 0; k < kEnergyChannels; ++k) histories_.push_back({energy_channel_name(k), {}});
  for (int k = 0; k < kEnergyStores; ++k) histories_.push_back({energy_store_name(k), {}});
}

// The fixed-point scale of the energy budget: a power of two that puts E_ref, a generous bound of the
// energies of a step (the largest nodal weight or load times the gridpoint count times the model's
// diagonal, or, without loads, 1e-6 of the largest zone's E x area per gridpoint, the energy of a 0.1 %
// strain), at 2^60 units. Then a gridpoint's work in one step is resolved to 2^-60 E_ref. Resolution
// matters because the terms of a run coming to rest shrink below any grid, and rounding drops them
// with a bias (the damping's are all positive): at 2^-52 E_ref the elastic column's budget closed to
// 6e-9 of the work, at 2^-60 to 4e-13. A rank's integer partial of one ratio-check interval can hold
// 2 E_ref (beyond, or for a single term beyond 2^61 units, flush_energy marks the budget unknown), the
// totals any amount (two words).
// Global maxima and integer counts: the same scale on every rank and for every partition.
void Solver::start_energy_budget() {
  const Gridpoints& p = m_.gp;
  const double g = std::hypot(m_.gravity_x, m_.gravity_y);
  const double inf = std::numeric_limits<double>::infinity();
  double mx[6] = {0.0, 0.0, -inf, -inf, -inf, -inf};  // weight or load, E x area, x, -x, y, -y
  std::int64_t count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!owned(i)) continue;
    ++count;
    mx[0] = std::max(mx[0], gravity_mass_[i] * g + std::abs(p.fx_load[i]) + std::abs(p.fy_load[i]));
    mx[2] = std::max(mx[2], p.x[i]);
    mx[3] = std::max(mx[3], -p.x[i]);
    mx[4] = std::max(mx[4], p.y[i]);
    mx[5] = std::max(mx[5], -p.y[i]);
  }
  for (std::size_t e = 0; e < m_.zones.size(); ++e)
    mx[1] = std::max(mx[1], m_.zone_materials[m_.zones.material[e]].young * std::abs(m_.zones.area0[e]));
  comm_.max(std::span<double>(mx, 6));
  comm_.sum(std::span<std::int64_t>(&count, 1));
  const double diag = count > 0 ? std::hypot(mx[2] + mx[3], mx[4] + mx[5]) : 0.0;
  const double n = static_cast<double>(std::max<std::int64_t>(count, 1));
  double e_ref = std::max(mx[0] * n * diag, 1e-6 * mx[1] * n);
  if (!(e_ref > 0) || !std::isfinite(e_ref)) e_ref = 1.0;
  const std::int64_t exponent = 60 - std::ilogb(e_ref);
  energy_.assign(2 + 2 * kEnergyChannels, 0);
  energy_[0] = exponent;
  energy_[1] = step_;
  energy_scale_ = std::ldexp(1.0, static_cast<int>(exponent));
  energy_partial_ = {};
}

// Totals as high and low words: total = hi 2^40 + lo, |lo| < 2^40 after each flush, so neither word can
// overflow in any run.
namespace {
constexpr int kEnergyLowBits = 40;
}

void Solver::flush_energy() {
  std::int64_t v[kEnergyWords];
  energy_local(v);
  comm_.sum(std::span<std::int64_t>(v, kEnergyWords));
  energy_apply(v);
}

// This rank's integers of the interval (the channels, then the out-of-range count); sums reset.
void Solver::energy_local(std::int64_t* v) {
  flush_gridpoint_work(work_, owned_span(), energy_scale_, energy_partial_);
  flush_contact_work(m_.contacts, contact_slip_, contact_release_, owned_span(), energy_scale_, energy_partial_);
  for (int k = 0; k < kEnergyChannels; ++k) v[k] = energy_partial_.v[k];
  v[kEnergyChannels] = energy_partial_.out_of_range;
  energy_partial_ = {};
}

// The interval's integers summed over ranks into the totals.
void Solver::energy_apply(const std::int64_t* v) {
  // A term or an interval beyond the fixed-point range is not physics (a diverging run, which the
  // instability check reports): the budget is marked unknown (energy_[1] = -1, totals NaN) for good.
  bool overflow = v[kEnergyChannels] != 0;
  for (int k = 0; k < kEnergyChannels; ++k)
    overflow = overflow || v[k] > (std::int64_t{1} << 61) || v[k] < -(std::int64_t{1} << 61);
  if (overflow) energy_[1] = -1;
  if (energy_[1] < 0) return;
  for (int k = 0; k < kEnergyChannels; ++k) {
    std::int64_t& hi = energy_[2 + k];
    std::int64_t& lo = energy_[2 + kEnergyChannels + k];
    lo += v[k];
    const std::int64_t carry = lo >> kEnergyLowBits;  // floor division by 2^40
    hi += carry;
    lo -= carry * (std::int64_t{1} << kEnergyLowBits);
  }
}

double Solver::energy_total(int channel) const {
  if (energy_.size() != 2 + 2 * kEnergyChannels) return 0.0;
  if (energy_[1] < 0) return std::numeric_limits<double>::quiet_NaN();  // out of range: unknown
  const int e = static_cast<int>(energy_[0]);
  return std::ldexp(static_cast<double>(energy_[2 + channel]), kEnergyLowBits - e) +
         std::ldexp(static_cast<double>(energy_[2 + kEnergyChannels + channel]), -e);
}

// Work arrays that follow the gridpoints and blocks of the (local) model; gravity_mass_ is set by the
// caller.
void Solver::size_gridpoint_arrays() {
  const std::size_t n = m_.gp.size();
  owned_mask_.clear();
  if (hooks_.owns_gridpoint) {
    owned_mask_.resize(n);
    for (std::size_t i = 0; i < n; ++i) owned_mask_[i] = hooks_.owns_gridpoint(static_cast<Index>(i)) ? 1 : 0;
  }
  term_a_.assign(n, 0.0);
  term_b_.assign(n, 0.0);
  fmag_.assign(n, 0.0);
  uacc_.assign(m_.blocks.size(), 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    if (gravity_mass_[i] > 0) continue;
    if (owned(i))
      throw InputError("gridpoint " + std::to_string(m_.gp.gid[i]) + " has no mass (belongs to no zone)");
    // A ghost may touch none of this rank's zones; its motion is overwritten by the halo exchange, a
    // placeholder mass only keeps the integration of it finite.
    gravity_mass_[i] = 1.0;
  }
  // A gridpoint moving more than 10% of its shortest zone edge in one step is not physics: at a stable
  // time step waves cross at most one zone per step and material velocities are far below wave speeds.
  // Reference geometry, so the limit does not depend on when the (local) model was built.
  unstable_move_.assign(n, std::numeric_limits<double>::infinity());
  for (const auto& g : m_.zones.gp)
    for (int i = 0; i < 3; ++i) {
      const Index a = g[i], b = g[(i + 1) % 3];
      const double l = std::hypot(m_.gp.x0[a] - m_.gp.x0[b], m_.gp.y0[a] - m_.gp.y0[b]);
      unstable_move_[a] = std::min(unstable_move_[a], 0.1 * l);
      unstable_move_[b] = std::min(unstable_move_[b], 0.1 * l);
    }
}

void Solver::update_timestep() {
  const std::size_t n = m_.gp.size();
  // The kinetic energy a change of inertial masses gives (density scaling, at re-detections).
  const std::vector<double> old_mass = inertial_mass_;
  stiffness_.assign(n, 0.0);
  nodal_stiffness_zones(m_, stiffness_);
  nodal_stiffness_contacts(m_, stiffness_);
  // Ghosts lack some of their zones and contacts: their bound is not theirs to give (their owner has it).
  for (std::size_t i = 0; i < n; ++i)
    if (!owned(i)) stiffness_[i] = 0.0;
  inertial_mass_ = gravity_mass_;
  const double f = c_.params.timestep_factor;
  if (c_.params.density_scaling > 0) {
    // Mass scaling for quasi-static stages: raise small nodal masses so that every gridpoint is stable
    // at the target step; gravity keeps the real masses (docs/theory.md, "Density scaling").
    const double target = c_.params.density_scaling;
    for (std::size_t i = 0; i < n; ++i)
      inertial_mass_[i] = std::max(gravity_mass_[i], stiffness_[i] * std::pow(target / (2.0 * f), 2));
  }
  if (energy_scale_ > 0 && old_mass.size() == n)
    accumulate_mass_change(m_.gp, old_mass, inertial_mass_, owned_span(), energy_scale_, energy_partial_);
  double dt = stable_timestep(inertial_mass_, stiffness_, f);
  comm_.min(std::span<double>(&dt, 1));
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("no stable time step: model has no stiffness");
  dt_ = dt;
}

// How far over its limit the worst owned gridpoint moved: -inf when none did, +inf for a non-finite move.
double Solver::instability_measure(double max_move, Index gp) const {
  const bool bad = gp >= 0 && !(max_move <= unstable_move_[gp]);
  if (!bad) return -std::numeric_limits<double>::infinity();
  return std::isfinite(max_move) ? max_move / unstable_move_[gp] : std::numeric_limits<double>::infinity();
}

// `worst` is the maximum over ranks of instability_measure, taken in the end-of-step max: the common
// case (no instability) costs no collective of its own.
void Solver::check_motion(double max_move, Index gp, double worst) {
  const double inf = std::numeric_limits<double>::infinity();
  if (!(worst > -inf)) return;
  // Every rank reports the same gridpoint: the worst offender (largest move over its limit, then the
  // highest rank), its details passed by max-reductions (-inf elsewhere).
  const double mine_worst = instability_measure(max_move, gp);
  double who = mine_worst > -inf && mine_worst == worst ? comm_.rank() : -1;
  comm_.max(std::span<double>(&who, 1));
  const bool mine = who == comm_.rank();
  double info[4] = {mine ? static_cast<double>(m_.gp.gid[gp]) : -inf,
                    mine ? static_cast<double>(m_.blocks.gid[m_.gp.block[gp]]) : -inf,
                    mine ? max_move : -inf, mine ? unstable_move_[gp] : -inf};
  comm_.max(std::span<double>(info, 4));
  std::ostringstream os;
  os << "numerical instability at step " << step_ << ": gridpoint " << static_cast<long long>(info[0])
     << " of block " << static_cast<long long>(info[1]) << " moved " << info[2] << " m in one step (limit "
     << info[3] << " m, 10% of its shortest zone edge); time step " << dt_
     << " s too large or the model is diverging";
  throw RunError(os.str());
}

// The phases of a step, in order; each is one call, timed by the phase it belongs to.
void Solver::step(bool measure) {
  const std::span<double> fmag = clear_forces(measure);
  {
    PhaseTimer t{phase_s_[kPhaseZones]};
    zone_forces(fmag);
  }
  {
    PhaseTimer t{phase_s_[kPhaseContacts]};
    contact_geometry_and_forces(fmag);
  }
  {
    PhaseTimer t{phase_s_[kPhaseIntegrate]};
    body_forces(m_, gravity_mass_, fmag);
  }
  {
    PhaseTimer t{phase_s_[kPhaseReduce]};
    compute_ratio_and_alpha(measure);
  }
  MotionStats motion;
  {
    PhaseTimer t{phase_s_[kPhaseIntegrate]};
    motion = integrate_step();
  }
  if (hooks_.halo_forward) {
    // Right after integration, so that ghosts are exact for the remap trigger, for detection and for
    // the next step (docs/parallel.md).
    PhaseTimer t{phase_s_[kPhaseHaloForward]};
    hooks_.halo_forward(m_);
  }
  if (hooks_.owns_gridpoint) measure_owned_motion(motion);
  const bool remap_due = accumulate_remap_motion();
  ke_ = motion.ke;
  bool remap;
  {
    PhaseTimer t{phase_s_[kPhaseReduce]};
    const EndOfStepMax eos = end_of_step_max(measure, motion, remap_due);
    check_motion(motion.max_step_move, motion.max_step_move_gp, eos.instability);
    remap = eos.remap > 0;
    damping_bound_ = {eos.damping_bound[0], eos.damping_bound[1]};
    // The largest move, Euclidean bound of the maximum-norm one: the same on every rank, so contacts
    // sleep at the same steps on any partition.
    travel_ += std::sqrt(2.0) * eos.max_move;
    if (measure) finish_ratio(eos);
  }
  ++step_;
  time_ += dt_;
  if (remap) {
    PhaseTimer t{phase_s_[kPhaseDetect]};
    redetect();
  }
}

// Forces zeroed; on measure steps the per-gridpoint force magnitudes too, which the kernels then add to.
std::span<double> Solver::clear_forces(bool measure) {
  Gridpoints& p = m_.gp;
  std::fill(p.fx.begin(), p.fx.end(), 0.0);
  std::fill(p.fy.begin(), p.fy.end(), 0.0);
  if (!measure) return {};
  std::fill(fmag_.begin(), fmag_.end(), 0.0);
  return fmag_;
}

void Solver::zone_forces(std::span<double> fmag) {
  const Gridpoints& p = m_.gp;
  zone_stress_and_forces(m_, dt_, fmag, c_.params.zone_formulation, zone_scratch_);
  fz_x_.assign(p.fx.begin(), p.fx.end());  // the zones' share, for the energy budget
  fz_y_.assign(p.fy.begin(), p.fy.end());
}

void Solver::contact_geometry_and_forces(std::span<double> fmag) {
  update_contact_geometry(m_, travel_);
  // Zero after every flush; a re-detection (which changes the contacts) comes right after one.
  contact_slip_.resize(m_.contacts.size(), 0.0);
  contact_release_.resize(m_.contacts.size(), 0.0);
  contact_forces(m_, dt_, fmag, contact_slip_, contact_release_);
}

MotionStats Solver::integrate_step() {
  const bool local = c_.params.damping == DampingKind::Local;
  const double alpha = local ? 0.0 : alpha_, local_alpha = local ? c_.params.local_damping : 0.0;
  work_.assign_if_resized(m_.gp.size());
  const StepWork work{fz_x_.data(), fz_y_.data(), gravity_mass_.data(), m_.gravity_x, m_.gravity_y, &work_};
  return integrate(m_, inertial_mass_, dt_, alpha, local_alpha, &work);
}

// Ghost motion before the exchange was not physics: the largest move of an owned gridpoint only.
void Solver::measure_owned_motion(MotionStats& st) const {
  const Gridpoints& p = m_.gp;
  st.max_step_move = 0;
  st.max_step_move_gp = -1;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!owned(i)) continue;
    const double move = std::max(std::abs(p.vx[i]), std::abs(p.vy[i])) * dt_;
    if (!(move <= st.max_step_move)) {
      st.max_step_move = std::isnan(move) ? std::numeric_limits<double>::infinity() : move;
      st.max_step_move_gp = static_cast<Index>(i);
    }
  }
}

// Remap trigger (eq 6): each block's largest corner motion accumulates; true once one exceeds
// remap_fraction x the rounding length.
bool Solver::accumulate_remap_motion() {
  const Gridpoints& p = m_.gp;
  bool remap = false;
  const double limit = c_.params.remap_fraction * m_.rounding;
  for (std::size_t b = 0; b < m_.blocks.size(); ++b) {
    double mx = 0;
    for (Index k = m_.blocks.ring_offset[b]; k < m_.blocks.ring_offset[b + 1]; ++k) {
      const Index g = m_.blocks.ring_gp[k];
      mx = std::max(mx, std::max(std::abs(p.vx[g]), std::abs(p.vy[g])));
    }
    uacc_[b] += mx * dt_;
    remap = remap || uacc_[b] > limit;
  }
  return remap;
}

// The kinetic energy of gridpoint i, both dofs (the exact sum of a parallel measure step).
double Solver::kinetic_term(std::size_t i) const {
  const Gridpoints& p = m_.gp;
  return 0.5 * inertial_mass_[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
}

// The end-of-step max, the one collective of this part of the step (docs/parallel.md, "Reductions
// per step"); on parallel measure steps the kinetic energy is summed exactly and joins its maxima.
EndOfStepMax Solver::end_of_step_max(bool measure, const MotionStats& motion, bool remap_due) {
  if (exact_kinetic_energy(measure))
    for (std::size_t i = 0; i < m_.gp.size(); ++i)
      if (owned(i)) measure_sums_.observe(2, kinetic_term(i));
  EndOfStepMax eos;
  eos.instability = instability_measure(motion.max_step_move, motion.max_step_move_gp);
  eos.remap = remap_due ? 1.0 : 0.0;
  eos.damping_bound[0] = damping_bound_[0];
  eos.damping_bound[1] = damping_bound_[1];
  eos.max_move = motion.max_step_move;
  eos.fmax = fmax_;
  for (int q = 0; q < 3; ++q) eos.measure_max[q] = measure_sums_.local_max(q);
  comm_.max(eos.span(measure));
  return eos;
}

// Pass 2 of the ratio's and kinetic energy's sums (forces and fmag_ are as before integration), at the
// scale of the maxima of `eos`; the unbalanced-force ratio from them.
void Solver::finish_ratio(const EndOfStepMax& eos) {
  const Gridpoints& p = m_.gp;
  const bool exact_ke = exact_kinetic_energy(true);
  measure_sums_.scale_from_max(eos.measure_max);
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!owned(i)) continue;
    if (p.fix[i] != kFixXY) {
      measure_sums_.add(0, fmag_[i]);
      measure_sums_.add(1, 1.0);
    }
    if (exact_ke) measure_sums_.add(2, kinetic_term(i));
  }
  double out[3];
  // The energy budget's integers ride on the same collective (checkpoints are taken at ratio checks:
  // the totals are whole there).
  std::int64_t ev[kEnergyWords];
  energy_local(ev);
  measure_sums_.finish(comm_, out, ev);
  energy_apply(ev);
  const double typical = out[1] > 0 ? out[0] / out[1] : 0.0;
  ratio_ = typical > 0 ? eos.fmax / typical : 0.0;
  if (exact_ke) ke_ = out[2];
  if (!std::isfinite(ratio_)) throw RunError("unbalanced-force ratio is not finite at step " + std::to_string(step_));
}

// Re-detection after the remap trigger: the budget flushed, the local model possibly replaced (a
// parallel run's repartition), the contacts detected again, the time step from the new contacts.
void Solver::redetect() {
  flush_energy();  // the contacts and the local gridpoints may change
  if (hooks_.before_detect) {
    // inertial_mass_ only so that the energy budget sees the old masses at the new local indices.
    std::vector<double>* arrays[] = {&gravity_mass_, &inertial_mass_};
    if (hooks_.before_detect(m_, arrays)) size_gridpoint_arrays();
  }
  detect_contacts(m_, false);
  if (hooks_.after_detect) hooks_.after_detect(m_);
  contact_slip_.assign(m_.contacts.size(), 0.0);
  contact_release_.assign(m_.contacts.size(), 0.0);
  std::fill(uacc_.begin(), uacc_.end(), 0.0);
  update_timestep();
  ++remaps_;
  observe_overlap();
}

void Solver::observe_overlap() {
  double deepest = 0.0;
  for (const double g : m_.contacts.gap) deepest = std::max(deepest, -g);
  comm_.max(std::span<double>(&deepest, 1));  // a ghost's contacts are its owner's too: max is exact
  if (deepest > max_overlap_) {
    max_overlap_ = deepest;
    max_overlap_step_ = step_;
  }
}

void Solver::compute_ratio_and_alpha(bool measure) {
  const Gridpoints& p = m_.gp;
  const std::size_t n = p.size();
  const bool adaptive = c_.params.damping == DampingKind::Adaptive;
  if (!adaptive) {
    alpha_ = 0.0;
    damping_bound_ = {0.0, 0.0};
  }
  if (measure) {
    // Unbalanced-force ratio: largest nodal unbalanced force over the mean typical nodal force, the
    // typical force at a gridpoint being the sum of the magnitudes of all forces on it. Here pass 1
    // (local maxima); the sums are finished at the end of the step, with the kinetic energy.
    measure_sums_ = ExactSum(3);
    fmax_ = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t fix = p.fix[i];
      if (!owned(i) || fix == kFixXY) continue;
      const double fx = (fix & kFixX) ? 0.0 : p.fx[i];
      const double fy = (fix & kFixY) ? 0.0 : p.fy[i];
      fmax_ = std::max(fmax_, std::hypot(fx, fy));
      measure_sums_.observe(0, fmag_[i]);
      measure_sums_.observe(1, 1.0);
    }
  }
  if (!adaptive) return;
  // Adaptive mass-proportional damping, Cundall's servo ("auto" damping of UDEC): alpha is adjusted
  // every step so that the power absorbed by damping, P = sum alpha m v^2, stays at a fixed share of
  // the rate of change of kinetic energy, E' = sum |v . F - alpha m v^2| (per degree of freedom, from
  // eq 7), over free dofs. In steady motion (a platen driven at constant velocity) E' -> 0 and alpha
  // falls, so damping does not resist the loading itself (docs/theory.md, "Damping").
  // One pass and one integer-sum collective: the fixed-point scale comes from the last step's global
  // maxima (damping_bound_, from the end-of-step max); when a term outgrew it, a re-sum at a fresh
  // scale (docs/parallel.md, "Reductions per step"). Each term is evaluated once.
  ExactSum sums(2);
  sums.scale_from_bound(damping_bound_);
  double* ta = term_a_.data();
  double* tb = term_b_.data();
  const double alpha = alpha_;
  const double* mass = inertial_mass_.data();
  const double* vx = p.vx.data();
  const double* vy = p.vy.data();
  const double* fx = p.fx.data();
  const double* fy = p.fy.data();
  const std::uint8_t* fixv = p.fix.data();
  for (std::size_t i = 0; i < n; ++i) {
    // A fixed dof and a ghost gridpoint contribute a zero term: no change to the sums or maxima.
    const std::uint8_t fix = fixv[i];
    const double free_x = (fix & kFixX) ? 0.0 : 1.0, free_y = (fix & kFixY) ? 0.0 : 1.0;
    const double own = owned(i) ? 1.0 : 0.0;
    const double dx = alpha * mass[i] * vx[i] * vx[i];
    const double dy = alpha * mass[i] * vy[i] * vy[i];
    // damping power, |rate of change of kinetic energy|
    ta[i] = own * (free_x * dx + free_y * dy);
    tb[i] = own * (free_x * std::abs(vx[i] * fx[i] - dx) + free_y * std::abs(vy[i] * fy[i] - dy));
  }
  sums.observe_and_add(0, std::span<const double>(ta, n));
  sums.observe_and_add(1, std::span<const double>(tb, n));
  double out[2];
  if (!sums.finish_bounded(comm_, out)) {
    ++damping_resums_;
    sums.agree_scale(comm_);
    for (std::size_t i = 0; i < n; ++i) {
      sums.add(0, ta[i]);
      sums.add(1, tb[i]);
    }
    sums.finish(comm_, out);
  }
  damping_bound_ = {sums.local_max(0), sums.local_max(1)};  // global in the end-of-step max
  const double alpha_min = kAutoDampingFloor / dt_;
  const double alpha_max = alpha_cap_ > 0 ? std::max(alpha_min, std::min(1.9 / dt_, alpha_cap_)) : 1.9 / dt_;
  if (alpha_ < alpha_min) alpha_ = alpha_min;
  if (out[0] > kAutoDampingShare * out[1]) alpha_ /= kAutoDampingGain;
  else alpha_ *= kAutoDampingGain;
  alpha_ = std::clamp(alpha_, alpha_min, alpha_max);
}

// Rayleigh's quotient with the static deflection u under self-weight as the trial shape (K u = F_g):
// omega_1^2 ~ u.K u / u.M u = sum m_g (g . u) / sum m |u|^2 over free dofs (m_g the real masses that
// carry gravity, m the inertial ones). An upper bound of the fundamental frequency, within 1 % for a
// bar under its own weight (sqrt(2.5) against pi/2 times c/L). Damping above 2 omega_1 overdamps every
// mode and only adds viscous resistance: with one global coefficient, a local self-excited oscillation
// (e.g. at a junction of Voronoi cells) drove the servo to 40x that and the force alpha m v on the fill
// moving with the platen into the measured load (docs/validation.md section 5).
void Solver::set_damping_cap() {
  const Gridpoints& p = m_.gp;
  const double gx = m_.gravity_x, gy = m_.gravity_y;
  auto terms = [&](std::size_t i, double& work, double& inertia) {
    work = inertia = 0;
    if (!owned(i)) return;
    if (!(p.fix[i] & kFixX)) { work += gravity_mass_[i] * gx * p.ux[i]; inertia += inertial_mass_[i] * p.ux[i] * p.ux[i]; }
    if (!(p.fix[i] & kFixY)) { work += gravity_mass_[i] * gy * p.uy[i]; inertia += inertial_mass_[i] * p.uy[i] * p.uy[i]; }
  };
  ExactSum s(2);
  for (std::size_t i = 0; i < p.size(); ++i) {
    double w, in;
    terms(i, w, in);
    s.observe(0, w);
    s.observe(1, in);
  }
  s.agree_scale(comm_);
  for (std::size_t i = 0; i < p.size(); ++i) {
    double w, in;
    terms(i, w, in);
    s.add(0, w);
    s.add(1, in);
  }
  double out[2];
  s.finish(comm_, out);
  if (out[0] > 0 && out[1] > 0 && std::isfinite(out[0] / out[1])) alpha_cap_ = 2.0 * std::sqrt(out[0] / out[1]);
}

double Solver::group_load_y(const std::string& name) {
  const GridpointGroup* g = c_.group(name);
  if (!g) throw InputError("unknown gridpoint group '" + name + "'");
  ExactSum s(1);
  for (Index i : g->gp)
    if (owned(i)) s.observe(0, m_.gp.ry[i]);
  s.agree_scale(comm_);
  for (Index i : g->gp)
    if (owned(i)) s.add(0, m_.gp.ry[i]);
  double out;
  s.finish(comm_, std::span<double>(&out, 1));
  return -out * m_.width;
}

double Solver::group_displacement_y(const std::string& name) {
  const GridpointGroup* g = c_.group(name);
  if (!g) throw InputError("unknown gridpoint group '" + name + "'");
  ExactSum s(2);
  for (Index i : g->gp)
    if (owned(i)) { s.observe(0, m_.gp.uy[i]); s.observe(1, 1.0); }
  s.agree_scale(comm_);
  for (Index i : g->gp)
    if (owned(i)) { s.add(0, m_.gp.uy[i]); s.add(1, 1.0); }
  double out[2];
  s.finish(comm_, out);
  return out[1] > 0 ? out[0] / out[1] : 0.0;
}

void Solver::record_histories() {
  histories_[0].values.push_back(static_cast<double>(step_));
  histories_[1].values.push_back(time_);
  record_energy_histories();
  for (std::size_t k = 0; k < c_.histories.size(); ++k) {
    const HistorySpec& h = c_.histories[k];
    double v = 0;
    switch (h.kind) {
      case HistoryKind::GroupReactionY: v = group_load_y(h.group); break;
      case HistoryKind::GroupDisplacementY: v = group_displacement_y(h.group); break;
      case HistoryKind::GridpointUy:
      case HistoryKind::GridpointUx: {
        // Exactly one rank owns the gridpoint; max over ranks of (value or -inf) picks it.
        const bool own = !hooks_.owns_gridpoint || hooks_.owns_gridpoint(h.gridpoint);
        double val = -std::numeric_limits<double>::infinity();
        if (own) val = h.kind == HistoryKind::GridpointUy ? m_.gp.uy[h.gridpoint] : m_.gp.ux[h.gridpoint];
        comm_.max(std::span<double>(&val, 1));
        v = val;
        break;
      }
      case HistoryKind::UnbalancedRatio: v = ratio_; break;
      case HistoryKind::DampingAlpha: v = alpha_; break;
      case HistoryKind::Time: v = time_; break;
      case HistoryKind::Step: v = static_cast<double>(step_); break;
      default: v = NAN;
    }
    histories_[k + 2].values.push_back(v);
  }
}

// The energy histories (collective): the channels' totals and the stored energies, exact sums over the
// owned gridpoints, the zones whose lowest-gid gridpoint is owned and the contacts whose corner is
// (each entity once, on any partition).
void Solver::record_energy_histories() {
  flush_energy();
  const Zones& z = m_.zones;
  const Contacts& c = m_.contacts;
  const Gridpoints& p = m_.gp;
  auto zone_owned = [&](std::size_t e) {
    const auto& g = z.gp[e];
    Index low = g[0];
    for (int k = 1; k < 3; ++k)
      if (p.gid[g[k]] < p.gid[low]) low = g[k];
    return owned(static_cast<std::size_t>(low));
  };
  ExactSum sums(kEnergyStores);
  for (int pass = 0; pass < 2; ++pass) {
    auto take = [&](int q, double v) { pass == 0 ? sums.observe(q, v) : sums.add(q, v); };
    for (std::size_t i = 0; i < p.size(); ++i)
      if (owned(i)) take(kEnergyKinetic, free_kinetic_energy(p, inertial_mass_, i));
    for (std::size_t e = 0; e < z.size(); ++e)
      if (zone_owned(e)) take(kEnergyZoneStrain, zone_strain_energy(m_, e));
    for (std::size_t i = 0; i < c.size(); ++i)
      if (owned(static_cast<std::size_t>(c.corner[i]))) take(kEnergyContactStrain, contact_strain_energy(m_, i));
    if (pass == 0) sums.agree_scale(comm_);
  }
  double stored[kEnergyStores];
  sums.finish(comm_, stored);
  const std::size_t base = 2 + c_.histories.size();
  for (int k = 0; k < kEnergyChannels; ++k) histories_[base + k].values.push_back(energy_total(k));
  for (int k = 0; k < kEnergyStores; ++k) histories_[base + kEnergyChannels + k].values.push_back(stored[k]);
}

std::vector<std::pair<std::string, double>> Solver::energy_budget() const {
  std::vector<std::pair<std::string, double>> out;
  const std::size_t base = 2 + c_.histories.size();
  auto last = [&](std::size_t k) {
    const auto& v = histories_[k].values;
    return v.empty() ? 0.0 : v.back();
  };
  double ch[kEnergyChannels], st[kEnergyStores];
  for (int k = 0; k < kEnergyChannels; ++k) ch[k] = last(base + k);
  for (int k = 0; k < kEnergyStores; ++k) st[k] = last(base + kEnergyChannels + k);
  auto name = [](const char* n) { return std::string(n).substr(7); };  // without "energy_"
  for (int k = 0; k < kEnergyChannels; ++k) out.emplace_back(name(energy_channel_name(k)), ch[k]);
  for (int k = 0; k < kEnergyStores; ++k) out.emplace_back(name(energy_store_name(k)), st[k]);
  out.emplace_back("zone_dissipated", ch[kEnergyZoneWork] - st[kEnergyZoneStrain]);
  out.emplace_back("contact_generated",
                   st[kEnergyContactStrain] + ch[kEnergyContactSlip] + ch[kEnergyContactRelease] -
                       ch[kEnergyContactWork]);
  out.emplace_back("balance_error", ch[kEnergyBodyWork] + ch[kEnergyBoundaryWork] + ch[kEnergyMassScaling] -
                                        (st[kEnergyKinetic] + ch[kEnergyZoneWork] + ch[kEnergyContactWork] +
                                         ch[kEnergyDamping]));
  return out;
}

double Solver::sample_load(const StageSpec& s) {
  load_raw_ = group_load_y(s.load_group);
  const double d = std::abs(group_displacement_y(s.load_group));
  peak_raw_ = std::max(peak_raw_, load_raw_);
  const double window = kLoadSmoothFraction * s.max_displacement;
  if (load_smooth_at_ < 0 || !(window > 0)) {
    load_smooth_ = load_raw_;
  } else {
    load_smooth_ += (load_raw_ - load_smooth_) * std::min(1.0, std::abs(d - load_smooth_at_) / window);
  }
  load_smooth_at_ = d;
  if (load_smooth_ > peak_load_) {
    peak_load_ = load_smooth_;
    disp_at_peak_ = d;
    max_overlap_at_peak_ = max_overlap_;
  }
  return d;
}

StageResult Solver::run_stage(const StageSpec& s, std::int64_t budget, std::int64_t first_step) {
  StageResult r;
  r.name = s.name;
  Gridpoints& p = m_.gp;
  const GridpointGroup* load = nullptr;
  const bool resume = first_step > 1;
  first_step = std::max<std::int64_t>(1, first_step);
  r.steps = first_step - 1;
  r.final_ratio = ratio_;
  if (s.kind == StageKind::Loading) {
    load = c_.group(s.load_group);
    if (!load) throw InputError("stage '" + s.name + "': unknown load group '" + s.load_group + "'");
  }
  if (load && !resume) {
    for (Index i : load->gp) {
      p.fix[i] = s.prescribe_x ? static_cast<std::uint8_t>(kFixXY) : static_cast<std::uint8_t>(p.fix[i] | kFixY);
      p.vx_fix[i] = s.velocity_x;
      p.vy_fix[i] = s.velocity_y;
      if (s.prescribe_x) p.vx[i] = s.velocity_x;
      p.vy[i] = s.velocity_y;
    }
    peak_load_ = 0;
    peak_raw_ = 0;
    disp_at_peak_ = 0;
    drop_since_ = -1;
    load_smooth_ = 0;
    load_smooth_at_ = -1;
  }
  if (s.reset_displacements && !resume) {
    std::fill(p.ux.begin(), p.ux.end(), 0.0);
    std::fill(p.uy.begin(), p.uy.end(), 0.0);
  }
  const std::int64_t max_steps = budget >= 0 ? std::min(first_step - 1 + budget, s.max_steps) : s.max_steps;
  const std::int64_t check = std::max<std::int64_t>(1, c_.params.ratio_interval);
  const std::int64_t hist = std::max<std::int64_t>(1, c_.history_interval);
  r.stop_reason = "step limit";
  for (std::int64_t k = first_step; k <= max_steps; ++k) {
    const bool measure = (k % check == 0) || k == max_steps;
    step(measure);
    if (step_ % hist == 0) record_histories();
    if (!measure) continue;
    // The load of a loading stage is sampled before `progress`, so that observers of this check (the
    // loading monitor's peak snapshot, the progress line) see this check's load and peak.
    const double d = s.kind == StageKind::Loading ? sample_load(s) : 0.0;
    if (progress) progress(s, *this);
    if (s.kind == StageKind::Equilibrium) {
      if (ratio_ < s.ratio_tolerance) {
        r.reached = true;
        r.stop_reason = "equilibrium";
        if (!(alpha_cap_ > 0)) set_damping_cap();
      }
    } else {
      const double f = load_smooth_;
      if (s.max_displacement > 0 && d >= s.max_displacement) {
        r.reached = true;
        r.stop_reason = "displacement limit";
      } else if (s.load_drop > 0 && peak_load_ > 0 && f < (1.0 - s.load_drop) * peak_load_ &&
                 d >= kLoadDropMinTravel * s.max_displacement) {
        // The drop must hold over a stretch of travel: a contact-chatter spike is not a collapse.
        if (drop_since_ < 0) drop_since_ = d;
        if (d - drop_since_ >= kLoadDropPersistTravel * s.max_displacement) {
          r.reached = true;
          r.stop_reason = "load drop";
        }
      } else {
        drop_since_ = -1;
      }
    }
    r.steps = k;
    r.final_ratio = ratio_;
    if (r.reached) break;
    if (at_check && k % check == 0 && at_check(s, k)) {
      r.stop_reason = "interrupted";
      return r;
    }
  }
  if (step_ % hist != 0) record_histories();
  if (load)
    for (Index i : load->gp) {  // hold the platen where it stopped
      p.vx_fix[i] = 0;
      p.vy_fix[i] = 0;
      if (p.fix[i] & kFixX) p.vx[i] = 0;
      p.vy[i] = 0;
    }
  return r;
}

std::vector<StageResult> Solver::run_all(std::int64_t max_steps) {
  std::vector<StageResult> out;
  std::int64_t left = max_steps;
  for (const StageSpec& s : c_.stages) {
    out.push_back(run_stage(s, left));
    if (left >= 0) {
      left -= out.back().steps;
      if (left <= 0) break;
    }
  }
  return out;
}

}  // namespace archdem
