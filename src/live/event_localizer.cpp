#include "proprio/event_localizer.h"

#include <algorithm>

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
  peak_sum_.setZero(model.dof());
  for (auto& t : ring_tau_) t.setZero(model.dof());
  noise2_.setZero(model.dof());
  current_.sum2.setZero(model.dof());
  previous_.sum2.setZero(model.dof());
}

void EventLocalizer::addQuiet(const Sample& sample, const JointVector& tau_ext) {
  constexpr double kMargin = 0.3;  // s, as quietTorqueRms
  const double dt = quiet_before_ ? std::clamp(sample.t - last_t_quiet_, 0.0, 1.0) : 0.0;
  last_t_quiet_ = sample.t;
  quiet_before_ = true;
  current_.sum2.array() += dt * tau_ext.array().square();
  current_.s += dt;
  if (current_.s < kMargin) return;
  if (previous_.s > 0.0) {
    // The block before the current one is now 0.3 s or more from any event: into the mean
    // (a running mean over the first window, then exponential).
    quiet_s_ += previous_.s;
    const double alpha = std::min(1.0, previous_.s / std::min(quiet_s_, options_.noise_window_s));
    noise2_.array() += alpha * (previous_.sum2.array() / previous_.s - noise2_.array());
  }
  std::swap(previous_, current_);
  current_.sum2.setZero();
  current_.s = 0.0;
}

JointVector EventLocalizer::jointNoise() const {
  if (quiet_s_ < options_.noise_min_s) return {};
  return noise2_.cwiseSqrt();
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
    if (options_.measure_noise && quiet_s_ >= options_.noise_min_s)
      surface_->setJointNoise(noise2_.cwiseSqrt());
    const ContactEstimate previous = estimate_;
    estimate_ = surface_->estimate(q, tau_ext, warm && previous.valid ? &previous : nullptr);
  }
}

bool EventLocalizer::update(const Sample& sample, const MonitorOutput& out) {
  if (out.status != Status::kOk) {
    quiet_before_ = false;
    return false;
  }
  ring_head_ = (ring_head_ + 1) % EventLocalizerOptions::kRing;
  ring_tau_[static_cast<size_t>(ring_head_)] = out.tau_ext;
  ring_t_[static_cast<size_t>(ring_head_)] = sample.t;
  ring_size_ = std::min(ring_size_ + 1, EventLocalizerOptions::kRing);
  if (out.event == nullptr) {
    if (options_.measure_noise && sample.t - last_event_t_ >= 0.3)
      addQuiet(sample, out.tau_ext);
    else
      quiet_before_ = false;
    return false;
  }
  // In an event: the blocks not yet counted were too close to it.
  last_event_t_ = sample.t;
  current_.sum2.setZero();
  current_.s = 0.0;
  previous_.sum2.setZero();
  previous_.s = 0.0;
  quiet_before_ = false;
  const double ratio = out.tau_ext.cwiseAbs().cwiseProduct(inv_thresholds_).maxCoeff();
  const Transition tr = out.detection.transition;
  if (tr == Transition::kStarted) {
    peak_ratio_ = -1.0;
    estimate_ = ContactEstimate{};
  }
  const double w = options_.average_s + 1e-9;
  if (tr != Transition::kEnded && ratio > peak_ratio_) {
    peak_ratio_ = ratio;
    peak_q_ = sample.q;
    peak_tau_ = out.tau_ext;
    peak_t_ = sample.t;
    // The mean around the peak: the samples up to average_s before it (this one included) ...
    peak_sum_.setZero();
    peak_count_ = 0;
    for (int k = 0; k < ring_size_; ++k) {
      const size_t i = static_cast<size_t>((ring_head_ - k + EventLocalizerOptions::kRing) %
                                           EventLocalizerOptions::kRing);
      if (sample.t - ring_t_[i] > w) break;
      peak_sum_ += ring_tau_[i];
      ++peak_count_;
    }
  } else if (sample.t - peak_t_ <= w) {
    // ... and those up to average_s after it.
    peak_sum_ += out.tau_ext;
    ++peak_count_;
  }
  if (tr == Transition::kEnded) {
    if (peak_count_ > 0) peak_tau_ = peak_sum_ / peak_count_;
    localize(peak_q_, peak_tau_, false);
    return true;
  }
  if (tr != Transition::kStarted && sample.t - last_t_ < options_.period_s) return false;
  last_t_ = sample.t;
  localize(sample.q, out.tau_ext, tr != Transition::kStarted);
  return true;
}

}  // namespace proprio
