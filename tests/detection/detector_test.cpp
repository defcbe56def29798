#include "proprio/detector.h"

#include <gtest/gtest.h>

#include "proprio/error.h"

namespace proprio {
namespace {

DetectorOptions iiwaOptions() {
  DetectorOptions o;
  o.thresholds.resize(7);
  o.thresholds << 2.5, 2.5, 2, 2, 1, 1, 1;
  return o;
}

JointVector torque(std::initializer_list<double> v) {
  JointVector t(static_cast<int>(v.size()));
  int i = 0;
  for (double x : v) t[i++] = x;
  return t;
}

struct Transitions {
  std::vector<Event> started, ended;
};

// Feeds tau(t) at 1 kHz from t0 to t1.
template <typename F>
void feed(ThresholdDetector& d, double t0, double t1, F tau, Transitions& run) {
  for (double t = t0; t < t1 - 1e-12; t += 0.001) {
    const DetectionState s = d.update(t, tau(t));
    if (s.transition == Transition::kStarted) run.started.push_back(d.event());
    if (s.transition == Transition::kEnded) run.ended.push_back(d.event());
  }
}

TEST(ThresholdDetector, OneContactGivesOneEventDespiteNoiseAroundTheThreshold) {
  ThresholdDetector d(iiwaOptions());
  Transitions run;
  const auto zero = [](double) { return torque({0, 0, 0, 0, 0, 0, 0}); };
  // A contact whose joint-4 torque wobbles around its 2 N·m threshold for 0.5 s.
  const auto wobble = [](double t) {
    return torque({0, 0.3, 0, 2.0 + 0.6 * std::sin(2 * M_PI * 30 * t), 0, 0, 0});
  };
  feed(d, 0.0, 1.0, zero, run);
  feed(d, 1.0, 1.5, wobble, run);
  feed(d, 1.5, 2.5, zero, run);
  ASSERT_EQ(run.started.size(), 1u);
  ASSERT_EQ(run.ended.size(), 1u);
  const Event& e = run.ended[0];
  EXPECT_NEAR(e.t_start, 1.0, 0.02);
  EXPECT_NEAR(e.t_end, 1.5, 0.02);
  EXPECT_EQ(e.link, 4);
  EXPECT_NEAR(e.peak_tau_ext[3], 2.6, 0.01);
  EXPECT_LT(e.duration(e.t_end), 1.0);  // single
}

TEST(ThresholdDetector, SpikesShorterThanTheMinimumDurationAreIgnored) {
  DetectorOptions o = iiwaOptions();
  o.min_duration_s = 0.01;
  ThresholdDetector d(o);
  Transitions run;
  feed(
      d, 0.0, 0.005,
      [](double) {
        return torque({5, 0, 0, 0, 0, 0, 0});
      },
      run);
  feed(
      d, 0.005, 0.5,
      [](double) {
        return torque({0, 0, 0, 0, 0, 0, 0});
      },
      run);
  EXPECT_TRUE(run.started.empty());
}

TEST(ThresholdDetector, AnnouncesAfterTheMinimumDurationAndDatesTheStartBack) {
  ThresholdDetector d(iiwaOptions());
  Transitions run;
  feed(
      d, 0.0, 0.2,
      [](double) {
        return torque({0, 0, 0, 0, 0, 0, 0});
      },
      run);
  feed(
      d, 0.2, 0.4,
      [](double) {
        return torque({0, 3, 0, 0, 0, 0, 0});
      },
      run);
  ASSERT_EQ(run.started.size(), 1u);
  EXPECT_NEAR(run.started[0].t_start, 0.2, 1e-9);
  EXPECT_NEAR(run.started[0].t_detect, 0.21, 1.5e-3);
  EXPECT_TRUE(d.event().ongoing());
}

TEST(ThresholdDetector, LinkIsTheMostDistalJointOverItsThreshold) {
  ThresholdDetector d(iiwaOptions());
  // Joints 2 and 5 over, joint 7 under its threshold.
  const DetectionState s = d.update(0.0, torque({0, 10, 0, 0, 1.5, 0, 0.9}));
  EXPECT_TRUE(s.over_threshold);
  EXPECT_EQ(s.link, 5);
}

TEST(ThresholdDetector, LongContactsAreContinuousAndNearbyBurstsMerge) {
  ThresholdDetector d(iiwaOptions());
  Transitions run;
  const auto on = [](double) { return torque({0, 0, 0, 0, 0, 2.0, 0}); };
  const auto off = [](double) { return torque({0, 0, 0, 0, 0, 0, 0}); };
  feed(d, 0.0, 0.8, on, run);
  feed(d, 0.8, 0.9, off, run);  // a 0.1 s lull: shorter than the release hold
  feed(d, 0.9, 1.6, on, run);
  feed(d, 1.6, 2.0, off, run);
  ASSERT_EQ(run.started.size(), 1u);
  ASSERT_EQ(run.ended.size(), 1u);
  EXPECT_GT(run.ended[0].duration(run.ended[0].t_end), 1.0);
  EXPECT_EQ(run.ended[0].link, 6);
}

TEST(ThresholdDetector, RejectsBadThresholds) {
  DetectorOptions o = iiwaOptions();
  o.thresholds[2] = 0.0;
  EXPECT_THROW(ThresholdDetector{o}, Error);
  o.thresholds[2] = std::nan("");
  EXPECT_THROW(ThresholdDetector{o}, Error);
  EXPECT_THROW(ThresholdDetector{DetectorOptions{}}, Error);
}

}  // namespace
}  // namespace proprio
