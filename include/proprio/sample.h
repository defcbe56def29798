// One sample of the robot's sensors, as a recording row or a live message carries it.
#pragma once

#include <cstdint>

#include "proprio/types.h"

namespace proprio {

/// What the per-sample path says about a sample. Anything but kOk means the sample was not used.
enum class Status : std::uint8_t {
  kOk = 0,
  kWrongSize,          ///< a vector's size is not the model's dof
  kNonFinite,          ///< NaN or Inf in t, q, dq, tau (or tau_ext_robot when used)
  kNonIncreasingTime,  ///< t not greater than the previous sample's
  kMissingEstimate,    ///< the robot-estimate pass-through got a sample without tau_ext_robot
  kWarmingUp,          ///< accepted, but the estimator has no valid output yet (first samples)
};

const char* toString(Status status);

struct Sample {
  /// Time, s, strictly increasing.
  double t = 0.0;
  /// Measured joint position, rad.
  JointVector q;
  /// Measured joint velocity, rad/s; used only when has_dq.
  JointVector dq;
  /// Measured joint torque of the joint torque sensors (link side), N·m.
  JointVector tau;
  /// The robot controller's own external torque estimate, N·m; used only when has_tau_ext_robot.
  JointVector tau_ext_robot;
  bool has_dq = true;
  bool has_tau_ext_robot = false;

  /// A zero sample sized for n joints.
  static Sample zeros(int n);
};

/// Checks sizes and finiteness of the fields the sample says it has (no time check).
Status checkSample(const Sample& s, int dof);

}  // namespace proprio
