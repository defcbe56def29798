#include <cmath>
#include <memory>
#include <string>

#include "core/util/option_check.h"
#include "proprio/core/error.h"
#include "proprio/core/estimator.h"

#include "core/estimation/observer_step.h"

namespace proprio {

EstimatorKind parseEstimatorKind(std::string_view name) {
  if (name == "direct") return EstimatorKind::kDirect;
  if (name == "momentum") return EstimatorKind::kMomentum;
  if (name == "robot") return EstimatorKind::kRobot;
  throw Error("unknown estimator '" + std::string(name) + "' (direct, momentum, robot)");
}

const char* toString(EstimatorKind kind) {
  switch (kind) {
    case EstimatorKind::kDirect:
      return "direct";
    case EstimatorKind::kMomentum:
      return "momentum";
    case EstimatorKind::kRobot:
      return "robot";
  }
  return "unknown";
}

void checkOptions(const EstimatorOptions& o) {
  const char* const who = "estimator";
  detail::requireIn(who, "velocity_cutoff_hz", o.velocity_cutoff_hz, 0.0, 1e5, true);
  detail::requireIn(who, "acceleration_cutoff_hz", o.acceleration_cutoff_hz, 0.0, 1e5, true);
  detail::requireIn(who, "observer_gain", o.observer_gain, 0.0, 1e5, true);
}

std::unique_ptr<TorqueEstimator> makeEstimator(EstimatorKind kind, const RobotModel& model,
                                               const EstimatorOptions& options) {
  checkOptions(options);
  switch (kind) {
    case EstimatorKind::kDirect:
      return std::make_unique<DirectEstimator>(model, options);
    case EstimatorKind::kMomentum:
      return std::make_unique<MomentumObserver>(model, options);
    case EstimatorKind::kRobot:
      return std::make_unique<RobotEstimate>(model);
  }
  throw Error("unknown estimator kind");
}

bool VelocitySource::step(const Sample& s, JointVector& dq_out) {
  const double dt = have_prev_t_ ? s.t - prev_t_ : 0.0;
  prev_t_ = s.t;
  have_prev_t_ = true;
  if (s.has_dq) {
    dq_out = s.dq;
    return true;
  }
  return derivative_.step(s.q, dt, dq_out);
}

// ---------------------------------------------------------------------------------------------
DirectEstimator::DirectEstimator(const RobotModel& model, const EstimatorOptions& options)
    : dyn_(model),
      velocity_(options.velocity_cutoff_hz),
      acceleration_(options.acceleration_cutoff_hz),
      balance_(options.acceleration_cutoff_hz) {
  const int n = model.dof();
  dq_.setZero(n);
  ddq_.setZero(n);
  rest_.setZero(n);
}

void DirectEstimator::reset() {
  velocity_.reset();
  acceleration_.reset();
  balance_.reset();
  have_prev_ = false;
}

Status DirectEstimator::update(const Sample& s, JointVector& tau_ext) {
  const double dt = have_prev_ ? s.t - prev_t_ : 0.0;
  prev_t_ = s.t;
  have_prev_ = true;
  tau_ext.setZero(dyn_.dof());
  if (!velocity_.step(s, dq_)) return Status::kWarmingUp;
  const bool have_acc = acceleration_.step(dq_, dt, ddq_);
  dyn_.update(s.q, dq_);
  // The torque balance without the inertial term, filtered like q̈ so both carry one lag.
  rest_ = dyn_.bias() - s.tau;
  const JointVector& rest_f = balance_.step(rest_, dt);
  if (!have_acc) return Status::kWarmingUp;
  tau_ext.noalias() = dyn_.massMatrix() * ddq_;
  tau_ext += rest_f;
  return Status::kOk;
}

// ---------------------------------------------------------------------------------------------
MomentumObserver::MomentumObserver(const RobotModel& model, const EstimatorOptions& options)
    : dyn_(model), velocity_(options.velocity_cutoff_hz), gain_(options.observer_gain) {
  const int n = model.dof();
  for (JointVector* v : {&dq_, &p_, &p0_, &integral_, &r_, &mdot_dq_, &beta_, &beta_prev_})
    v->setZero(n);
}

void MomentumObserver::reset() {
  velocity_.reset();
  started_ = false;
}

Status MomentumObserver::update(const Sample& s, JointVector& tau_ext) {
  if (!velocity_.step(s, dq_)) {
    tau_ext.setZero(dyn_.dof());
    return Status::kWarmingUp;
  }
  dyn_.update(s.q, dq_);
  p_.noalias() = dyn_.massMatrix() * dq_;
  // τ + Cᵀq̇ − g = τ + Ṁq̇ − (Cq̇ + g)
  dyn_.massMatrixDerivativeTimesVelocity(mdot_dq_);
  beta_ = s.tau + mdot_dq_ - dyn_.bias();
  // β by the trapezoid rule (a rectangle rule leaves a bias K·dt·Δβ/2 that grows with the
  // torque's variation), r held from the previous step.
  const bool ready = estimation::observerStep(s.t, gain_, p_, beta_, p0_, integral_, r_, beta_prev_,
                                              started_, prev_t_);
  tau_ext = r_;
  return ready ? Status::kOk : Status::kWarmingUp;
}

// ---------------------------------------------------------------------------------------------
Status RobotEstimate::update(const Sample& s, JointVector& tau_ext) {
  if (!s.has_tau_ext_robot) {
    tau_ext.setZero(s.q.size());
    return Status::kMissingEstimate;
  }
  tau_ext = sign_ * s.tau_ext_robot;
  return Status::kOk;
}

}  // namespace proprio
