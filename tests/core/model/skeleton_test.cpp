#include "proprio/core/skeleton.h"

#include <gtest/gtest.h>

#include <random>

#include "support/helpers.h"

namespace proprio {
namespace {

TEST(Skeleton, Iiwa14LengthIsTheDataSheets) {
  const RobotModel m = RobotModel::load("iiwa14");
  const Skeleton s(m);
  EXPECT_NEAR(s.length(), 1.306, 1e-9);
  // Base to shoulder 0.36 m, shoulder to elbow 0.42 m, elbow to wrist 0.40 m, wrist to flange 0.126
  // m.
  EXPECT_NEAR(s.segmentStart(2), 0.36, 1e-9);
  EXPECT_NEAR(s.segmentStart(4), 0.78, 1e-9);
  EXPECT_NEAR(s.segmentStart(6), 1.18, 1e-9);
}

TEST(Skeleton, SegmentLengthsDoNotDependOnTheConfiguration) {
  for (const char* robot : {"iiwa14", "panda"}) {
    const RobotModel m = RobotModel::load(robot);
    const Skeleton s(m);
    Dynamics dyn(m);
    std::mt19937_64 rng(5);
    JointVector q, dq;
    for (int i = 0; i < 50; ++i) {
      test::randomState(m, rng, q, dq);
      dyn.updateKinematics(q);
      for (int k = 1; k < m.dof(); ++k)
        EXPECT_NEAR((dyn.jointOrigin(k + 1) - dyn.jointOrigin(k)).norm(), s.segmentLength(k), 1e-9)
            << robot << " link " << k;
    }
  }
}

TEST(Skeleton, PointOfSAndSOfPointAreInverse) {
  for (const char* robot : {"iiwa14", "panda"}) {
    const RobotModel m = RobotModel::load(robot);
    const Skeleton skel(m);
    Dynamics dyn(m);
    std::mt19937_64 rng(9);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    JointVector q, dq;
    for (int i = 0; i < 200; ++i) {
      test::randomState(m, rng, q, dq);
      dyn.updateKinematics(q);
      const double s = u(rng);
      int link = -1;
      const Eigen::Vector3d p = skel.pointOfS(dyn, s, &link);
      ASSERT_GE(link, 0);
      EXPECT_NEAR(skel.sOfPoint(dyn, link, p), s, 1e-9) << robot;
    }
  }
}

TEST(Skeleton, PointsOffTheLineProjectOntoTheirSegment) {
  const RobotModel m = RobotModel::load("iiwa14");
  const Skeleton skel(m);
  Dynamics dyn(m);
  dyn.updateKinematics(JointVector::Zero(7));
  // At q = 0 the iiwa stands straight up: link 4's segment runs z = 0.78 .. 0.9645 m.
  EXPECT_NEAR(skel.sOfPoint(dyn, 4, Eigen::Vector3d(0.08, 0.0, 0.85)) * skel.length(), 0.85, 1e-9);
  // Clipped to the segment.
  EXPECT_NEAR(skel.sOfPoint(dyn, 4, Eigen::Vector3d(0.0, 0.07, 2.0)) * skel.length(), 0.9645, 1e-9);
}

}  // namespace
}  // namespace proprio
