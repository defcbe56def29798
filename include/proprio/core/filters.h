// Causal discrete filters with a per-step dt (recordings may have gaps). Allocation-free.
#pragma once

#include <cmath>

#include "proprio/core/types.h"

namespace proprio {

/// First-order low-pass y += a (x − y), a = 1 − exp(−2π f_c dt): exact for a held input.
class LowPass {
 public:
  LowPass() = default;
  explicit LowPass(double cutoff_hz) : cutoff_hz_(cutoff_hz) {}
  void reset() { initialized_ = false; }
  bool initialized() const { return initialized_; }
  const JointVector& value() const { return y_; }
  const JointVector& step(const JointVector& x, double dt) {
    if (!initialized_) {
      y_ = x;
      initialized_ = true;
    } else {
      constexpr double kPi = 3.14159265358979323846;  // public headers stay C++17: no std::numbers
      const double a = 1.0 - std::exp(-2.0 * kPi * cutoff_hz_ * dt);
      y_ += a * (x - y_);
    }
    return y_;
  }

 private:
  double cutoff_hz_ = 10.0;
  JointVector y_;
  bool initialized_ = false;
};

/// Filtered derivative: low-pass of the backward difference of x. Returns false until it has
/// seen two samples.
class FilteredDerivative {
 public:
  FilteredDerivative() = default;
  explicit FilteredDerivative(double cutoff_hz) : lp_(cutoff_hz) {}
  void reset() {
    have_prev_ = false;
    lp_.reset();
  }
  bool step(const JointVector& x, double dt, JointVector& dx_out) {
    if (!have_prev_) {
      prev_ = x;
      have_prev_ = true;
      dx_out.setZero(x.size());
      return false;
    }
    diff_ = (x - prev_) / dt;
    prev_ = x;
    dx_out = lp_.step(diff_, dt);
    return true;
  }

 private:
  LowPass lp_;
  JointVector prev_, diff_;
  bool have_prev_ = false;
};

}  // namespace proprio
