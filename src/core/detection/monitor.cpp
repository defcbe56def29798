#include "proprio/core/monitor.h"

#include <cmath>

#include "proprio/core/error.h"

namespace proprio {

double observerLagGain(const MonitorOptions& options) {
  return options.estimator == EstimatorKind::kMomentum ? options.estimator_options.observer_gain
                                                       : 0.0;
}

DetectorOptions withModelDefaults(const RobotModel& model, DetectorOptions d) {
  if (d.thresholds.size() == 0) d.thresholds = model.defaults().thresholds;
  if (!d.adaptive.enabled) d.adaptive.enabled = model.defaults().adaptive_thresholds;
  if (d.thresholds.size() != model.dof())
    throw Error("detector: " + std::to_string(d.thresholds.size()) + " thresholds given, robot '" +
                model.name() + "' has " + std::to_string(model.dof()) + " joints");
  return d;
}

JointVector adaptiveFloor(const RobotModel& model, const DetectorOptions& d) {
  const AdaptiveThresholdOptions& a = d.adaptive;
  if (a.floor_nm.size() > 0) {
    if (a.floor_nm.size() != model.dof())
      throw Error("adaptive thresholds: " + std::to_string(a.floor_nm.size()) +
                  " floors given, robot '" + model.name() + "' has " + std::to_string(model.dof()) +
                  " joints");
    return a.floor_nm;
  }
  JointVector floor = d.thresholds;
  for (int j = 0; j < model.dof(); ++j)
    if (std::isfinite(model.torqueLimit()[j]) && model.torqueLimit()[j] > 0.0)
      floor[j] = a.floor_fraction * model.torqueLimit()[j];
  return floor;
}

namespace {
bool validPayload(const Payload& p) {
  return std::isfinite(p.mass_kg) && p.mass_kg >= 0.0 && p.com_m.allFinite() &&
         p.inertia.allFinite();
}

MonitorOptions normalized(const RobotModel& model, MonitorOptions o) {
  if (o.payload && !validPayload(*o.payload))
    throw Error("monitor: payload mass " + std::to_string(o.payload->mass_kg) +
                " kg (or its centre of mass or inertia) is not finite and non-negative");
  o.detector = withModelDefaults(model, o.detector);
  checkOptions(o.detector.adaptive);  // also when off: a bad value is a mistake either way
  const Calibration& c = o.calibration;
  if (!c.empty()) {
    if (c.robot != model.name() || c.joints != model.dof() ||
        c.parameters.size() != Calibration::parameterCount(model.dof()))
      throw Error("calibration: fitted for robot '" + c.robot + "' (" + std::to_string(c.joints) +
                  " joints), not '" + model.name() + "'");
    if (c.estimator != toString(o.estimator))
      throw Error("calibration: fitted on the " + c.estimator + " estimate, the monitor runs the " +
                  toString(o.estimator) + " estimator");
  }
  return o;
}
}  // namespace

CollisionMonitor::CollisionMonitor(const RobotModel& model, const MonitorOptions& options)
    : model_(model),
      options_(normalized(model, options)),
      estimator_(makeEstimator(options.estimator, model, options.estimator_options)),
      detector_(options_.detector),
      speed_source_(options.estimator_options.velocity_cutoff_hz) {
  if (!options_.calibration.empty() || options_.payload) {
    calibration_ = std::make_unique<CalibrationModel>(model, options_.estimator_options);
    correctFor(options_.payload.value_or(Payload{}));
  }
  out_.tau_ext.setZero(model.dof());
  out_.thresholds = &detector_.options().thresholds;
  if (*options_.detector.adaptive.enabled) {
    adaptive_ = std::make_unique<AdaptiveThresholds>(options_.detector.adaptive,
                                                     options_.detector.thresholds,
                                                     adaptiveFloor(model, options_.detector));
    zero_offset_.setZero(model.dof());
  }
  limits_ = options_.limits.q.size() == 0 ? SampleLimits::of(model) : options_.limits;
  if (limits_.q.size() != model.dof() || limits_.dq.size() != model.dof() ||
      limits_.tau.size() != model.dof())
    throw Error("monitor: sample limits sized for " + std::to_string(limits_.q.size()) +
                " joints, robot '" + model.name() + "' has " + std::to_string(model.dof()));
  if (!(options_.max_time_step_s > 0.0))
    throw Error("monitor: max_time_step_s must be positive, got " +
                std::to_string(options_.max_time_step_s));
}

Payload Payload::atFlange(const RobotModel& model, double mass_kg) {
  Payload p;
  p.mass_kg = mass_kg;
  p.com_m = model.flangeInLastLink();
  return p;
}

// correction_ = the calibration's θ plus the payload's δm, δh = m c, δI = I_c + m (|c|² 1 − c cᵀ)
// on the last link (about its origin, in its frame). Allocates only the first time.
void CollisionMonitor::correctFor(const Payload& payload) {
  const int n = model_.dof();
  if (!correction_) {
    correction_ = std::make_unique<Calibration>(options_.calibration);
    if (options_.calibration.empty()) {
      correction_->robot = model_.name();
      correction_->joints = n;
      correction_->estimator = toString(options_.estimator);
      correction_->parameters = Eigen::VectorXd::Zero(Calibration::parameterCount(n));
    }
  }
  if (options_.calibration.empty())
    correction_->parameters.setZero();
  else
    correction_->parameters = options_.calibration.parameters;
  const double m = payload.mass_kg;
  const Eigen::Vector3d& c = payload.com_m;
  const Eigen::Matrix3d I =
      payload.inertia + m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
  double* theta = correction_->parameters.data() + Calibration::kPerLink * (n - 1);
  theta[0] += m;
  for (int i = 0; i < 3; ++i) theta[1 + i] += m * c[i];
  const double v[6] = {I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2)};
  for (int i = 0; i < 6; ++i) theta[4 + i] += v[i];
}

