#include "proprio/localization/event_localizer.h"

#include <algorithm>
#include <cmath>

namespace proprio {

EventLocalizer::EventLocalizer(const RobotModel& model, const JointVector& thresholds,
                               const EventLocalizerOptions& options)
    : options_(options) {
  checkOptions(options, thresholds, model.dof());
  if (options.method == LocalizationMethod::kPaper)
    paper_ = std::make_unique<PaperLocalizer>(model, options.localizer);
  else
    surface_ = std::make_unique<SurfaceLocalizer>(model, options.localizer);
  if (options.method == LocalizationMethod::kTrack)
    tracker_ = std::make_unique<ContactTracker>(model, trackerOptions(options.localizer));
  inv_thresholds_ = thresholds.cwiseInverse();
  peak_q_.setZero(model.dof());
  peak_tau_.setZero(model.dof());
  peak_sum_.setZero(model.dof());
  ring_tau_.assign(EventLocalizerOptions::kRing, JointVector::Zero(model.dof()));
  ring_q_.assign(EventLocalizerOptions::kRing, JointVector::Zero(model.dof()));
  ring_t_.assign(EventLocalizerOptions::kRing, 0.0);
  window_sum_.setZero(model.dof());
  baseline_.setZero(model.dof());
  baseline_sum_.setZero(model.dof());
  noise2_.setZero(model.dof());
  current_.sum2.setZero(model.dof());
  previous_.sum2.setZero(model.dof());
}

namespace {
constexpr double kMargin = 0.3;  // s, as quietTorqueRms
}

void EventLocalizer::push(const Sample& sample, const JointVector& tau_ext) {
  const long slot = seq_ % EventLocalizerOptions::kRing;
  // The slot about to be overwritten leaves the baseline window first.
  if (window_tail_ < window_head_ && window_tail_ <= seq_ - EventLocalizerOptions::kRing) {
    window_sum_ -= ring_tau_[static_cast<size_t>(slot)];
    ++window_tail_;
  }
  ring_tau_[static_cast<size_t>(slot)] = tau_ext;
  ring_q_[static_cast<size_t>(slot)] = sample.q;
  ring_t_[static_cast<size_t>(slot)] = sample.t;
  ++seq_;
}

void EventLocalizer::setPeak(long k, double ratio) {
  const auto slot = static_cast<size_t>(k % EventLocalizerOptions::kRing);
  peak_ratio_ = ratio;
  peak_q_ = ring_q_[slot];
  peak_tau_ = ring_tau_[slot];
  peak_t_ = ring_t_[slot];
  // The mean around the peak: the samples within average_s of it, so far (those after it that
  // are still to come are added as they arrive).
  const double w = options_.average_s + 1e-9;
  peak_sum_.setZero();
  peak_count_ = 0;
  for (long j = seq_ - 1; j >= std::max(0L, seq_ - EventLocalizerOptions::kRing); --j) {
    const double dt = ringT(j) - peak_t_;
    if (dt > w) continue;
    if (dt < -w) break;
    peak_sum_ += ringTau(j);
    ++peak_count_;
  }
}

void EventLocalizer::peakSinceStart() {
  // An event is announced some samples after its first over threshold (the monitor's minimum
  // duration or evidence): a strike's peak can lie among them.
  for (long k = std::max(first_seq_, std::max(0L, seq_ - EventLocalizerOptions::kRing)); k < seq_;
       ++k) {
    const double ratio = ringTau(k).cwiseAbs().cwiseProduct(inv_thresholds_).maxCoeff();
    if (ratio > peak_ratio_) setPeak(k, ratio);
  }
}

JointVector& EventLocalizer::ringTau(long seq) {
  return ring_tau_[static_cast<size_t>(seq % EventLocalizerOptions::kRing)];
}
double EventLocalizer::ringT(long seq) const {
  return ring_t_[static_cast<size_t>(seq % EventLocalizerOptions::kRing)];
}

void EventLocalizer::slideWindow(double t) {
  const TorqueBaseline& b = options_.baseline;
  const double to = t - b.gap_s, from = to - b.window_s;
  if (window_head_ < seq_ - EventLocalizerOptions::kRing) {  // the window outgrew the ring
    window_head_ = window_tail_ = seq_ - EventLocalizerOptions::kRing;
    window_sum_.setZero();
  }
  while (window_head_ < seq_ && ringT(window_head_) <= to) window_sum_ += ringTau(window_head_++);
  while (window_tail_ < window_head_ && ringT(window_tail_) < from)
    window_sum_ -= ringTau(window_tail_++);
}

void EventLocalizer::endWindow(double t_end) {
  // The baseline window restarts with the first sample after the event's end + gap (as
  // localizeEvents' `not_before`).
  last_event_end_ = t_end;
  // The first sample at t_end + gap or later.
  window_head_ = window_tail_ =
      firstSeqAfter(std::nextafter(t_end + options_.baseline.gap_s, -1e300));
  window_sum_.setZero();
}

// With no sample in its window (the event started right after the previous one ended), the
// previous event's baseline stays (as localizeEvents' fallback).
void EventLocalizer::startBaseline(double t_start) {
  const TorqueBaseline& b = options_.baseline;
  if (b.window_s <= 0.0) return;
  const double to = t_start - b.gap_s;
  const double from = std::max(to - b.window_s, last_event_end_ + b.gap_s);
  int count = 0;
  baseline_sum_.setZero();
  for (long k = std::max(0L, seq_ - EventLocalizerOptions::kRing); k < seq_; ++k) {
    const double t = ringT(k);
    if (t < from || t > to) continue;
    baseline_sum_ += ringTau(k);
    ++count;
  }
  if (count > 0) baseline_ = baseline_sum_ / count;
}

void EventLocalizer::startRise(double t_start) {
  rise_measured_ = false;
  rise_s_ = std::numeric_limits<double>::quiet_NaN();
  first_seq_ = firstSeqAfter(std::nextafter(t_start, -1e300));  // the first at t_start or later
}

long EventLocalizer::firstSeqAfter(double t) const {
  long k = seq_;
  while (k > std::max(0L, seq_ - EventLocalizerOptions::kRing) && ringT(k - 1) > t) --k;
  return k;
}

void EventLocalizer::measureRise(double t, const Event& event, bool ended) {
  if (rise_measured_ || (!ended && t < ringT(first_seq_) + options_.rise.window_s)) return;
  rise_measured_ = true;
  const long oldest = std::max(0L, seq_ - EventLocalizerOptions::kRing);
  if (first_seq_ < oldest) return;  // the event's start left the ring
  // An event that ended within the window: its samples up to its end (as localizeEvents).
  const long end = ended ? firstSeqAfter(event.t_end) : seq_;
  rise_s_ = torqueRise(
      std::max(oldest, after_event_seq_), first_seq_, end, [this](long k) { return ringT(k); },
      [this](long k) -> const JointVector& { return ringTau(k); }, baseline_, inv_thresholds_,
      options_.rise);
}

void EventLocalizer::addQuiet(const Sample& sample, const JointVector& tau_ext_in) {
  JointVector tau_ext = tau_ext_in;
  const TorqueBaseline& b = options_.baseline;
  if (b.window_s > 0.0) {
    // Less its baseline, the window wholly quiet (as quietTorqueRms with a baseline).
    if (window_head_ == window_tail_ ||
        sample.t - b.gap_s - b.window_s < last_event_end_ + kMargin) {
      quiet_before_ = false;
      return;
    }
    tau_ext -= window_sum_ / static_cast<double>(window_head_ - window_tail_);
  }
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
  baseline_.setZero();
  rise_measured_ = false;
  rise_s_ = std::numeric_limits<double>::quiet_NaN();
}

double EventLocalizer::sampleRate() const {
  const long oldest = std::max(0L, seq_ - EventLocalizerOptions::kRing);
  const long from = std::max(oldest, seq_ - 101);
  const double span = seq_ - 1 > from ? ringT(seq_ - 1) - ringT(from) : 0.0;
  return span > 0.0 ? std::round(static_cast<double>(seq_ - 1 - from) / span) : 1000.0;
}

void EventLocalizer::track(long until) {
  // Samples that left the ring are lost to the tracker (held under the thresholds for over a
  // second while the event went on).
  tracked_seq_ = std::max(tracked_seq_, std::max(0L, seq_ - EventLocalizerOptions::kRing));
  for (; tracked_seq_ < until; ++tracked_seq_) {
    const auto slot = static_cast<size_t>(tracked_seq_ % EventLocalizerOptions::kRing);
    tracker_->update(ring_q_[slot], ring_tau_[slot] - baseline_);
  }
}

void EventLocalizer::localize(const JointVector& q, const JointVector& tau_ext, bool warm) {
  if (paper_) {
    estimate_ = paper_->estimate(q, tau_ext);
    return;
  }
  if (options_.measure_noise && quiet_s_ >= options_.noise_min_s)
    surface_->setJointNoise(noise2_.cwiseSqrt());
  if (tracker_) {
    estimate_ = tracker_->estimate(q, tau_ext);
    if (estimate_.valid) return;
  }
  const ContactEstimate previous = estimate_;
  estimate_ = surface_->estimate(q, tau_ext, warm && previous.valid ? &previous : nullptr);
}

bool EventLocalizer::update(const Sample& sample, const MonitorOutput& out) {
  if (out.status != Status::kOk) {
    quiet_before_ = false;
    return false;
  }
  push(sample, out.tau_ext);
  if (options_.baseline.window_s > 0.0) slideWindow(sample.t);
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
    startBaseline(out.event->t_start);
    startRise(out.event->t_start);
    if (tracker_) {
      if (options_.measure_noise && quiet_s_ >= options_.noise_min_s)
        tracker_->setJointNoise(noise2_.cwiseSqrt());
      else if (options_.localizer.noise.joint_nm.size() == peak_q_.size())
        tracker_->setJointNoise(options_.localizer.noise.joint_nm);
      tracker_->start(sampleRate());
      tracked_seq_ = first_seq_;
    }
  }
  if (tracker_) {
    // Up to this sample while the torque is over a threshold; at the end, up to the event's
    // end (its first sample under every threshold).
    if (tr == Transition::kEnded)
      track(std::min(seq_, firstSeqAfter(std::nextafter(out.event->t_end, -1e300)) + 1));
    else if (ratio >= 1.0)
      track(seq_);
  }
  measureRise(sample.t, *out.event, tr == Transition::kEnded);
  const double w = options_.average_s + 1e-9;
  if (tr == Transition::kStarted) {
    peakSinceStart();  // this sample included
  } else if (tr != Transition::kEnded && ratio > peak_ratio_) {
    setPeak(seq_ - 1, ratio);
  } else if (sample.t - peak_t_ <= w) {
    // The samples up to average_s after the peak.
    peak_sum_ += out.tau_ext;
    ++peak_count_;
  }
  if (tr == Transition::kEnded) {
    if (peak_count_ > 0) peak_tau_ = peak_sum_ / peak_count_;
    if (tracker_) tracker_->flush();
    localize(peak_q_, peak_tau_ - baseline_, false);
    estimate_.t = peak_t_;
    estimate_.rise_s = rise_s_;
    endWindow(out.event->t_end);
    after_event_seq_ = firstSeqAfter(std::nextafter(out.event->t_end, -1e300));
    return true;
  }
  if (tr != Transition::kStarted && sample.t - last_t_ < options_.period_s) return false;
  last_t_ = sample.t;
  localize(sample.q, out.tau_ext - baseline_, tr != Transition::kStarted);
  estimate_.t = sample.t;
  estimate_.rise_s = rise_s_;
  return true;
}

}  // namespace proprio
