#include "proprio/sample.h"

#include <cmath>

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

}  // namespace proprio
