#include <algorithm>
#include <cmath>
#include <string>

#include "core/util/option_check.h"
#include "proprio/core/detector.h"
#include "proprio/core/error.h"

namespace proprio {

void checkOptions(const AdaptiveThresholdOptions& o) {
  const char* const who = "adaptive thresholds";
  detail::requireIn(who, "multiple", o.multiple, 0.0, 1e6, true);
  detail::requireIn(who, "floor_fraction", o.floor_fraction, 0.0, 1.0, true);
  for (int j = 0; j < o.floor_nm.size(); ++j)
    detail::requirePositive(who, "floor_nm of joint " + std::to_string(j + 1), o.floor_nm[j]);
  detail::requirePositive(who, "window_s", o.window_s);
  detail::requireIn(who, "warmup_s", o.warmup_s, 0.0, 1e6);
  detail::requirePositive(who, "block_s", o.block_s);
  detail::requireIn(who, "settle_fraction", o.settle_fraction, 0.0, 1.0);
  detail::requireNonNegative(who, "settle_s", o.settle_s);
  detail::requireNonNegative(who, "hysteresis_multiple", o.hysteresis_multiple);
  detail::requireIn(who, "speed_factor", o.speed_factor, 0.0, 1e6);
  detail::requireNonNegative(who, "rest_speed", o.rest_speed);
}

AdaptiveThresholds::AdaptiveThresholds(const AdaptiveThresholdOptions& options,
                                       const JointVector& fixed, const JointVector& floor)
    : options_(options), fixed_(fixed), floor_(floor), thresholds_(fixed) {
  checkOptions(options);
  if (floor.size() != fixed.size())
    throw Error("adaptive thresholds: " + std::to_string(floor.size()) + " floors for " +
                std::to_string(fixed.size()) + " joints");
  for (int j = 0; j < floor.size(); ++j)
    if (!(floor[j] > 0.0) || !std::isfinite(floor[j]))
      throw Error("adaptive thresholds: floor of joint " + std::to_string(j + 1) +
                  " must be positive and finite, got " + std::to_string(floor[j]));
  mean_.setZero(fixed.size());
  absdev_.setZero(fixed.size());
  settle_sum_.setZero(fixed.size());
  hysteresis_.setZero(fixed.size());
  current_.sum.setZero(fixed.size());
  current_.abs_sum.setZero(fixed.size());
  previous_ = current_;
}

void AdaptiveThresholds::residual(const JointVector& tau_ext, JointVector& out) const {
  if (ready() && options_.remove_offset)
    out = tau_ext - mean_;
  else
    out = tau_ext;
}

void AdaptiveThresholds::clearBlocks() {
  current_.sum.setZero();
  current_.abs_sum.setZero();
  current_.s = 0.0;
  current_.speed = 0.0;
  previous_ = current_;
}

// Outside events: when the arm moves faster than σ was learned at, σ warms up again.
void AdaptiveThresholds::watchSpeed(double speed) {
  if (options_.speed_factor <= 0.0 || !ready() || rewarming_ ||
      !(speed > std::max(options_.rest_speed, options_.speed_factor * learned_speed_)))
    return;
  rewarming_ = true;
  sigma_s_ = 0.0;
  learned_speed_ = 0.0;
  clearBlocks();  // learned before: at the slower speed
  updateThresholds();
}

void AdaptiveThresholds::holdUntil(double t_until) {
  if (!(t_until > held_until_)) return;
  held_until_ = t_until;
  if (held_) return;
  held_ = true;
  clearBlocks();  // what the block under way saw may already be the other motion
  updateThresholds();
}

void AdaptiveThresholds::reset() {
  clearBlocks();
  have_last_ = false;
}

bool AdaptiveThresholds::settle(double t, double dt, const JointVector& tau_ext,
                                double event_peak_ratio) {
  double ratio = 0.0;
  for (int j = 0; j < tau_ext.size(); ++j)
    ratio = std::max(ratio, std::abs(tau_ext[j] - mean_[j]) / thresholds_[j]);
  if (!(ratio < options_.settle_fraction * event_peak_ratio)) {
    settle_sum_.setZero();
    settle_time_ = 0.0;
    return false;
  }
  if (settle_time_ == 0.0) settle_start_ = t;
  settle_sum_ += dt * tau_ext;
  settle_time_ += dt;
  if (settle_time_ < options_.settle_s) return false;
  // The level it settled at is the new offset; the shift says how far the offset moves.
  const JointVector settled = settle_sum_ / settle_time_;
  hysteresis_ = hysteresis_.cwiseMax((settled - mean_).cwiseAbs());
  mean_ = settled;
  updateThresholds();
  settle_sum_.setZero();
  settle_time_ = 0.0;
  return true;
}

bool AdaptiveThresholds::learn(double t, const JointVector& tau_ext, const DetectionState& state,
                               double event_peak_ratio, double speed) {
  const double dt = have_last_ ? std::clamp(t - last_t_, 0.0, 1.0) : 0.0;
  last_t_ = t;
  have_last_ = true;
  bool settled = false;
  if (state.in_collision && ready() && options_.remove_offset && options_.settle_s > 0.0 &&
      tau_ext.allFinite())
    settled = settle(t, dt, tau_ext, event_peak_ratio);
  else if (!state.in_collision) {
    settle_sum_.setZero();
    settle_time_ = 0.0;
  }
  if (held_ && t >= held_until_) {
    held_ = false;
    updateThresholds();
  }
  if (!state.in_collision && !state.over_threshold && !held_) watchSpeed(speed);
  if (held_ || state.in_collision || state.over_threshold || !tau_ext.allFinite()) {
    // Neither the block under way nor the one before it is quiet enough to learn from.
    clearBlocks();
    return settled;
  }
  // Deviations from the learned mean (before any, from the block's first sample), clipped at
  // 4 σ once σ is known.
  if (current_.s == 0.0 && quiet_s_ == 0.0) mean_ = tau_ext;
  const bool known = sigma_s_ > 0.0;
  for (int j = 0; j < tau_ext.size(); ++j) {
    double d = std::abs(tau_ext[j] - mean_[j]);
    if (known) d = std::min(d, 4.0 * kMadToSigma * absdev_[j]);
    current_.abs_sum[j] += dt * d;
  }
  current_.sum += dt * tau_ext;
  current_.s += dt;
  current_.speed = std::max(current_.speed, speed);
  const double forget = std::exp(-dt / options_.window_s);  // over quiet time
  hysteresis_ *= forget;
  learned_speed_ *= forget;
  if (current_.s < options_.block_s) return false;
  if (previous_.s > 0.0) commit(previous_);
  std::swap(previous_, current_);
  current_.sum.setZero();
  current_.abs_sum.setZero();
  current_.s = 0.0;
  current_.speed = 0.0;
  return false;
}

void AdaptiveThresholds::commit(const Block& b) {
  quiet_s_ += b.s;
  sigma_s_ += b.s;
  const double alpha = std::min(1.0, b.s / std::min(quiet_s_, options_.window_s));
  const double alpha_sigma = std::min(1.0, b.s / std::min(sigma_s_, options_.window_s));
  mean_ += alpha * (b.sum / b.s - mean_);
  absdev_ += alpha_sigma * (b.abs_sum / b.s - absdev_);
  learned_speed_ = std::max(learned_speed_, b.speed);
  if (rewarming_ && sigma_s_ >= options_.warmup_s) rewarming_ = false;
  updateThresholds();
}

void AdaptiveThresholds::updateThresholds() {
  if (!ready()) return;
  thresholds_ = floor_.cwiseMax(options_.multiple * kMadToSigma * absdev_)
                    .cwiseMax(options_.hysteresis_multiple * hysteresis_);
  if (rewarming_ || held_) thresholds_ = thresholds_.cwiseMax(fixed_);
}

}  // namespace proprio
