// Small geometry helpers for the simulator: capsules of a robot model and their distances.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "proprio/core/dynamics.h"

namespace proprio::sim {

/// A capsule (a sphere when a == b) fixed to link `link` (0 = base), in the link's frame.
struct Capsule {
  int link = 0;
  Eigen::Vector3d a_L, b_L;
  double radius = 0.0;
};

/// The capsule and sphere collision geoms of the model's base and links.
std::vector<Capsule> robotCapsules(const RobotModel& model);

/// Distance between the segments [p0, p1] and [q0, q1].
double segmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& q0, const Eigen::Vector3d& q1);

/// Closest point to p on the segment [a, b].
Eigen::Vector3d closestOnSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& p);

/// Unit quaternion (w, x, y, z) rotating the x axis onto `dir`.
Eigen::Vector4d quatFromX(const Eigen::Vector3d& dir);
/// Unit quaternion (w, x, y, z) rotating the z axis onto `dir`.
Eigen::Vector4d quatFromZ(const Eigen::Vector3d& dir);

/// A unit vector perpendicular to a.
Eigen::Vector3d perpendicular(const Eigen::Vector3d& a);

}  // namespace proprio::sim
