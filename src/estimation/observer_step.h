// The generalized-momentum observer's recurrence, shared by the estimator (estimators.cpp) and
// the calibration's correction observer and its fit (calibration.cpp), so that all three run
// exactly the same arithmetic.
#pragma once

namespace proprio::estimation {

// One step of the momentum observer's recurrence, on vectors or on matrices
// of regressor columns alike: r = K (p − p0 − ∫(β + r) dt), β by the trapezoid rule, r held
// from the previous step. Returns false on the first step (the observer warms up).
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
  integral += (0.5 * (beta + beta_prev) + r) * dt;
  beta_prev = beta;
  r = gain * (p - p0 - integral);
  return true;
}

}  // namespace proprio::estimation
