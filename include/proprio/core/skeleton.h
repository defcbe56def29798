// The skeleton of ../shared/DATASET.md: the polyline base origin → joint 1..n origins → flange.
// Link k's segment runs from joint k's origin to joint k+1's (the flange for k = n); s = l / L.
#pragma once

#include <array>

#include <Eigen/Core>

#include "proprio/core/dynamics.h"

namespace proprio {

/// The skeleton polyline of a robot and the s coordinate along it (../shared/DATASET.md).
class Skeleton {
 public:
  /// Segment lengths are fixed by the kinematics: measured once at q = 0.
  /// @param model the robot
  explicit Skeleton(const RobotModel& model);
  /// @return the whole length L, m (1.306 for the iiwa 14 R820)
  double length() const { return length_; }
  /// @param k the link, 1..n (0: the base segment)
  /// @return the length of its segment, m
  double segmentLength(int k) const { return seg_len_[static_cast<size_t>(k)]; }
  /// @param k the link, 1..n
  /// @return the arc length from the base origin to the start of its segment, m
  double segmentStart(int k) const { return seg_start_[static_cast<size_t>(k)]; }

  /// s of a point on link k: the arc length of its projection on the link's segment, over L.
  /// @param dyn a workspace at the current q (kinematics updated)
  /// @param k the link, 1..n
  /// @param p_W the point in the world frame, m
  /// @return s in [0, 1]
  double sOfPoint(const Dynamics& dyn, int k, const Eigen::Vector3d& p_W) const;
  /// @param dyn a workspace at the current q (kinematics updated)
  /// @param s the skeleton coordinate, [0, 1]
  /// @param[out] link_out if given, the link the point lies on (1..n; 0 on the base segment)
  /// @return the skeleton point at s, world frame, m
  Eigen::Vector3d pointOfS(const Dynamics& dyn, double s, int* link_out = nullptr) const;

 private:
  int dof_ = 0;
  double length_ = 0.0;
  std::array<double, kMaxDof + 1> seg_len_{}, seg_start_{};
};

}  // namespace proprio
