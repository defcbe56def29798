// One sample of the robot's sensors, as a recording row or a live message carries it.
#pragma once

#include <cstdint>

#include "proprio/core/types.h"

namespace proprio {

/// What the per-sample path says about a sample. Anything but kOk means the sample was not used.
enum class Status : std::uint8_t {
  kOk = 0,
  kWrongSize,          ///< a vector's size is not the model's dof
  kNonFinite,          ///< NaN or Inf in t, q, dq, tau (or tau_ext_robot when used)
  kNonIncreasingTime,  ///< t not greater than the previous sample's
  kMissingEstimate,    ///< the robot-estimate pass-through got a sample without tau_ext_robot
  kWarmingUp,          ///< accepted, but the estimator has no valid output yet (first samples)
  kImplausible,        ///< finite, but beyond what the robot can measure (SampleLimits)
  kTimeJump,           ///< t jumped ahead by more than the monitor's max_time_step_s; taken as
                       ///< a restart only when the next sample continues from it
};

/// @param status a sample's status
/// @return its description ("ok", "non-finite value", "time jump", ...)
const char* toString(Status status);

/// One sample of a torque-sensing arm, as the control loop reads it.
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
  /// @param n the number of joints
  /// @return the sample (t = 0, every vector zero, has_dq)
  static Sample zeros(int n);
};

/// Checks sizes and finiteness of the fields the sample says it has (no time check).
/// @param s the sample
/// @param dof the robot's number of joints
/// @return kOk, or what is wrong with it
Status checkSample(const Sample& s, int dof);

class RobotModel;

/// Bounds on the magnitude of each field beyond which a finite value is no measurement of the
/// robot but a corrupt one (1e160 rad/s, 1e308 N·m): such a sample would poison the
/// estimator's state for seconds or for good. Generous on purpose: ten times the model's
/// velocity and torque limits, the position limits plus a turn (where the model gives none:
/// 1e3 rad, 1e2 rad/s, 1e5 N·m). |t| is bounded by 1e9 s.
struct SampleLimits {
  JointVector q, dq, tau;  ///< |value| must be at most this, per joint
  double t = 1e9;
  static constexpr double kLimitFactor = 10.0;
  /// The limits of a model (its position, velocity and torque limits).
  /// @param model the robot
  /// @return ten times its velocity and torque limits, its position limits plus a turn
  static SampleLimits of(const RobotModel& model);
};

/// checkSample(s, dof), then the limits: kImplausible when a field exceeds them
/// (tau_ext_robot is held to the torque limits). Allocation-free.
/// @param s the sample
/// @param limits the bounds (their size gives dof)
/// @return kOk, or what is wrong with it
Status checkSample(const Sample& s, const SampleLimits& limits);

}  // namespace proprio
