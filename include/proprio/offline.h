// Runs the streaming monitor over a whole recording, as a control loop would see it.
#pragma once

#include <functional>
#include <vector>

#include "proprio/monitor.h"
#include "proprio/recording.h"

namespace proprio {

struct OfflineOptions {
  MonitorOptions monitor;
  /// A time gap longer than this resets the monitor (a new recording segment), s.
  double reset_gap_s = 0.1;
};

struct OfflineResult {
  std::vector<Event> events;        ///< every announced event, in order (the last may be open)
  std::vector<char> in_collision;   ///< per sample: the detector's online state
  std::vector<int> link;            ///< per sample: threshold isolation (0 = none)
  long rejected = 0;                ///< samples the monitor refused (status other than ok)
  long warming_up = 0;
  long resets = 0;
  double us_per_sample = 0.0;       ///< measured wall time of CollisionMonitor::update
};

/// `on_event(event, transition)` is called as events start and end (may be empty).
OfflineResult runOffline(const RobotModel& model, const Recording& rec, const OfflineOptions& options,
                         const std::function<void(const Event&, Transition)>& on_event = {});

}  // namespace proprio
