#include "proprio/event_localizer.h"

namespace proprio {

EventLocalizer::EventLocalizer(const RobotModel& model, const JointVector& thresholds,
                               const EventLocalizerOptions& options)
    : options_(options) {
  if (options.method == LocalizationMethod::kPaper)
    paper_ = std::make_unique<PaperLocalizer>(model, options.localizer);
  else
    surface_ = std::make_unique<SurfaceLocalizer>(model, options.localizer);
  inv_thresholds_ = thresholds.cwiseInverse();
  peak_q_.setZero(model.dof());
  peak_tau_.setZero(model.dof());
}

EventLocalizer::~EventLocalizer() = default;

void EventLocalizer::reset() {
  estimate_ = ContactEstimate{};
  peak_ratio_ = -1.0;
}

void EventLocalizer::localize(const JointVector& q, const JointVector& tau_ext, bool warm) {
  if (paper_) {
    estimate_ = paper_->estimate(q, tau_ext);
  } else {
    const ContactEstimate previous = estimate_;
    estimate_ = surface_->estimate(q, tau_ext, warm && previous.valid ? &previous : nullptr);
  }
}

bool EventLocalizer::update(const Sample& sample, const MonitorOutput& out) {
  if (out.status != Status::kOk || out.event == nullptr) return false;
  const double ratio = out.tau_ext.cwiseAbs().cwiseProduct(inv_thresholds_).maxCoeff();
  const Transition tr = out.detection.transition;
  if (tr == Transition::kStarted) {
    peak_ratio_ = -1.0;
    estimate_ = ContactEstimate{};
  }
  if (tr != Transition::kEnded && ratio > peak_ratio_) {
    peak_ratio_ = ratio;
    peak_q_ = sample.q;
    peak_tau_ = out.tau_ext;
  }
  if (tr == Transition::kEnded) {
    localize(peak_q_, peak_tau_, false);
    return true;
  }
  if (tr != Transition::kStarted && sample.t - last_t_ < options_.period_s) return false;
  last_t_ = sample.t;
  localize(sample.q, out.tau_ext, tr != Transition::kStarted);
  return true;
}

}  // namespace proprio
