// Pushes of known force at known points of a link's collision surface, for the localizers' tests.
#pragma once

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "proprio/core/dynamics.h"
#include "support/helpers.h"

namespace proprio::test {

struct Push {
  Eigen::Vector3d p_L, n_L;  // the point and its outward normal in the link's frame
  JointVector q, tau;
  int link;
  Eigen::Vector3d point, force;
};

// A random configuration and a push, normal to the surface and 20–80 N, at a random point of
// one of the link's collision capsules (MuJoCo's geoms) that no other capsule of it covers.
inline Push randomPush(const RobotModel& model, std::mt19937_64& rng, int link) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const mjModel* m = model.mj();
  Dynamics dyn(model);
  Push p;
  JointVector dq;
  test::randomState(model, rng, p.q, dq);
  dyn.updateKinematics(p.q);
  std::vector<int> geoms;
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_bodyid[g] == model.linkBody(link) && m->geom_type[g] == mjGEOM_CAPSULE)
      geoms.push_back(g);
  auto axisOf = [&](int g) {
    const Eigen::Quaterniond qg(m->geom_quat[4 * g], m->geom_quat[4 * g + 1],
                                m->geom_quat[4 * g + 2], m->geom_quat[4 * g + 3]);
    return Eigen::Matrix3d(qg.toRotationMatrix());
  };
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int g = geoms[rng() % geoms.size()];
    const Eigen::Matrix3d Rg = axisOf(g);
    const Eigen::Vector3d c(m->geom_pos + 3 * g);
    const double r = m->geom_size[3 * g], h = m->geom_size[3 * g + 1];
    const double ang = 2 * M_PI * u(rng);
    const Eigen::Vector3d n_L = Rg * Eigen::Vector3d(std::cos(ang), std::sin(ang), 0.0);
    const Eigen::Vector3d p_L =
        c + Rg * Eigen::Vector3d(0, 0, (2 * u(rng) - 1) * 0.8 * h) + r * n_L;
    bool covered = false;
    for (int o : geoms) {
      if (o == g) continue;
      const Eigen::Matrix3d Ro = axisOf(o);
      const Eigen::Vector3d co(m->geom_pos + 3 * o);
      const double ho = m->geom_size[3 * o + 1];
      const Eigen::Vector3d ax = Ro.col(2);
      const double t = std::clamp((p_L - co).dot(ax), -ho, ho);
      covered = covered || (p_L - (co + t * ax)).norm() < m->geom_size[3 * o] + 0.005;
    }
    if (covered) continue;
    const Eigen::Matrix3d R = dyn.linkRotation(link);
    p.link = link;
    p.p_L = p_L;
    p.n_L = n_L;
    p.point = dyn.linkPosition(link) + R * p_L;
    p.force = -(20.0 + 60.0 * u(rng)) * (R * n_L);
    PointJacobian J;
    dyn.pointJacobianWorld(link, p.point, J);
    p.tau = J.transpose() * p.force;
    return p;
  }
  ADD_FAILURE() << "no uncovered surface point on link " << link;
  return p;
}

}  // namespace proprio::test
