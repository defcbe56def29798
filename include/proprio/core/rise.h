// The rise of a contact's torque: how fast its force builds, a physical quantity a user's
// hard/soft definition can be written in (the simulator's force pushes are "hard" when their
// force rises 10-90 % in under 40 ms), measured from τ_ext alone, without learning.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "proprio/core/detector.h"
#include "proprio/core/estimator.h"
#include "proprio/core/types.h"

namespace proprio {

/// How an event's rise is measured (defaults chosen on one simulated force-push seed, reported
/// on others: docs/design/learning.md, "Hard/soft by the rise").
struct RiseOptions {
  /// The peak the rise goes to is the largest max_i |τ_ext,i − b_i| / th_i from the event's
  /// first sample over threshold until the first plateau — the first sample, plateau_s or more
  /// after the start, at which that running peak is less than (1 + plateau_rise) times what it
  /// was plateau_s before — or until window_s, s. A push holds after its rise, and over the hold
  /// the arm's reaction moves τ_ext's peak later (a fixed window long enough for soft pushes
  /// makes hard ones look slow; one short enough for hard ones cuts soft rises short).
  /// Chosen on force-push seeds 70 and 71 (100 Hz, the momentum observer; docs/design/learning.md),
  /// reported on others.
  double window_s = 0.2;
  double plateau_s = 0.03;
  double plateau_rise = 0.1;
  /// An event is "hard" when its rise is shorter than this, s (the simulator's definition).
  double hard_below_s = 0.04;
  /// The momentum observer's gain K whose lag is removed from the measured rise, 1/s: the
  /// default monitor's; 0 for an estimate with no lag of its own to remove (observerLagGain
  /// gives it for a monitor's options: 0 for the direct and the robot's estimate).
  double observer_gain = EstimatorOptions{}.observer_gain;
};

/// The 10-90 % rise of the discrete momentum observer's response to a step of external torque:
/// each sample moves its estimate by K·dt of the way, so it rises as exp(−K' t) with
/// K' = −ln(1 − K·dt) / dt (K as dt → 0), in ln 9 / K'.
/// @param observer_gain the observer's gain K, 1/s (0 or less: no lag)
/// @param dt the sample period, s (0: the continuous limit)
/// @return the rise, s
inline double stepRise(double observer_gain, double dt) {
  if (!(observer_gain > 0.0)) return 0.0;
  const double kdt = observer_gain * dt;
  const double k = kdt > 0.0 && kdt < 1.0 ? -std::log1p(-kdt) / dt : observer_gain;
  return std::log(9.0) / k;
}

/// Whether a rise says hard.
/// @param rise_s a rise from torqueRise, s (NaN: unknown)
/// @param options the threshold
/// @return "hard", "soft", or nullptr when the rise is unknown
inline const char* riseHardness(double rise_s, const RiseOptions& options) {
  if (!std::isfinite(rise_s)) return nullptr;
  return rise_s < options.hard_below_s ? "hard" : "soft";
}

/// An event's classes with a hardness from its rise where they have none (a robot or model set
/// without a hardness model): the learned class, when there is one, is kept.
/// @param classes the learned models' classes (all null without a set)
/// @param rise_s the event's rise, s (NaN: unknown, nothing is filled)
/// @param options the threshold
/// @return the classes, hardness_from saying which gave the hardness
inline EventClasses withRiseHardness(EventClasses classes, double rise_s,
                                     const RiseOptions& options) {
  if (classes.hardness) {
    if (!classes.hardness_from) classes.hardness_from = "model";
    return classes;
  }
  classes.hardness = riseHardness(rise_s, options);
  classes.hardness_from = classes.hardness ? "rise" : nullptr;
  return classes;
}

/// One event's classes as a stream learns them, for Reaction::classify and an event message:
/// the learned models' when they decide (learned()) and, where those give no hardness, the
/// event's rise once measured (rise(): withRiseHardness). Either may come first; another event's
/// id starts afresh. Used by the ROS node and the simulator's closed loop. Allocation-free.
class EventClassTracker {
 public:
  /// @param options the rise's hard/soft threshold
  /// @param rise_hardness whether the rise may give the hardness: false when a learned hardness
  ///   model is on, so that an event's hardness does not change when the model's verdict comes
  explicit EventClassTracker(const RiseOptions& options = {}, bool rise_hardness = true)
      : options_(options), rise_hardness_(rise_hardness) {}

  /// The learned models decided an event's classes.
  /// @param id the monitor's event id (LearnedOutput::classified_event)
  /// @param classes their hardness, motion and intent (the strings must outlive the tracker's use)
  void learned(int id, const EventClasses& classes) {
    select(id);
    learned_ = classes;
    classes_ = withRiseHardness(learned_, rise_s_, options_);
  }
  /// An event's rise so far.
  /// @param id the monitor's event id
  /// @param rise_s its rise (EventLocalizer::rise), s; NaN: not measured yet
  /// @return true when it set the event's hardness: its first measured rise, with rise_hardness
  bool rise(int id, double rise_s) {
    if (!rise_hardness_ || !std::isfinite(rise_s)) return false;
    if (id == id_ && std::isfinite(rise_s_)) return false;
    select(id);
    rise_s_ = rise_s;
    classes_ = withRiseHardness(learned_, rise_s_, options_);
    return true;
  }
  /// @return the event the classes are of (0: none yet)
  int id() const { return id_; }
  /// @return its classes (all null until either came)
  const EventClasses& classes() const { return classes_; }

