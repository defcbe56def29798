// The simulation's loop: physics steps (divided where the impedance law needs it), the
// controller and the reaction's command, the sensors and the recording, event numbering.
#include "sim/simulation.h"

namespace proprio {
namespace simulation {

Recording Simulation::run() {
  startRecording();
  for (long step = 0; step < steps_; ++step) {
    const double t = static_cast<double>(step) * dt_;
    if (o_.progress && step % progress_every_ == 0) o_.progress(static_cast<double>(step) / steps_);
    const bool output_step = step % decimation_ == 0;
    if (output_step) chooseSubsteps(t);
    TruthSample ts;
    const double h = dt_ / substeps_;
    for (int k = 0; k < substeps_; ++k) ts = physicsStep(k == 0 ? t : t + k * h, h);
    if (substeps_ > 1) ++substepped_steps_;
    if (output_step) emitSample(t, ts);
  }
  if (o_.progress) o_.progress(1.0);
  numberEvents();
  noteSubsteps();
  return std::move(rec_);
}

TruthSample Simulation::physicsStep(double t, double h) {
  Episode* ep = scheduleEpisodes(t);
  dropIfInsideArm(t, ep);
  driveObstacle(t, ep);
  control(t);
  applyPush(t, ep);
  mj_step(m_, d_);
  double force = 0.0;
  TruthSample ts = observeContacts(t, ep, force);
  robot_estimate_.step(tau_ext_, h);
  if (ts.contact) {
    period_impulse_ += force * h;
    if (force > period_best_force_) {
      period_best_force_ = force;
      period_best_ = ts;
    }
  }
  return ts;
}

void Simulation::chooseSubsteps(double t) {
  mj_fullM(m_, full_mass_.data(), d_->qM);
  for (int i = 0; i < n_; ++i)
    for (int j = 0; j < n_; ++j)
      arm_mass_(i, j) = full_mass_[static_cast<size_t>(vadr_[static_cast<size_t>(i)] * m_->nv +
                                                       vadr_[static_cast<size_t>(j)])];
  int k = 1;
  double radius = 0.0;
  while (!lawIsStable(arm_mass_, o_.stiffness, damping_, dt_ / k, radius)) {
    if (k < kMaxSubsteps) {
      k *= 2;
      continue;
    }
    std::ostringstream msg;
    msg << "simulate: " << nominal_.name() << ": the joint impedance (" << o_.stiffness
        << " N*m/rad, damping ratio " << o_.damping_ratio
        << ") diverges on this arm's inertia at t = " << t << " s even with " << kMaxSubsteps
        << " physics steps per " << 1e3 * dt_ << " ms (spectral radius " << radius
        << "); use a lower --stiffness";
    throw Error(msg.str());
  }
  substeps_ = k;
  max_substeps_ = std::max(max_substeps_, k);
  m_->opt.timestep = dt_ / k;
}

void Simulation::noteSubsteps() {
  if (substepped_steps_ == 0) return;
  std::ostringstream note;
  note << "; the impedance law needed up to " << max_substeps_ << " substeps on "
       << std::setprecision(3) << 100.0 * substepped_steps_ / steps_ << " % of the physics steps";
  rec_.meta.notes += note.str();
}

void Simulation::control(double t) {
  for (int j = 0; j < n_; ++j) {
    q_[j] = d_->qpos[qadr_[static_cast<size_t>(j)]];
    dq_[j] = d_->qvel[vadr_[static_cast<size_t>(j)]];
  }
  planner_.desired(t, qd_, dqd_, ddqd_);
  nom_.update(q_, dq_);
  tau_ = o_.stiffness * (qd_ - q_) + damping_.cwiseProduct(dqd_ - dq_) + nom_.bias() +
         nom_.massMatrix() * ddqd_;
  if (command_) applyReaction(*command_, o_.stiffness, damping_, q_, dq_, nom_.bias(), tau_);
  for (int j = 0; j < n_; ++j) {
    tau_[j] = std::clamp(tau_[j], -nominal_.torqueLimit()[j], nominal_.torqueLimit()[j]);
    d_->qfrc_applied[vadr_[static_cast<size_t>(j)]] = tau_[j];
  }
}

void Simulation::startRecording() {
  rec_.meta.robot = robot_name_;
  rec_.meta.joints = n_;
  rec_.meta.rate_hz = o_.output_rate_hz;
  rec_.meta.source = "simulation";
  rec_.meta.scenario = o_.scenario;
  rec_.meta.seed = static_cast<long long>(o_.seed);
  rec_.meta.labelled = true;
  rec_.meta.notes =
      "proprio simulate: MuJoCo " + std::string(mj_versionString()) + ", physics " +
      std::to_string(static_cast<int>(o_.physics_rate_hz)) + " Hz, joint impedance " +
      std::to_string(static_cast<int>(o_.stiffness)) + " N*m/rad, model error (mass " +
      std::to_string(o_.mass_error) + ", CoM " + std::to_string(o_.com_error_m) + " m, payload " +
      std::to_string(o_.payload_kg) + " kg, robot seed " + std::to_string(o_.robot_seed) + ")";
  rec_.has_q_cmd = true;
  dt_ = m_->opt.timestep;
  steps_ = static_cast<long>(std::floor(o_.duration_s * o_.physics_rate_hz));
  const size_t expected = static_cast<size_t>(steps_ / decimation_ + 1);
  rec_.samples.reserve(expected);
  rec_.truth.reserve(expected);
  rec_.traj.reserve(expected);
  rec_.q_cmd.reserve(expected);
  strike_.reserve(expected);
  period_peak_.reserve(expected);
  progress_every_ = std::max(1L, steps_ / 100);
}

void Simulation::emitSample(double t, TruthSample ts) {
  // No contact at this instant nor at the previous one, but a strike in between: the sample
  // carries the strike's strongest step (kept below if its impulse is enough to be felt).
  const bool felt = period_impulse_ >= kStrikeImpulse;
  const bool between = felt && !ts.contact && !instant_contact_before_;
  instant_contact_before_ = ts.contact;
  if (between) ts = period_best_;
  // A strike felt in this period (with contact at the instant or not): a stretch of one
  // sample is kept for it.
  strike_.push_back(felt ? 1 : 0);
  period_peak_.push_back(std::max(0.0, period_best_force_));
  period_best_force_ = -1.0;
  period_impulse_ = 0.0;
  Sample s = Sample::zeros(n_);
  s.t = t;
  for (int j = 0; j < n_; ++j) {
    s.q[j] = std::round(q_[j] / encoder_step_) * encoder_step_;
    s.dq[j] = dq_[j] + o_.velocity_noise * N_(rng_);
    s.tau[j] = tau_[j] + offset_[j] +
               o_.ripple_amplitude * std::sin(o_.ripple_periods * q_[j] + ripple_phase_[j]) +
               o_.torque_noise * N_(rng_);
    s.tau_ext_robot[j] = robot_estimate_.value()[j] + o_.robot_estimate_noise * N_(rng_);
  }
  s.has_dq = o_.with_velocity;
  s.has_tau_ext_robot = true;
  if (o_.on_sample) o_.on_sample(s, ts);
  if (o_.react) command_ = o_.react(s, qd_);  // held until the next output sample
  rec_.samples.push_back(s);
  rec_.truth.push_back(ts);
  rec_.traj.push_back(planner_.trajectoryAt(t));
  rec_.q_cmd.push_back(qd_);
}

void Simulation::numberEvents() {
  std::vector<TruthSample>& truth = rec_.truth;
  std::vector<int> stretch(truth.size(), 0);  // output-level stretches of one physics event
  std::vector<double> peak(1, 0.0);
  std::vector<int> length(1, 0);
  for (size_t i = 0; i < truth.size(); ++i) {
    const int raw = truth[i].event;
    if (raw == 0) continue;
    if (i == 0 || truth[i - 1].event != raw) {
      peak.push_back(0.0);
      length.push_back(0);
    }
    stretch[i] = static_cast<int>(peak.size()) - 1;
    peak.back() = std::max(peak.back(), period_peak_[i]);  // the steps between instants too
    ++length.back();
  }
  std::vector<int> id(peak.size(), 0);
  int next_id = 0;
  std::vector<char> stretch_strike(peak.size(), 0);
  for (size_t i = 0; i < truth.size(); ++i)
    if (strike_[i]) stretch_strike[static_cast<size_t>(stretch[i])] = 1;
  for (size_t k = 1; k < peak.size(); ++k)
    if ((length[k] > 1 || stretch_strike[k]) && peak[k] >= 1.0) id[k] = ++next_id;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (stretch[i] == 0) continue;
    if (id[static_cast<size_t>(stretch[i])] == 0)
      truth[i] = TruthSample{};
    else
      truth[i].event = id[static_cast<size_t>(stretch[i])];
  }
}

}  // namespace simulation
}  // namespace proprio
