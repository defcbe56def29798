#include "proprio/monitor.h"

#include "proprio/error.h"

namespace proprio {

DetectorOptions withModelDefaults(const RobotModel& model, DetectorOptions d) {
  if (d.thresholds.size() == 0) d.thresholds = model.defaults().thresholds;
  if (d.thresholds.size() != model.dof())
    throw Error("detector: " + std::to_string(d.thresholds.size()) + " thresholds given, robot '" +
                model.name() + "' has " + std::to_string(model.dof()) + " joints");
  return d;
}

namespace {
MonitorOptions normalized(const RobotModel& model, MonitorOptions o) {
  o.detector = withModelDefaults(model, o.detector);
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
      detector_(options_.detector) {
  if (!options_.calibration.empty())
    calibration_ = std::make_unique<CalibrationModel>(model, options_.estimator_options);
  out_.tau_ext.setZero(model.dof());
}

void CollisionMonitor::reset() {
  estimator_->reset();
  if (calibration_) calibration_->reset();
  detector_.reset();
  have_prev_ = false;
}

const MonitorOutput& CollisionMonitor::update(const Sample& sample) {
  out_.detection.transition = Transition::kNone;
  out_.status = checkSample(sample, model_.dof());
  if (out_.status == Status::kOk && have_prev_ && !(sample.t > prev_t_))
    out_.status = Status::kNonIncreasingTime;
  if (out_.status != Status::kOk) return out_;  // rejected: state unchanged
  prev_t_ = sample.t;
  have_prev_ = true;
  out_.status = estimator_->update(sample, out_.tau_ext);
  if (calibration_ && (out_.status == Status::kOk || out_.status == Status::kWarmingUp))
    calibration_->apply(options_.calibration, options_.estimator, sample, out_.tau_ext);
  if (out_.status == Status::kOk) out_.detection = detector_.update(sample.t, out_.tau_ext);
  const Event& e = detector_.event();
  out_.event = (e.ongoing() || out_.detection.transition == Transition::kEnded) ? &e : nullptr;
  return out_;
}

}  // namespace proprio