 private:
  void select(int id) {
    if (id == id_) return;
    id_ = id;
    learned_ = classes_ = {};
    rise_s_ = std::numeric_limits<double>::quiet_NaN();
  }
  RiseOptions options_;
  bool rise_hardness_;
  int id_ = 0;
  EventClasses learned_, classes_;
  double rise_s_ = std::numeric_limits<double>::quiet_NaN();
};

/// The sample the rise goes to (RiseOptions::window_s): the running peak of ratio_at from
/// `first` until its first plateau or the window's end.
/// @param first the event's first sample over threshold
/// @param end one past the newest sample that may be read
/// @param time_at time of sample k, s
/// @param ratio_at max_i |τ_ext,i − b_i| / th_i of sample k
/// @param options the window and the plateau
/// @return the peak's index
template <typename TimeAt, typename RatioAt>
long risePeak(long first, long end, const TimeAt& time_at, const RatioAt& ratio_at,
              const RiseOptions& options) {
  const double t0 = time_at(first);
  long peak = first, lagging = first;
  double best = -1.0, best_lagging = ratio_at(first);  // the running peak plateau_s ago
  for (long k = first; k < end && time_at(k) <= t0 + options.window_s; ++k) {
    const double ratio = ratio_at(k);
    if (ratio > best) best = ratio, peak = k;
    const double t = time_at(k);
    if (t - t0 < options.plateau_s) continue;
    while (lagging + 1 < k && time_at(lagging + 1) <= t - options.plateau_s)
      best_lagging = std::max(best_lagging, ratio_at(++lagging));
    if (best < (1.0 + options.plateau_rise) * best_lagging) break;
  }
  return peak;
}

/// The 10-90 % rise of an event's torque: τ_ext less the baseline, projected on its direction
/// at the peak (risePeak), from the last sample below 10 % of the peak before it to the first at 90
/// % (times interpolated between samples), less the observer's lag as the rises of cascaded stages
/// add in quadrature: sqrt(rise² − stepRise(K, dt)²), dt the mean sample period over the rise.
/// Allocation-free; samples are read by index through two callables.
/// @param begin the oldest sample that may be read (the 10 % crossing is sought back to it)
/// @param first the event's first sample over threshold (index)
/// @param end one past the newest sample that may be read
/// @param time_at time of sample k, s
/// @param tau_at τ_ext of sample k, N·m (a JointVector or an expression of one)
/// @param baseline subtracted from every τ_ext, N·m
/// @param inv_thresholds 1 / th per joint, 1/(N·m): to find the peak
/// @param options the window and the estimator's lag
/// @return the rise, s; NaN when no sample below 10 % of the peak lies in [begin, peak) or the
///   peak torque is zero
template <typename TimeAt, typename TauAt>
double torqueRise(long begin, long first, long end, const TimeAt& time_at, const TauAt& tau_at,
                  const JointVector& baseline, const JointVector& inv_thresholds,
                  const RiseOptions& options) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (first < begin || first >= end) return nan;
  auto ratio_at = [&](long k) {
    return (tau_at(k) - baseline).cwiseAbs().cwiseProduct(inv_thresholds).maxCoeff();
  };
  const long peak = risePeak(first, end, time_at, ratio_at, options);
  const JointVector u = tau_at(peak) - baseline;
  const double P = u.norm();
  if (!(P > 0.0)) return nan;
  auto level = [&](long k) { return u.dot(tau_at(k) - baseline) / P; };
  long k = peak - 1;
  while (k >= begin && level(k) >= 0.1 * P) --k;
  if (k < begin) return nan;
  auto crossing = [&](long a, double la, double target) {  // between samples a and a + 1
    const double lb = level(a + 1);
    const double f = lb > la ? (target - la) / (lb - la) : 1.0;
    return time_at(a) + f * (time_at(a + 1) - time_at(a));
  };
  const double t10 = crossing(k, level(k), 0.1 * P);
  long j = k + 1;  // the first sample at 90 % (the peak itself at the latest)
  while (j < peak && level(j) < 0.9 * P) ++j;
  const double t90 = crossing(j - 1, level(j - 1), 0.9 * P);
  const double rise = std::max(0.0, t90 - t10);
  const double dt = (time_at(peak) - time_at(k)) / static_cast<double>(peak - k);
  const double lag = stepRise(options.observer_gain, dt);
  return std::sqrt(std::max(0.0, rise * rise - lag * lag));
}

}  // namespace proprio
