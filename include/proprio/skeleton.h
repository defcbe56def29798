// The skeleton of ../shared/DATASET.md: the polyline base origin → joint 1..n origins → flange.
// Link k's segment runs from joint k's origin to joint k+1's (the flange for k = n); s = l / L.
#pragma once

#include <array>

#include <Eigen/Core>

#include "proprio/dynamics.h"

namespace proprio {

class Skeleton {
 public:
  /// Segment lengths are fixed by the kinematics: measured once at q = 0.
  explicit Skeleton(const RobotModel& model);
  /// Whole length L, m (1.306 for the iiwa 14 R820).
  double length() const { return length_; }
  /// Length of link k's segment (k = 1..n), m; of the base segment for k = 0.
  double segmentLength(int k) const { return seg_len_[static_cast<size_t>(k)]; }
  /// Arc length from the base origin to the start of link k's segment, m.
  double segmentStart(int k) const { return seg_start_[static_cast<size_t>(k)]; }

  /// s of a point p_W (world) on link k, with dynamics' kinematics at the current q.
  double sOfPoint(const Dynamics& dyn, int k, const Eigen::Vector3d& p_W) const;
  /// The skeleton point at s (world) and the link it lies on (1..n; 0 on the base segment).
  Eigen::Vector3d pointOfS(const Dynamics& dyn, double s, int* link_out = nullptr) const;

 private:
  int dof_ = 0;
  double length_ = 0.0;
  std::array<double, kMaxDof + 1> seg_len_{}, seg_start_{};
};

}  // namespace proprio
