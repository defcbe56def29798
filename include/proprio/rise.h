// The rise of a contact's torque: how fast its force builds, a physical quantity a user's
// hard/soft definition can be written in (the simulator's force pushes are "hard" when their
// force rises 10-90 % in under 40 ms), measured from τ_ext alone, without learning.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "proprio/types.h"

namespace proprio {

/// How an event's rise is measured (defaults chosen on one simulated force-push seed, reported
/// on others: docs/learning.md, "Hard/soft by the rise").
struct RiseOptions {
  /// The peak the rise goes to is sought within this of the event's first sample over
  /// threshold, s: a push holds after its rise, and over the hold the arm's reaction moves
  /// τ_ext's peak later (hard pushes then look slow). A push still rising at the window's end
  /// rises 10-90 % over most of the window or more, so a soft push stays soft. Chosen on one
  /// force-push seed (70; 100 Hz, the momentum observer: 0.05, 0.06, 0.08, 0.1, 0.15, 0.2 s
  /// gave 0.844, 0.927, 0.927 (balanced 0.934), 0.896, 0.833, 0.781), reported on others.
  /// For hard/soft, not an unbiased measurement: rises longer than the window read short
  /// (0.2 s measures them closer; docs/learning.md).
  double window_s = 0.08;
  /// An event is "hard" when its rise is shorter than this, s (the simulator's definition).
  double hard_below_s = 0.04;
  /// The momentum observer's gain K whose lag is removed from the measured rise, 1/s (0: the
  /// estimate has no lag of its own to remove; observerLagGain gives it for a monitor).
  double observer_gain = 0.0;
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

/// The 10-90 % rise of an event's torque: τ_ext less the baseline, projected on its direction
/// at the peak (the largest max_i |τ_ext,i − b_i| / th_i within window_s of the event's first
/// sample), from the last sample below 10 % of the peak before it to the first at 90 % (times
/// interpolated between samples), less the observer's lag as the rises of cascaded stages add
/// in quadrature: sqrt(rise² − stepRise(K, dt)²), dt the mean sample period over the rise.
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
  const double t_last = time_at(first) + options.window_s;
  long peak = first;
  double best = -1.0;
  for (long k = first; k < end && time_at(k) <= t_last; ++k) {
    const double ratio = (tau_at(k) - baseline).cwiseAbs().cwiseProduct(inv_thresholds).maxCoeff();
    if (ratio > best) best = ratio, peak = k;
  }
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
