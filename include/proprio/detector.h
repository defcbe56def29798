// The paper's threshold detector (|τ_ext,i| > th_i on any joint) made into events: hysteresis,
// a minimum duration and a release hold so that one contact gives one event, the duration
// class, and the paper's threshold link isolation (the most distal joint over its threshold).
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "proprio/types.h"

namespace proprio {

struct DetectorOptions {
  /// Threshold on |τ_ext,i|, N·m (size = dof).
  JointVector thresholds;
  /// An event ends once every |τ_ext,i| stays below release_ratio·th_i (hysteresis).
  double release_ratio = 0.7;
  /// An over-threshold stretch is announced as an event once it has lasted this long, s.
  double min_duration_s = 0.01;
  /// Below-release stretches shorter than this do not end the event, s.
  double release_hold_s = 0.15;
  /// Events longer than this are "continuous", shorter ones "single", s (the paper: 1 s).
  double continuous_after_s = 1.0;
};

struct Event {
  static constexpr double kOpen = std::numeric_limits<double>::quiet_NaN();
  int id = 0;                ///< 1, 2, ... in order of detection
  double t_start = 0.0;      ///< first sample over threshold, s
  double t_detect = 0.0;     ///< when it was announced (t_start + min duration), s
  double t_end = kOpen;      ///< first sample of the release that ended it; NaN while ongoing
  int link = 0;              ///< threshold isolation: most distal joint over threshold (1..n)
  JointVector peak_tau_ext;  ///< per joint, the signed τ_ext of largest magnitude, N·m
  double peak_ratio = 0.0;   ///< max over joints and time of |τ_ext,i| / th_i
  double t_peak = 0.0;       ///< time of peak_ratio, s
  bool ongoing() const { return std::isnan(t_end); }
  /// Duration so far (to t_now while ongoing), s.
  double duration(double t_now) const { return (ongoing() ? t_now : t_end) - t_start; }
};

enum class Transition : std::uint8_t { kNone, kStarted, kEnded };

struct DetectionState {
  bool in_collision = false;    ///< an announced event is ongoing
  bool over_threshold = false;  ///< this sample: any |τ_ext,i| > th_i
  int link = 0;                 ///< this sample: most distal joint over threshold, 0 if none
  Transition transition = Transition::kNone;
};

class ThresholdDetector {
 public:
  /// Throws proprio::Error if the thresholds are missing, non-positive or non-finite.
  explicit ThresholdDetector(const DetectorOptions& options);
  /// Allocation-free. The event that started or ended at this sample, or is ongoing, is event().
  DetectionState update(double t, const JointVector& tau_ext);
  void reset();
  /// The current event, or the last one that ended.
  const Event& event() const { return event_; }
  const DetectorOptions& options() const { return options_; }

 private:
  DetectorOptions options_;
  Event event_;
  Event candidate_;
  bool candidate_active_ = false;
  bool active_ = false;
  bool releasing_ = false;
  double release_start_ = 0.0;
  int next_id_ = 1;
};

}  // namespace proprio
