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
  // An older checkpoint without the budget: it counts from here (energy_from_step).
  if (!energy_.resume()) energy_.start(m_, gravity_mass_, owned_span(), step_, comm_);
  add_missing_energy_histories();
}

// The histories of an older checkpoint lack the energy ones: NaN for the records before.
void Solver::add_missing_energy_histories() {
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
// (a value in one list only would restart from its initial value, and the run would diverge from the
// uninterrupted one).
template <class Self, class State, class F>
void Solver::for_each_state_field(Self& sv, State& st, F&& f) {
  f(sv.step_, st.step);
  f(sv.remaps_, st.remaps);
  f(sv.time_, st.time);
  f(sv.dt_, st.dt);
  f(sv.damping_.alpha, st.alpha);
  f(sv.ratio_, st.ratio);
  f(sv.ke_, st.ke);
  f(sv.load_.peak, st.peak_load);
  f(sv.load_.travel_at_peak, st.disp_at_peak);
  f(sv.load_drop_.since, st.drop_since);
  f(sv.load_.smooth, st.load_smooth);
  f(sv.load_.smooth_at, st.load_smooth_at);
  f(sv.load_.peak_raw, st.peak_raw);
  f(sv.damping_.bound, st.damping_bound);
  f(sv.damping_.cap, st.alpha_cap);
  f(sv.travel_, st.travel);
  f(sv.histories_, st.histories);
  f(sv.energy_.words, st.energy);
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
  damping_.start(dt_);
  energy_.start(m_, gravity_mass_, owned_span(), step_, comm_);
  histories_.clear();
  histories_.push_back({"step", {}});
  histories_.push_back({"time", {}});
  for (const auto& h : c_.histories) histories_.push_back({h.name, {}});
  for (int k = 0; k < kEnergyChannels; ++k) histories_.push_back({energy_channel_name(k), {}});
  for (int k = 0; k < kEnergyStores; ++k) histories_.push_back({energy_store_name(k), {}});
}

void Solver::flush_energy() { energy_.flush(m_.contacts, owned_span(), comm_); }

double Solver::energy_total(int channel) const { return energy_.total(channel); }

// Work arrays that follow the gridpoints and blocks of the (local) model; gravity_mass_ is set by the
// caller.
void Solver::size_gridpoint_arrays() {
  const std::size_t n = m_.gp.size();
  owned_mask_.clear();
  if (hooks_.owns_gridpoint) {
    owned_mask_.resize(n);
    for (std::size_t i = 0; i < n; ++i) owned_mask_[i] = hooks_.owns_gridpoint(static_cast<Index>(i)) ? 1 : 0;
  }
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
  energy_.add_mass_change(m_.gp, old_mass, inertial_mass_, owned_span());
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
    remap = reduce_end_of_step(measure, motion, remap_due);
  }
  ++step_;
  time_ += dt_;
  if (remap) {
    PhaseTimer t{phase_s_[kPhaseDetect]};
    redetect();
  }
}

// The end of the step's reductions: the end-of-step max, the instability check, the next step's bound
// of the damping sums, the travel clock and, on measure steps, the ratio. True when a re-detection is due.
bool Solver::reduce_end_of_step(bool measure, const MotionStats& motion, bool remap_due) {
  const EndOfStepMax eos = end_of_step_max(measure, motion, remap_due);
  check_motion(motion.max_step_move, motion.max_step_move_gp, eos.instability);
  damping_.bound = {eos.damping_bound[0], eos.damping_bound[1]};
  // The largest move, Euclidean bound of the maximum-norm one: the same on every rank, so contacts
  // sleep at the same steps on any partition.
  travel_ += std::sqrt(2.0) * eos.max_move;
  if (measure) finish_ratio(eos);
  return eos.remap > 0;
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
  energy_.contact_slip.resize(m_.contacts.size(), 0.0);
  energy_.contact_release.resize(m_.contacts.size(), 0.0);
  contact_forces(m_, dt_, fmag, energy_.contact_slip, energy_.contact_release);
}

MotionStats Solver::integrate_step() {
  const bool local = c_.params.damping == DampingKind::Local;
  const double alpha = local ? 0.0 : damping_.alpha, local_alpha = local ? c_.params.local_damping : 0.0;
  energy_.work.assign_if_resized(m_.gp.size());
  const StepWork work{fz_x_.data(), fz_y_.data(), gravity_mass_.data(), m_.gravity_x, m_.gravity_y, &energy_.work};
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
  eos.damping_bound[0] = damping_.bound[0];
  eos.damping_bound[1] = damping_.bound[1];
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
  std::int64_t ev[EnergyBudget::kWords];
  energy_.local(m_.contacts, owned_span(), ev);
  measure_sums_.finish(comm_, out, ev);
  energy_.apply(ev);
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
  energy_.contact_slip.assign(m_.contacts.size(), 0.0);
  energy_.contact_release.assign(m_.contacts.size(), 0.0);
  std::fill(uacc_.begin(), uacc_.end(), 0.0);
  update_timestep();
  ++remaps_;
  overlap_.observe(m_.contacts, step_, comm_);
}

// The unbalanced-force ratio's first pass, then the damping: the servo's step (adaptive) or none.
void Solver::compute_ratio_and_alpha(bool measure) {
  const bool adaptive = c_.params.damping == DampingKind::Adaptive;
  if (!adaptive) damping_.disable();
  if (measure) ratio_pass1();
  if (adaptive) damping_.update(m_.gp, inertial_mass_, owned_span(), dt_, comm_);
}

