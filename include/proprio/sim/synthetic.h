// A built-in synthetic recording: smooth random joint motion of a model, with pushes of known
// force at known points, and the joint torque the sensors would read, from inverse dynamics:
//   τ = M(q)q̈ + C(q,q̇)q̇ + g(q) − J(p)ᵀ F  (+ sensor noise and offset).
// It has exact ground truth and no contact physics (the simulator issue adds that).
#pragma once

#include <cstdint>

#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"

namespace proprio {

struct SyntheticOptions {
  double duration_s = 60.0;
  double rate_hz = 1000.0;
  std::uint64_t seed = 1;
  /// Mean time between the starts of two pushes, s; each push lasts 0.2–2.5 s.
  double push_interval_s = 4.0;
  double force_min_n = 15.0, force_max_n = 80.0;
  /// Standard deviation of torque noise (N·m), position noise (rad).
  double torque_noise = 0.08, position_noise = 2e-6;
  /// Motion amplitude as a fraction of each joint's range, and its frequency scale, Hz.
  double amplitude = 0.25, frequency_hz = 0.15;
  /// Links that may be pushed (1..n); empty = all.
  std::vector<int> links;
  /// Whether the recording carries dq (else only q, as on FRI).
  bool with_velocity = true;
};

/// Checks a SyntheticOptions (makeSyntheticRecording calls it): duration in (0, 1e6] s, rate in
/// [1, 1e5] Hz, forces with 0 < force_min_n <= force_max_n <= 1e4 N, torque noise in [0, 1e3]
/// N·m, the other scales finite and >= 0 (the push interval > 0).
/// @param options the options
/// @throws proprio::Error naming the field, the rule and the value
void checkOptions(const SyntheticOptions& options);

Recording makeSyntheticRecording(const RobotModel& model, const std::string& robot_name,
                                 const SyntheticOptions& options);

}  // namespace proprio
