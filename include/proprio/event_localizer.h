// Localization of the events a CollisionMonitor reports, as a live system needs it: an estimate
// when an event starts, refreshed while it lasts (warm-started for the surface method), and a
// final one at the event's torque peak when it ends. For adapters (the ROS node) and the CLI;
// it runs on events only, and the localizers allocate for their alternatives, so it belongs
// beside the control loop, not inside it.
#pragma once

#include <memory>

#include "proprio/evaluation.h"
#include "proprio/localization.h"
#include "proprio/monitor.h"

namespace proprio {

struct EventLocalizerOptions {
  LocalizationMethod method = LocalizationMethod::kSurface;
  LocalizerOptions localizer;
  /// While an event lasts, a new estimate at most this often, s.
  double period_s = 0.05;
};

class EventLocalizer {
 public:
  /// `thresholds`: the monitor's (CollisionMonitor::options().detector.thresholds), to find
  /// each event's torque peak.
  EventLocalizer(const RobotModel& model, const JointVector& thresholds,
                 const EventLocalizerOptions& options = {});
  ~EventLocalizer();

  /// After each CollisionMonitor::update with the same sample. True when a new estimate was
  /// made (estimate() holds it): at the start, every period_s while the event lasts, and at
  /// its end (then at the event's torque peak).
  bool update(const Sample& sample, const MonitorOutput& out);
  const ContactEstimate& estimate() const { return estimate_; }
  void reset();

 private:
  EventLocalizerOptions options_;
  JointVector inv_thresholds_;
  std::unique_ptr<PaperLocalizer> paper_;
  std::unique_ptr<SurfaceLocalizer> surface_;
  ContactEstimate estimate_;
  double last_t_ = 0.0;
  double peak_ratio_ = -1.0;
  JointVector peak_q_, peak_tau_;
  void localize(const JointVector& q, const JointVector& tau_ext, bool warm);
};

}  // namespace proprio