// Unbalanced-force ratio: largest nodal unbalanced force over the mean typical nodal force, the
// typical force at a gridpoint being the sum of the magnitudes of all forces on it. Here pass 1
// (local maxima); the sums are finished at the end of the step, with the kinetic energy (finish_ratio).
void Solver::ratio_pass1() {
  const Gridpoints& p = m_.gp;
  measure_sums_ = ExactSum(3);
  fmax_ = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::uint8_t fix = p.fix[i];
    if (!owned(i) || fix == kFixXY) continue;
    const double fx = (fix & kFixX) ? 0.0 : p.fx[i];
    const double fy = (fix & kFixY) ? 0.0 : p.fy[i];
    fmax_ = std::max(fmax_, std::hypot(fx, fy));
    measure_sums_.observe(0, fmag_[i]);
    measure_sums_.observe(1, 1.0);
  }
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
      case HistoryKind::DampingAlpha: v = damping_.alpha; break;
      case HistoryKind::Time: v = time_; break;
      case HistoryKind::Step: v = static_cast<double>(step_); break;
      default: v = NAN;
    }
    histories_[k + 2].values.push_back(v);
  }
}

// The energy histories (collective): the channels' totals and the stored energies.
void Solver::record_energy_histories() {
  flush_energy();
  double stored[kEnergyStores];
  stored_energies(m_, inertial_mass_, owned_span(), comm_, stored);
  const std::size_t base = 2 + c_.histories.size();
  for (int k = 0; k < kEnergyChannels; ++k) histories_[base + k].values.push_back(energy_.total(k));
  for (int k = 0; k < kEnergyStores; ++k) histories_[base + kEnergyChannels + k].values.push_back(stored[k]);
}

std::vector<std::pair<std::string, double>> Solver::energy_budget() const {
  const std::size_t base = 2 + c_.histories.size();
  auto last = [&](std::size_t k) {
    const auto& v = histories_[k].values;
    return v.empty() ? 0.0 : v.back();
  };
  double ch[kEnergyChannels], st[kEnergyStores];
  for (int k = 0; k < kEnergyChannels; ++k) ch[k] = last(base + k);
  for (int k = 0; k < kEnergyStores; ++k) st[k] = last(base + kEnergyChannels + k);
  return energy_budget_summary(ch, st);
}

double Solver::sample_load(const StageSpec& s) {
  const double load = group_load_y(s.load_group);
  const double d = std::abs(group_displacement_y(s.load_group));
  if (load_.sample(load, d, s.max_displacement)) overlap_.mark_peak();
  return d;
}

// A stage's set-up (not on resume): a loading stage prescribes its group's velocity and starts its load
// policies afresh; displacements are zeroed when the stage asks.
const GridpointGroup* Solver::start_stage(const StageSpec& s, bool resume) {
  Gridpoints& p = m_.gp;
  const GridpointGroup* load = nullptr;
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
    load_.reset();
    load_drop_.reset();
  }
  if (s.reset_displacements && !resume) {
    std::fill(p.ux.begin(), p.ux.end(), 0.0);
    std::fill(p.uy.begin(), p.uy.end(), 0.0);
  }
  return load;
}

// The stop criteria of a ratio check. The load of a loading stage is sampled before `progress`, so that
// observers of this check (the loading monitor's peak snapshot, the progress line) see this check's
// load and peak.
bool Solver::stage_check(const StageSpec& s, StageResult& r) {
  const double d = s.kind == StageKind::Loading ? sample_load(s) : 0.0;
  if (progress) progress(s, *this);
  if (s.kind == StageKind::Equilibrium) {
    if (ratio_ < s.ratio_tolerance) {
      r.reached = true;
      r.stop_reason = "equilibrium";
      if (!(damping_.cap > 0)) damping_.set_cap(m_, gravity_mass_, inertial_mass_, owned_span(), comm_);
    }
  } else if (s.max_displacement > 0 && d >= s.max_displacement) {
    r.reached = true;
    r.stop_reason = "displacement limit";
  } else if (load_drop_.fires(s, load_.smooth, load_.peak, d)) {
    r.reached = true;
    r.stop_reason = "load drop";
  }
  return r.reached;
}

void Solver::hold_platen(const GridpointGroup& load) {  // where it stopped
  Gridpoints& p = m_.gp;
  for (Index i : load.gp) {
    p.vx_fix[i] = 0;
    p.vy_fix[i] = 0;
    if (p.fix[i] & kFixX) p.vx[i] = 0;
    p.vy[i] = 0;
  }
}

StageResult Solver::run_stage(const StageSpec& s, std::int64_t budget, std::int64_t first_step) {
  StageResult r;
  r.name = s.name;
  const bool resume = first_step > 1;
  first_step = std::max<std::int64_t>(1, first_step);
  r.steps = first_step - 1;
  r.final_ratio = ratio_;
  const GridpointGroup* load = start_stage(s, resume);
  const std::int64_t max_steps = budget >= 0 ? std::min(first_step - 1 + budget, s.max_steps) : s.max_steps;
  const std::int64_t check = std::max<std::int64_t>(1, c_.params.ratio_interval);
  const std::int64_t hist = std::max<std::int64_t>(1, c_.history_interval);
  r.stop_reason = "step limit";
  for (std::int64_t k = first_step; k <= max_steps; ++k) {
    const bool measure = (k % check == 0) || k == max_steps;
    step(measure);
    if (step_ % hist == 0) record_histories();
    if (!measure) continue;
    const bool stop = stage_check(s, r);
    r.steps = k;
    r.final_ratio = ratio_;
    if (stop) break;
    if (at_check && k % check == 0 && at_check(s, k)) {
      r.stop_reason = "interrupted";
      return r;
    }
  }
  if (step_ % hist != 0) record_histories();
  if (load) hold_platen(*load);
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