bool CollisionMonitor::setPayload(const Payload& payload) {
  if (!validPayload(payload)) return false;
  if (!calibration_)
    calibration_ = std::make_unique<CalibrationModel>(model_, options_.estimator_options);
  correctFor(payload);
  reset();
  return true;
}

void CollisionMonitor::reset() {
  estimator_->reset();
  if (calibration_) calibration_->reset();
  detector_.reset();
  if (adaptive_) adaptive_->reset();  // what it learned stays: the same robot
  speed_source_.reset();
  speed_ = 0.0;
  have_prev_ = false;
  jump_pending_ = false;
}

Status CollisionMonitor::admit(const Sample& sample) {
  const Status st = checkSample(sample, limits_);
  if (st != Status::kOk || !have_prev_) return st;
  if (!(sample.t > prev_t_)) return Status::kNonIncreasingTime;
  if (sample.t - prev_t_ <= options_.max_time_step_s) {
    jump_pending_ = false;
    return Status::kOk;
  }
  // A jump ahead: a restart if this sample continues from the one before it, else held.
  if (jump_pending_ && sample.t > jump_t_ && sample.t - jump_t_ <= options_.max_time_step_s) {
    reset();
    return Status::kOk;
  }
  jump_pending_ = true;
  jump_t_ = sample.t;
  return Status::kTimeJump;
}

void CollisionMonitor::setReacting(bool on) {
  if (on && adaptive_ && have_prev_)
    adaptive_->holdUntil(prev_t_ + options_.detector.adaptive.warmup_s);
}

// The arm's speed for the adaptive thresholds: the sample's own dq, else derived from q.
void CollisionMonitor::updateSpeed(const Sample& sample) {
  if (sample.has_dq)
    speed_ = sample.dq.cwiseAbs().maxCoeff();
  else if (speed_source_.step(sample, speed_dq_))
    speed_ = speed_dq_.cwiseAbs().maxCoeff();
}

// The event settled at a new offset: it is over now unless this sample, against that offset,
// is still above the release level.
void CollisionMonitor::endSettled() {
  adaptive_->residual(out_.tau_ext, residual_);
  detector_.setThresholds(adaptive_->thresholds());
  detector_.endIfReleased(adaptive_->settleStart(), residual_, out_.detection);
}

const MonitorOutput& CollisionMonitor::update(const Sample& sample) {
  out_.detection.transition = Transition::kNone;
  out_.status = admit(sample);
  if (out_.status != Status::kOk) return out_;  // rejected: state unchanged
  prev_t_ = sample.t;
  have_prev_ = true;
  out_.status = estimator_->update(sample, out_.tau_ext);
  if (calibration_ && (out_.status == Status::kOk || out_.status == Status::kWarmingUp))
    calibration_->apply(*correction_, options_.estimator, sample, out_.tau_ext);
  if (out_.status == Status::kOk) {
    if (adaptive_) {
      updateSpeed(sample);
      if (!detector_.event().ongoing()) adaptive_->watchSpeedBefore(speed_);
      adaptive_->residual(out_.tau_ext, residual_);
      detector_.setThresholds(adaptive_->thresholds());
      out_.detection = detector_.update(sample.t, residual_);
      if (adaptive_->learn(sample.t, out_.tau_ext, out_.detection, detector_.event().peak_ratio,
                           speed_))
        endSettled();
      out_.offset = adaptive_->ready() && options_.detector.adaptive.remove_offset
                        ? &adaptive_->offset()
                        : &zero_offset_;
    } else {
      out_.detection = detector_.update(sample.t, out_.tau_ext);
    }
  }
  const Event& e = detector_.event();
  out_.event = (e.ongoing() || out_.detection.transition == Transition::kEnded) ? &e : nullptr;
  return out_;
}

}  // namespace proprio
