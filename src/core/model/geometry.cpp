#include "core/model/geometry.h"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>

namespace proprio::sim {

std::vector<Capsule> robotCapsules(const RobotModel& model) {
  const mjModel* m = model.mj();
  std::vector<int> body_link(static_cast<size_t>(m->nbody), -1);
  body_link[static_cast<size_t>(model.baseBody())] = 0;
  for (int k = 1; k <= model.dof(); ++k) body_link[static_cast<size_t>(model.linkBody(k))] = k;
  std::vector<Capsule> out;
  for (int g = 0; g < m->ngeom; ++g) {
    const int link = body_link[static_cast<size_t>(m->geom_bodyid[g])];
    if (link < 0) continue;
    const int type = m->geom_type[g];
    if (type != mjGEOM_CAPSULE && type != mjGEOM_SPHERE && type != mjGEOM_CYLINDER) continue;
    const Eigen::Vector3d pos(m->geom_pos + 3 * g);
    const Eigen::Quaterniond q(m->geom_quat[4 * g], m->geom_quat[4 * g + 1],
                               m->geom_quat[4 * g + 2], m->geom_quat[4 * g + 3]);
    const double half = type == mjGEOM_SPHERE ? 0.0 : m->geom_size[3 * g + 1];
    const Eigen::Vector3d axis = q.toRotationMatrix().col(2);
    out.push_back({link, pos - half * axis, pos + half * axis, m->geom_size[3 * g]});
  }
  return out;
}

Eigen::Vector3d closestOnSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  if (len2 <= 0.0) return a;
  return a + std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) * ab;
}

// Ericson, Real-Time Collision Detection, 5.1.9.
double segmentDistance(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                       const Eigen::Vector3d& p2, const Eigen::Vector3d& q2) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s = 0.0, t = 0.0;
  constexpr double kEps = 1e-12;
  if (a <= kEps && e <= kEps) return r.norm();
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p1 + s * d1) - (p2 + t * d2)).norm();
}

Eigen::Vector3d perpendicular(const Eigen::Vector3d& a) {
  const Eigen::Vector3d t =
      std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return a.cross(t).normalized();
}

namespace {
Eigen::Vector4d quatFrom(const Eigen::Vector3d& from, const Eigen::Vector3d& dir) {
  const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(from, dir.normalized());
  return {q.w(), q.x(), q.y(), q.z()};
}
}  // namespace

Eigen::Vector4d quatFromX(const Eigen::Vector3d& dir) {
  return quatFrom(Eigen::Vector3d::UnitX(), dir);
}
Eigen::Vector4d quatFromZ(const Eigen::Vector3d& dir) {
  return quatFrom(Eigen::Vector3d::UnitZ(), dir);
}

}  // namespace proprio::sim
