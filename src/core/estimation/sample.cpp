#include "proprio/core/sample.h"

#include <algorithm>
#include <cmath>

#include "proprio/core/robot_model.h"

namespace proprio {

const char* toString(Status status) {
  switch (status) {
    case Status::kOk:
      return "ok";
    case Status::kWrongSize:
      return "wrong size";
    case Status::kNonFinite:
      return "non-finite value";
    case Status::kNonIncreasingTime:
      return "non-increasing time";
    case Status::kMissingEstimate:
      return "missing tau_ext_robot";
    case Status::kWarmingUp:
      return "warming up";
    case Status::kImplausible:
      return "implausible value (beyond the robot's limits)";
    case Status::kTimeJump:
      return "time jump";
  }
  return "unknown";
}

Sample Sample::zeros(int n) {
  Sample s;
  s.q.setZero(n);
  s.dq.setZero(n);
  s.tau.setZero(n);
  s.tau_ext_robot.setZero(n);
  return s;
}

Status checkSample(const Sample& s, int dof) {
  if (s.q.size() != dof || s.tau.size() != dof) return Status::kWrongSize;
  if (s.has_dq && s.dq.size() != dof) return Status::kWrongSize;
  if (s.has_tau_ext_robot && s.tau_ext_robot.size() != dof) return Status::kWrongSize;
  if (!std::isfinite(s.t) || !s.q.allFinite() || !s.tau.allFinite()) return Status::kNonFinite;
  if (s.has_dq && !s.dq.allFinite()) return Status::kNonFinite;
  if (s.has_tau_ext_robot && !s.tau_ext_robot.allFinite()) return Status::kNonFinite;
  return Status::kOk;
}

SampleLimits SampleLimits::of(const RobotModel& model) {
  const int n = model.dof();
  SampleLimits l;
  l.q.resize(n);
  l.dq.resize(n);
  l.tau.resize(n);
  constexpr double kTurn = 6.283185307179586;
  for (int j = 0; j < n; ++j) {
    const double lo = model.positionLower()[j], hi = model.positionUpper()[j];
    l.q[j] =
        std::isfinite(lo) && std::isfinite(hi) ? std::max(std::abs(lo), std::abs(hi)) + kTurn : 1e3;
    const double v = model.velocityLimit()[j], f = model.torqueLimit()[j];
    l.dq[j] = std::isfinite(v) && v > 0.0 ? kLimitFactor * v : 1e2;
    l.tau[j] = std::isfinite(f) && f > 0.0 ? kLimitFactor * f : 1e5;
  }
  return l;
}

Status checkSample(const Sample& s, const SampleLimits& limits) {
  const Status basic = checkSample(s, static_cast<int>(limits.q.size()));
  if (basic != Status::kOk) return basic;
  if (std::abs(s.t) > limits.t) return Status::kImplausible;
  if ((s.q.cwiseAbs().array() > limits.q.array()).any()) return Status::kImplausible;
  if ((s.tau.cwiseAbs().array() > limits.tau.array()).any()) return Status::kImplausible;
  if (s.has_dq && (s.dq.cwiseAbs().array() > limits.dq.array()).any()) return Status::kImplausible;
  if (s.has_tau_ext_robot && (s.tau_ext_robot.cwiseAbs().array() > limits.tau.array()).any())
    return Status::kImplausible;
  return Status::kOk;
}

}  // namespace proprio
