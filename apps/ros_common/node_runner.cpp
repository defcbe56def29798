#include "node_runner.h"

namespace proprio::ros_common {

NodeRunner::NodeRunner(const RobotModel& model, const NodeSettings& settings, Warn warn)
    : input_(std::make_unique<LiveInput>(model, settings.input)),
      pipeline_(std::make_unique<CollisionPipeline>(model, settings.pipeline)),
      fit_(std::make_unique<ModelFitCheck>(model, settings.pipeline.monitor)),
      fit_window_s_(settings.model_fit_window_s),
      warn_(std::move(warn)) {
  for (const auto& note : pipeline_->notes()) warn_(note);
}

NodeRunner::~NodeRunner() { judgeModelFit(); }

// Whether the model fits the robot (ModelFitCheck over the first model_fit_window seconds of
// samples, or as many as came before the node stops): said once.
void NodeRunner::judgeModelFit() {
  if (!fit_) return;
  const ModelFit fit = fit_->result();
  if (!fit.fits) warn_(fit.warning);
  if (fit.judged) fit_.reset();
}

void NodeRunner::logIssue(const LiveVerdict& v, const char* topic) {
  if (v.has_issue && v.first)
    warn_(std::string(topic) + ": " + describe(v.issue) + " (logged once; counted)");
}

void NodeRunner::externalTorque(double t, const std::vector<std::string>& names,
                                const std::vector<double>& effort) {
  logIssue(input_->externalTorque(t, names, effort), "external torque");
}

const PipelineOutput* NodeRunner::jointState(double t, const std::vector<std::string>& names,
                                             const std::vector<double>& position,
                                             const std::vector<double>& velocity,
                                             const std::vector<double>& effort) {
  const LiveVerdict v = input_->jointState(t, names, position, velocity, effort);
  logIssue(v, "joint states");
  if (!v.accept) return nullptr;
  if (v.reset) pipeline_->reset();
  const Sample& s = input_->sample();
  if (fit_) {
    fit_->add(s);
    if (fit_->samples() == 1) fit_start_ = s.t;
    if (s.t - fit_start_ >= fit_window_s_) judgeModelFit();
  }
  const PipelineOutput& p = pipeline_->update(s);
  const Status status = p.monitor->status;
  if (status != Status::kOk && status != Status::kWarmingUp) {
    if (!status_logged_[static_cast<size_t>(status)]) {
      status_logged_[static_cast<size_t>(status)] = true;
      warn_(std::string("sample rejected: ") + toString(status) + " (logged once)");
    }
    return nullptr;
  }
  return &p;
}

}  // namespace proprio::ros_common
