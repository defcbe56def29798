#include "proprio/core/skeleton.h"

#include <algorithm>

namespace proprio {

namespace {
// Vertex v of the skeleton polyline: 0 base origin, 1..n joint origins, n+1 flange.
Eigen::Vector3d vertex(const Dynamics& dyn, int v) {
  if (v == 0) return dyn.baseOrigin();
  if (v <= dyn.dof()) return dyn.jointOrigin(v);
  return dyn.flange();
}
}  // namespace

Skeleton::Skeleton(const RobotModel& model) : dof_(model.dof()) {
  Dynamics dyn(model);
  JointVector q = JointVector::Zero(dof_);
  dyn.updateKinematics(q);
  double acc = 0.0;
  for (int k = 0; k <= dof_; ++k) {
    seg_start_[static_cast<size_t>(k)] = acc;
    const double len = (vertex(dyn, k + 1) - vertex(dyn, k)).norm();
    seg_len_[static_cast<size_t>(k)] = len;
    acc += len;
  }
  length_ = acc;
}

double Skeleton::sOfPoint(const Dynamics& dyn, int k, const Eigen::Vector3d& p_W) const {
  const Eigen::Vector3d a = vertex(dyn, k), b = vertex(dyn, k + 1);
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double u = len2 > 0.0 ? std::clamp((p_W - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (segmentStart(k) + u * segmentLength(k)) / length_;
}

Eigen::Vector3d Skeleton::pointOfS(const Dynamics& dyn, double s, int* link_out) const {
  const double l = std::clamp(s, 0.0, 1.0) * length_;
  int k = 0;
  while (k < dof_ && l > segmentStart(k + 1)) ++k;
  // Zero-length segments (joint axes that meet) are skipped by the loop above.
  const double len = segmentLength(k);
  const double u = len > 0.0 ? std::clamp((l - segmentStart(k)) / len, 0.0, 1.0) : 0.0;
  if (link_out) *link_out = k;
  return vertex(dyn, k) + u * (vertex(dyn, k + 1) - vertex(dyn, k));
}

}  // namespace proprio
