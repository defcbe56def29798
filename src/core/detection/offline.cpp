#include "proprio/core/offline.h"

#include <algorithm>
#include <chrono>

namespace proprio {

void trackEvents(std::vector<Event>& events, const MonitorOutput& out) {
  if (out.detection.transition == Transition::kStarted)
    events.push_back(*out.event);
  else if (out.event && !events.empty())
    events.back() = *out.event;  // an ongoing or ending event: peaks, link and end up to date
}

StreamRun::StreamRun(const RobotModel& model, const OfflineOptions& options,
                     std::function<void(const Event&, Transition)> on_event)
    : options_(options), monitor_(model, options.monitor), on_event_(std::move(on_event)) {}

const MonitorOutput& StreamRun::step(const Sample& s) {
  if (count_ > 0 && s.t - prev_t_ > options_.reset_gap_s) {
    // Close an open event at the last sample before the gap.
    if (!r_.events.empty() && r_.events.back().ongoing()) {
      r_.events.back().t_end = prev_t_;
      if (on_event_) on_event_(r_.events.back(), Transition::kEnded);
    }
    monitor_.reset();
    ++r_.resets;
  }
  prev_t_ = s.t;
  ++count_;
  const auto t0 = std::chrono::steady_clock::now();
  const MonitorOutput& out = monitor_.update(s);
  busy_ns_ += static_cast<double>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
          .count());
  if (out.status == Status::kWarmingUp)
    ++r_.warming_up;
  else if (out.status != Status::kOk)
    ++r_.rejected;
  last_ = &out;
  r_.in_collision.push_back(out.detection.in_collision ? 1 : 0);
  r_.link.push_back(out.detection.link);
  r_.over_threshold.push_back(out.detection.over_threshold ? 1 : 0);
  if (options_.keep_tau_ext) r_.tau_ext.push_back(out.tau_ext);
  trackEvents(r_.events, out);
  if (on_event_ && out.detection.transition != Transition::kNone)
    on_event_(r_.events.back(), out.detection.transition);
  return out;
}

OfflineResult StreamRun::finish() {
  // The thresholds and offset in force at the end (the monitor's output outlives the step).
  if (last_ && last_->thresholds) r_.final_thresholds = *last_->thresholds;
  if (last_ && last_->offset) r_.final_offset = *last_->offset;
  last_ = nullptr;
  r_.us_per_sample = count_ ? busy_ns_ / 1000.0 / static_cast<double>(count_) : 0.0;
  OfflineResult out = std::move(r_);
  r_ = OfflineResult{};
  busy_ns_ = 0.0;
  count_ = 0;
  return out;
}

OfflineResult runOffline(const RobotModel& model, const Recording& rec,
                         const OfflineOptions& options,
                         const std::function<void(const Event&, Transition)>& on_event,
                         const std::function<void(double)>& progress) {
  StreamRun run(model, options, on_event);
  const size_t report_every = std::max<size_t>(1, rec.samples.size() / 100);
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    if (progress && i % report_every == 0)
      progress(static_cast<double>(i) / static_cast<double>(rec.samples.size()));
    run.step(rec.samples[i]);
  }
  return run.finish();
}

}  // namespace proprio
