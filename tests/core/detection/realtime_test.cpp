// The per-sample path allocates nothing: every heap allocation of the process (C++ new and C
// malloc, MuJoCo's included) is counted while CollisionMonitor::update runs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <tuple>

#include "proprio/core/monitor.h"
#include "proprio/localization/event_localizer.h"
#include "proprio/sim/synthetic.h"
#include "support/alloc_counter.h"

namespace proprio {
namespace {

// A calibration with every parameter non-zero (its values do not matter here, only its path).
Calibration someCalibration(const RobotModel& model, EstimatorKind kind) {
  Calibration c;
  c.robot = model.name();
  c.joints = model.dof();
  c.estimator = toString(kind);
  c.parameters = Eigen::VectorXd::LinSpaced(Calibration::parameterCount(model.dof()), -0.01, 0.01);
  return c;
}

// What runs beside the estimator: nothing, a calibration, or adaptive thresholds (learning on
// quiet samples, settling, the offset removed).
enum class Extra { kNone, kCalibration, kAdaptive };

class NoAllocation : public ::testing::TestWithParam<std::tuple<EstimatorKind, Extra>> {};

TEST_P(NoAllocation, InCollisionMonitorUpdate) {
  const EstimatorKind kind = std::get<0>(GetParam());
  const Extra extra = std::get<1>(GetParam());
  const RobotModel model = RobotModel::load("iiwa14");
  SyntheticOptions so;
  // Adaptive thresholds need a few seconds of quiet samples before they take over.
  so.duration_s = extra == Extra::kAdaptive ? 20.0 : 6.0;
  so.push_interval_s = extra == Extra::kAdaptive ? 3.0 : 1.0;
  so.with_velocity = kind != EstimatorKind::kDirect;  // also exercise q-differencing
  const Recording rec = makeSyntheticRecording(model, "iiwa14", so);
  MonitorOptions o;
  o.estimator = kind;
  if (extra == Extra::kCalibration) o.calibration = someCalibration(model, kind);
  o.detector.adaptive.enabled = extra == Extra::kAdaptive;
  CollisionMonitor mon(model, o);
  // The counter itself must see allocations, or a zero below would prove nothing.
  ASSERT_TRUE(test::counterSeesAllocations());
  int events = 0;
  size_t allocations = 0;
  bool adapted = false;
  {
    test::CountAllocations guard;
    for (const Sample& s : rec.samples) {
      const MonitorOutput& out = mon.update(s);
      events += out.detection.transition == Transition::kStarted ? 1 : 0;
      mon.setReacting(out.detection.in_collision);  // as a closed loop tells it (a hold)
      adapted = adapted || (out.thresholds && out.offset && out.offset->squaredNorm() > 0.0);
    }
    // A rejected sample and a reset take the same path.
    Sample bad = rec.samples.back();
    bad.tau[0] = std::numeric_limits<double>::quiet_NaN();
    mon.update(bad);
    mon.reset();
    mon.update(rec.samples.front());
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(events, 0);  // the run did detect something: the path with events was exercised
  if (extra == Extra::kAdaptive) EXPECT_TRUE(adapted);  // ... and the adaptive one
}

INSTANTIATE_TEST_SUITE_P(
    Estimators, NoAllocation,
    ::testing::Combine(::testing::Values(EstimatorKind::kMomentum, EstimatorKind::kDirect,
                                         EstimatorKind::kRobot),
                       ::testing::Values(Extra::kNone, Extra::kCalibration, Extra::kAdaptive)),
    [](const auto& info) {
      const Extra e = std::get<1>(info.param);
      return std::string(toString(std::get<0>(info.param))) + (e == Extra::kCalibration
                                                                   ? "_calibrated"
                                                               : e == Extra::kAdaptive ? "_adaptive"
                                                                                       : "");
    });

// The monitor with the surface method's event localizer behind it (as the ROS node runs them):
// estimates at each event's start, while it lasts and at its end, the noise measured on the
// quiet samples, all without an allocation.
TEST(NoAllocation, InEventLocalizerUpdateWithTheSurfaceMethod) {
  const RobotModel model = RobotModel::load("iiwa14");
  SyntheticOptions so;
  so.duration_s = 12.0;
  so.push_interval_s = 3.0;
  so.links = {4, 6};
  const Recording rec = makeSyntheticRecording(model, "iiwa14", so);
  CollisionMonitor mon(model);
  EventLocalizerOptions eo;
  eo.noise_min_s = 0.5;
  eo.rise.observer_gain = observerLagGain(mon.options());
  EventLocalizer loc(model, mon.options().detector.thresholds, eo);
  int estimates = 0, rises = 0;
  size_t allocations = 0;
  {
    test::CountAllocations guard;
    for (const Sample& s : rec.samples) {
      const MonitorOutput& out = mon.update(s);
      if (!loc.update(s, out)) continue;
      ++estimates;
      rises += out.detection.transition == Transition::kEnded && std::isfinite(loc.rise());
    }
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(estimates, 4);
  EXPECT_GT(rises, 1);                    // each event's rise was measured too
  EXPECT_EQ(loc.jointNoise().size(), 7);  // the measured noise was in use
}

}  // namespace
}  // namespace proprio
