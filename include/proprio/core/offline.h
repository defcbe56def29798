// Runs the streaming monitor over a whole recording, as a control loop would see it.
#pragma once

#include <functional>
#include <vector>

#include "proprio/core/monitor.h"
#include "proprio/core/recording.h"

namespace proprio {

struct OfflineOptions {
  MonitorOptions monitor;
  /// A time gap longer than this resets the monitor (a new recording segment), s.
  double reset_gap_s = 0.1;
  /// Keep every sample's τ_ext estimate in the result (for traces and threshold studies).
  bool keep_tau_ext = false;
};

struct OfflineResult {
  std::vector<Event> events;       ///< every announced event, in order (the last may be open)
  std::vector<char> in_collision;  ///< per sample: the detector's online event state
  std::vector<char>
      over_threshold;     ///< per sample: the paper's per-frame rule, any |τ_ext,i| > th_i
  std::vector<int> link;  ///< per sample: threshold isolation (0 = none)
  std::vector<JointVector> tau_ext;  ///< per sample, when OfflineOptions::keep_tau_ext
  long rejected = 0;                 ///< samples the monitor refused (status other than ok)
  /// The thresholds in force at the last sample, and with adaptive thresholds the offset
  /// subtracted then (empty without), N·m.
  JointVector final_thresholds, final_offset;
  long warming_up = 0;
  long resets = 0;
  double us_per_sample = 0.0;  ///< measured wall time of CollisionMonitor::update
};

/// Keeps a list of a monitor's events up to date with its output for one sample: an event that
/// started is appended; an ongoing or ending one refreshes the last (its peaks, link and end).
/// @param[in,out] events the list
/// @param out the monitor's output for the sample
void trackEvents(std::vector<Event>& events, const MonitorOutput& out);

/// Feeds samples one at a time to a CollisionMonitor and keeps what runOffline returns, for a
/// stream (the simulator's, a live source) as for a recording. Not for the control loop itself:
/// it grows its per-sample vectors.
class StreamRun {
 public:
  /// @param model the robot
  /// @param options the monitor's options and what to keep
  /// @param on_event if given, called as events start and end
  /// @throws proprio::Error on options the monitor refuses
  StreamRun(const RobotModel& model, const OfflineOptions& options,
            std::function<void(const Event&, Transition)> on_event = {});
  /// One sample: resets the monitor across a time gap, runs it, records the outcome.
  /// @param s the sample
  /// @return the monitor's output for it
  const MonitorOutput& step(const Sample& s);
  /// @return the result so far, with us_per_sample (the run is left empty)
  OfflineResult finish();

 private:
  OfflineOptions options_;
  CollisionMonitor monitor_;
  std::function<void(const Event&, Transition)> on_event_;
  OfflineResult r_;
  const MonitorOutput* last_ = nullptr;  // the monitor's output of the last sample
  double busy_ns_ = 0.0, prev_t_ = 0.0;
  size_t count_ = 0;
};

/// The monitor over a whole recording, sample by sample as in the stream.
/// @param model the robot
/// @param rec the recording
/// @param options the monitor's options and what to keep
/// @param on_event if given, called as events start and end
/// @param progress if given, called with the fraction done about every 1 % of the samples
/// @return the events, per-sample states and counts
/// @throws proprio::Error on options the monitor refuses
OfflineResult runOffline(const RobotModel& model, const Recording& rec,
                         const OfflineOptions& options,
                         const std::function<void(const Event&, Transition)>& on_event = {},
                         const std::function<void(double)>& progress = {});

}  // namespace proprio
