// The generalized-momentum observer's recurrence, shared by the estimator (estimators.cpp) and
// the calibration's correction observer and its fit (calibration.cpp), so that all three run
// exactly the same arithmetic.
#pragma once

namespace proprio::estimation {

// One step of the momentum observer's recurrence, on vectors or on matrices
// of regressor columns alike: r = K (p − p0 − ∫(β + r) dt), β by the trapezoid rule, r held
// from the previous step. That explicit step multiplies r's error by −K·dt: where K·dt ≥ 1 (a
// gain beyond the sample rate, or one long gap between samples) it would grow without bound,
// so such a step takes r at its own end instead, r = K (p − p0 − ∫β dt − ∫r dt) solved for r
// (÷ (1 + K·dt)): stable for any K·dt, and the same arithmetic as before wherever K·dt < 1.
// Returns false on the first step (the observer warms up).
template <typename M>
bool observerStep(double t, double gain, const M& p, const M& beta, M& p0, M& integral, M& r,
                  M& beta_prev, bool& started, double& prev_t) {
  if (!started) {
    p0 = p;
    integral.setZero();
    r.setZero();
    beta_prev = beta;
    started = true;
    prev_t = t;
    return false;
  }
  const double dt = t - prev_t;
  prev_t = t;
  const double kdt = gain * dt;
  if (kdt < 1.0) {
    integral += (0.5 * (beta + beta_prev) + r) * dt;
    r = gain * (p - p0 - integral);
  } else {
    integral += (0.5 * (beta + beta_prev)) * dt;
    r = (gain / (1.0 + kdt)) * (p - p0 - integral);
    integral += r * dt;
  }
  beta_prev = beta;
  return true;
}

}  // namespace proprio::estimation
