// The localizers against pushes of known force at known points of the collision surface.
#include "proprio/localization.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <Eigen/Geometry>

#include <random>

#include "support/helpers.h"

namespace proprio {
namespace {

struct Push {
  JointVector q, tau;
  int link;
  Eigen::Vector3d point, force;
};

// A random configuration and a push, normal to the surface and 20–80 N, at a random point of
// one of the link's collision capsules (MuJoCo's geoms) that no other capsule of it covers.
Push randomPush(const RobotModel& model, std::mt19937_64& rng, int link) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const mjModel* m = model.mj();
  Dynamics dyn(model);
  Push p;
  JointVector dq;
  test::randomState(model, rng, p.q, dq);
  dyn.updateKinematics(p.q);
  std::vector<int> geoms;
  for (int g = 0; g < m->ngeom; ++g)
    if (m->geom_bodyid[g] == model.linkBody(link) && m->geom_type[g] == mjGEOM_CAPSULE) geoms.push_back(g);
  auto axisOf = [&](int g) {
    const Eigen::Quaterniond qg(m->geom_quat[4 * g], m->geom_quat[4 * g + 1], m->geom_quat[4 * g + 2],
                                m->geom_quat[4 * g + 3]);
    return Eigen::Matrix3d(qg.toRotationMatrix());
  };
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int g = geoms[rng() % geoms.size()];
    const Eigen::Matrix3d Rg = axisOf(g);
    const Eigen::Vector3d c(m->geom_pos + 3 * g);
    const double r = m->geom_size[3 * g], h = m->geom_size[3 * g + 1];
    const double ang = 2 * M_PI * u(rng);
    const Eigen::Vector3d n_L = Rg * Eigen::Vector3d(std::cos(ang), std::sin(ang), 0.0);
    const Eigen::Vector3d p_L = c + Rg * Eigen::Vector3d(0, 0, (2 * u(rng) - 1) * 0.8 * h) + r * n_L;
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

TEST(PaperLocalizer, FindsTheLinePointOfANormalPush) {
  const RobotModel model = RobotModel::load("iiwa14");
  PaperLocalizer loc(model);
  Skeleton skel(model);
  Dynamics dyn(model);
  std::mt19937_64 rng(1);
  int good = 0, total = 0;
  for (int i = 0; i < 40; ++i) {
    const Push p = randomPush(model, rng, 3 + i % 5);
    const ContactEstimate e = loc.estimate(p.q, p.tau);
    ASSERT_TRUE(e.valid);
    dyn.updateKinematics(p.q);
    const double s_true = skel.sOfPoint(dyn, p.link, p.point);
    // The paper's model puts the point on the axis: 7 cm from the surface point.
    total++;
    good += std::abs(e.s - s_true) * skel.length() < 0.03 && e.link == p.link ? 1 : 0;
  }
  EXPECT_GT(good, total * 6 / 10);
}

TEST(SurfaceLocalizer, RecoversPointAndForceOfSurfacePushes) {
  const RobotModel model = RobotModel::load("iiwa14");
  SurfaceLocalizer loc(model);
  EXPECT_GT(loc.candidateCount(), 500u);
  std::mt19937_64 rng(2);
  int good = 0, total = 0;
  for (int i = 0; i < 40; ++i) {
    const Push p = randomPush(model, rng, 4 + i % 4);
    const ContactEstimate e = loc.estimate(p.q, p.tau);
    ASSERT_TRUE(e.valid);
    ++total;
    if (e.link == p.link && (e.point - p.point).norm() < 0.03 &&
        (e.force - p.force).norm() < 0.1 * p.force.norm())
      ++good;
    else
      std::printf("miss: link %d/%d dist %.3f F %.1f/%.1f res %.3f amb %d\n", e.link, p.link,
                  (e.point - p.point).norm(), e.force.norm(), p.force.norm(), e.residual, e.ambiguous);
  }
  EXPECT_GT(good, total * 8 / 10);
}

}  // namespace
}  // namespace proprio
