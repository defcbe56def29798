#include "proprio/core/monitor.h"

#include <gtest/gtest.h>

#include <limits>

#include "proprio/core/calibration.h"
#include "proprio/core/dynamics.h"
#include "proprio/core/error.h"
#include "proprio/localization/localization.h"
#include "proprio/sim/synthetic.h"

namespace proprio {
namespace {

TEST(CollisionMonitor, RejectsBadSamplesWithAStatusAndIgnoresThem) {
  const RobotModel model = RobotModel::load("iiwa14");
  CollisionMonitor mon(model);
  Sample s = Sample::zeros(7);
  s.t = 0.0;
  EXPECT_NE(mon.update(s).status, Status::kNonIncreasingTime);
  s.t = 0.001;
  EXPECT_EQ(mon.update(s).status, Status::kOk);

  Sample nan = s;
  nan.t = 0.002;
  nan.tau[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(mon.update(nan).status, Status::kNonFinite);
  Sample inf = s;
  inf.t = 0.002;
  inf.q[0] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(mon.update(inf).status, Status::kNonFinite);

  Sample small = Sample::zeros(6);
  small.t = 0.002;
  EXPECT_EQ(mon.update(small).status, Status::kWrongSize);

  Sample back = s;
  back.t = 0.0005;
  EXPECT_EQ(mon.update(back).status, Status::kNonIncreasingTime);
  back.t = 0.001;  // equal time is not increasing either
  EXPECT_EQ(mon.update(back).status, Status::kNonIncreasingTime);

  // A good sample after the bad ones is used; the estimate stays finite.
  s.t = 0.002;
  const MonitorOutput& out = mon.update(s);
  EXPECT_EQ(out.status, Status::kOk);
  EXPECT_TRUE(out.tau_ext.allFinite());
}

TEST(CollisionMonitor, WrongThresholdCountIsAnError) {
  const RobotModel model = RobotModel::load("iiwa14");
  MonitorOptions o;
  o.detector.thresholds = JointVector::Constant(6, 1.0);
  EXPECT_THROW(CollisionMonitor(model, o), Error);
}

TEST(CollisionMonitor, DetectsSyntheticPushesOnTheIiwa) {
  const RobotModel model = RobotModel::load("iiwa14");
  SyntheticOptions so;
  so.duration_s = 20.0;
  so.seed = 4;
  so.force_min_n = 40.0;
  so.links = {4, 5, 6};
  const Recording rec = makeSyntheticRecording(model, "iiwa14", so);
  CollisionMonitor mon(model);
  int started = 0, in_contact_and_detected = 0, in_contact = 0;
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const MonitorOutput& out = mon.update(rec.samples[i]);
    started += out.detection.transition == Transition::kStarted ? 1 : 0;
    // Count samples well inside a contact (0.1 s after its start).
    if (rec.truth[i].contact && i >= 100 && rec.truth[i - 100].contact) {
      ++in_contact;
      in_contact_and_detected += out.detection.in_collision ? 1 : 0;
    }
  }
  int events = 0;
  for (const auto& t : rec.truth) events = std::max(events, t.event);
  ASSERT_GT(events, 2);
  EXPECT_EQ(started, events);
  EXPECT_GT(static_cast<double>(in_contact_and_detected) / in_contact, 0.95);
}

}  // namespace
}  // namespace proprio

namespace proprio {
namespace {

// Objects built from a temporary model keep their own handle of it (under ASan in the sanitizer
// build, a dangling reference would be a use after free).
TEST(Ownership, ObjectsBuiltFromATemporaryModelOutliveIt) {
  CollisionMonitor monitor(RobotModel::load("panda"));
  Dynamics dyn(RobotModel::load("iiwa14"));
  SurfaceLocalizer localizer(RobotModel::load("iiwa14"));
  CalibrationModel calibration(RobotModel::load("iiwa14"));
  Sample s = Sample::zeros(7);
  s.q << 0.0, 0.5, 0.0, -1.2, 0.0, 0.8, 0.0;
  Dynamics reference(RobotModel::load("panda"));
  reference.updateKinematics(s.q);
  JointVector g;
  reference.gravity(g);
  for (int i = 0; i < 200; ++i) {
    s.t = 1e-3 * i;
    s.tau = g;
    const MonitorOutput& out = monitor.update(s);
    ASSERT_TRUE(out.status == Status::kOk || out.status == Status::kWarmingUp);
  }
  EXPECT_FALSE(monitor.update(s).detection.in_collision);
  EXPECT_EQ(monitor.model().name(), "panda");
  dyn.update(s.q, JointVector::Zero(7));
  EXPECT_GT(dyn.massMatrix()(0, 0), 0.0);
  PointJacobian J;
  dyn.pointJacobian(4, Eigen::Vector3d(0.07, 0.0, 0.1), J);
  const JointVector tau = J.transpose() * Eigen::Vector3d(40.0, 0.0, 0.0);
  const ContactEstimate e = localizer.estimate(s.q, tau);
  EXPECT_TRUE(e.valid);
  Eigen::MatrixXd A(7, Calibration::parameterCount(7)), B(7, Calibration::parameterCount(7));
  calibration.regressor(s.q, JointVector::Zero(7), A, B);
  EXPECT_TRUE(B.allFinite());
}

}  // namespace
}  // namespace proprio
