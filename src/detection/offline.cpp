#include "proprio/offline.h"

#include <algorithm>
#include <chrono>

namespace proprio {

OfflineResult runOffline(const RobotModel& model, const Recording& rec,
                         const OfflineOptions& options,
                         const std::function<void(const Event&, Transition)>& on_event,
                         const std::function<void(double)>& progress) {
  CollisionMonitor monitor(model, options.monitor);
  OfflineResult r;
  r.in_collision.assign(rec.samples.size(), 0);
  r.link.assign(rec.samples.size(), 0);
  r.over_threshold.assign(rec.samples.size(), 0);
  if (options.keep_tau_ext) r.tau_ext.assign(rec.samples.size(), JointVector::Zero(model.dof()));
  double busy_ns = 0.0;
  double prev_t = 0.0;
  const size_t report_every = std::max<size_t>(1, rec.samples.size() / 100);
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    if (progress && i % report_every == 0)
      progress(static_cast<double>(i) / static_cast<double>(rec.samples.size()));
    const Sample& s = rec.samples[i];
    if (i > 0 && s.t - prev_t > options.reset_gap_s) {
      // Close an open event at the last sample before the gap.
      if (!r.events.empty() && r.events.back().ongoing()) {
        r.events.back().t_end = prev_t;
        if (on_event) on_event(r.events.back(), Transition::kEnded);
      }
      monitor.reset();
      ++r.resets;
    }
    prev_t = s.t;
    const auto t0 = std::chrono::steady_clock::now();
    const MonitorOutput& out = monitor.update(s);
    busy_ns += static_cast<double>(
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0)
            .count());
    if (out.status == Status::kWarmingUp)
      ++r.warming_up;
    else if (out.status != Status::kOk)
      ++r.rejected;
    r.in_collision[i] = out.detection.in_collision ? 1 : 0;
    r.link[i] = out.detection.link;
    r.over_threshold[i] = out.detection.over_threshold ? 1 : 0;
    if (options.keep_tau_ext) r.tau_ext[i] = out.tau_ext;
    if (out.detection.transition == Transition::kStarted) {
      r.events.push_back(*out.event);
      if (on_event) on_event(r.events.back(), Transition::kStarted);
    } else if (out.detection.transition == Transition::kEnded) {
      r.events.back() = *out.event;
      if (on_event) on_event(r.events.back(), Transition::kEnded);
    } else if (out.event && !r.events.empty()) {
      r.events.back() = *out.event;  // keep peaks and link up to date
    }
  }
  r.us_per_sample =
      rec.samples.empty() ? 0.0 : busy_ns / 1000.0 / static_cast<double>(rec.samples.size());
  return r;
}

}  // namespace proprio
