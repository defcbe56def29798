#include "proprio/core/detector.h"

#include <gtest/gtest.h>

#include <cmath>

#include "proprio/core/error.h"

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
  o.announce_evidence_s = 0.0;  // the duration alone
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
  DetectorOptions o = iiwaOptions();
  o.announce_evidence_s = 0.0;  // the duration alone
  ThresholdDetector d(o);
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

// The evidence rule: a stretch far over its threshold is announced once ∫ (ratio − 1) dt reaches
// announce_evidence_s, one just over it after min_duration_s as before, and one sample alone
// never (the trapezoid needs two).
TEST(ThresholdDetector, StrongStretchesAreAnnouncedOnTheirEvidence) {
  DetectorOptions o = iiwaOptions();
  o.min_duration_s = 0.01;
  o.announce_evidence_s = 0.001;
  auto first_announcement = [&](double tau2) {
    ThresholdDetector d(o);
    Transitions run;
    feed(
        d, 0.0, 0.1,
        [](double) {
          return torque({0, 0, 0, 0, 0, 0, 0});
        },
        run);
    feed(
        d, 0.1, 0.2,
        [&](double) {
          return torque({0, tau2, 0, 0, 0, 0, 0});
        },
        run);
    return run.started.empty() ? -1.0 : run.started[0].t_detect - run.started[0].t_start;
  };
  // Twice the threshold: 1 ms of evidence one sample after the start.
  EXPECT_NEAR(first_announcement(5.0), 0.001, 1e-6);
  // 1.25 times: 0.25 ms per sample, four samples after the start.
  EXPECT_NEAR(first_announcement(3.125), 0.004, 1e-6);
  // 1.05 times: the minimum duration comes first.
  EXPECT_NEAR(first_announcement(2.625), 0.01, 1e-6);
  // Off: the duration alone, whatever the ratio.
  o.announce_evidence_s = 0.0;
  EXPECT_NEAR(first_announcement(5.0), 0.01, 1e-6);

  // One sample 100 times over, then quiet: no event.
  o.announce_evidence_s = 0.001;
  ThresholdDetector d(o);
  Transitions run;
  feed(
      d, 0.0, 0.3,
      [](double t) {
        return torque({0, std::abs(t - 0.1) < 5e-4 ? 250.0 : 0.0, 0, 0, 0, 0, 0});
      },
      run);
  EXPECT_TRUE(run.started.empty());

  o.announce_evidence_s = -1.0;
  EXPECT_THROW(ThresholdDetector bad(o), Error);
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

// Two levels: announced as a contact at 1.5 × th (on its evidence, 1 ms two samples after the
// start), a collision once 2 × th is passed; with one level every event is a collision from its
// announcement.
TEST(ThresholdDetector, AContactBecomesACollisionAtTheCollisionLevel) {
  const auto ramp = [](double t) {  // joint 5 (th 1 N·m): 1.5 from 1 s, 2.5 from 1.2 s
    return torque({0, 0, 0, 0, t >= 1.2 ? 2.5 : t >= 1.0 ? 1.5 : 0.0, 0, 0});
  };
  for (const double ratio : {1.0, 2.0}) {
    DetectorOptions o = iiwaOptions();
    o.collision_ratio = ratio;
    ThresholdDetector d(o);
    double started = -1, escalated = -1;
    bool collision_at_start = true;
    for (int ms = 0; ms < 1500; ++ms) {
      const DetectionState s = d.update(1e-3 * ms, ramp(1e-3 * ms));
      if (s.transition == Transition::kStarted) {
        started = 1e-3 * ms;
        collision_at_start = s.collision;
      }
      if (s.escalated) escalated = 1e-3 * ms;
      if (s.escalated) EXPECT_TRUE(s.collision && s.in_collision);
    }
    EXPECT_NEAR(started, 1.002, 1e-9);
    EXPECT_EQ(d.event().two_levels, ratio > 1.0);
    EXPECT_TRUE(d.event().collision);
    if (ratio == 1.0) {
      EXPECT_TRUE(collision_at_start);
      EXPECT_NEAR(escalated, 1.002, 1e-9);
    } else {
      EXPECT_FALSE(collision_at_start);
      EXPECT_NEAR(escalated, 1.2, 1e-9);
      EXPECT_NEAR(d.event().t_collision, 1.2, 1e-9);
    }
  }
  // Absolute collision thresholds instead of the ratio: joint 5's at 3 N·m is never reached.
  DetectorOptions o = iiwaOptions();
  o.collision_thresholds = JointVector::Constant(7, 3.0);
  ThresholdDetector d(o);
  for (int ms = 0; ms < 1500; ++ms) d.update(1e-3 * ms, ramp(1e-3 * ms));
  EXPECT_TRUE(d.event().ongoing());
  EXPECT_FALSE(d.event().collision);
  EXPECT_TRUE(std::isnan(d.event().t_collision));
}

TEST(ThresholdDetector, RejectsBadThresholds) {
  DetectorOptions o = iiwaOptions();
  o.thresholds[2] = 0.0;
  EXPECT_THROW(ThresholdDetector{o}, Error);
  o.thresholds[2] = std::nan("");
  EXPECT_THROW(ThresholdDetector{o}, Error);
  EXPECT_THROW(ThresholdDetector{DetectorOptions{}}, Error);
  o = iiwaOptions();
  o.collision_ratio = 0.5;
  EXPECT_THROW(ThresholdDetector{o}, Error);
  o.collision_ratio = 1.0;
  o.collision_thresholds = JointVector::Constant(3, 1.0);
  EXPECT_THROW(ThresholdDetector{o}, Error);
  o.collision_thresholds = JointVector::Constant(7, -1.0);
  EXPECT_THROW(ThresholdDetector{o}, Error);
}

}  // namespace
}  // namespace proprio
