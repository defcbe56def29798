// Adaptive thresholds through the monitor, on the robot's own estimate passed through (so that
// τ_ext is exactly what the test writes): what they learn on quiet samples, what they leave out,
// and how an event that settled at a new offset ends.
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include <cmath>
#include <functional>
#include <memory>
#include <random>

#include "proprio/core/error.h"
#include "proprio/core/monitor.h"

namespace proprio {
namespace {

struct Transitions {
  std::vector<Event> started, ended;
};

class Adaptive : public ::testing::Test {
 protected:
  Adaptive() : model_(RobotModel::load("iiwa14")) {
    options_.estimator = EstimatorKind::kRobot;
    options_.detector.adaptive.enabled = true;
  }
  // τ_ext(t) plus Gaussian noise of `sigma` on every joint at 1 kHz from t0 to t1, the arm
  // moving at `speed` rad/s on joint 1; `after` runs after each sample.
  void feed(CollisionMonitor& m, double t0, double t1, double sigma,
            const std::function<JointVector(double)>& tau, Transitions& run, double speed = 0.0,
            const std::function<void()>& after = {}) {
    std::normal_distribution<double> n(0.0, sigma);
    for (double t = t0; t < t1 - 1e-12; t += 0.001) {
      Sample s = Sample::zeros(7);
      s.t = t;
      s.dq[0] = speed;
      s.has_tau_ext_robot = true;
      s.tau_ext_robot = tau(t);
      for (int j = 0; j < 7; ++j) s.tau_ext_robot[j] += n(rng_);
      const MonitorOutput& out = m.update(s);
      ASSERT_EQ(out.status, Status::kOk);
      if (out.detection.transition == Transition::kStarted) run.started.push_back(*out.event);
      if (out.detection.transition == Transition::kEnded) run.ended.push_back(*out.event);
      last_ = out;
      if (after) after();
    }
  }
  // A monitor with a floor of 0.05 N·m warmed up on 5 s of quiet samples of noise `sigma`.
  std::unique_ptr<CollisionMonitor> warmedUp(double sigma, Transitions& run) {
    options_.detector.adaptive.floor_nm = JointVector::Constant(7, 0.05);
    auto m = std::make_unique<CollisionMonitor>(model_, options_);
    feed(
        *m, 0.0, 5.0, sigma, [](double) { return offset(0.0); }, run);
    return m;
  }
  static JointVector offset(double j1) {
    JointVector v = JointVector::Zero(7);
    v[0] = j1;
    v[6] = 0.3;
    return v;
  }
  RobotModel model_;
  MonitorOptions options_;
  std::mt19937_64 rng_{5};
  MonitorOutput last_;
};

// On quiet samples: the offset is learned and removed, the thresholds are the stated multiple of
// the noise (above the floor), and a contact between quiet stretches changes neither.
TEST_F(Adaptive, LearnTheNoiseAndOffsetOnQuietSamplesOnly) {
  options_.detector.adaptive.floor_nm = JointVector::Constant(7, 0.01);
  CollisionMonitor m(model_, options_);
  Transitions run;
  const double sigma = 0.05;
  feed(
      m, 0.0, 20.0, sigma, [](double) { return offset(0.8); }, run);
  EXPECT_TRUE(run.started.empty());  // the offset of 0.8 on joint 1 is no contact
  const JointVector th = *last_.thresholds, mu = *last_.offset;
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(th[j], 6.0 * sigma, 0.1 * 6.0 * sigma) << "joint " << j + 1;
  }
  EXPECT_NEAR(mu[0], 0.8, 0.01);
  EXPECT_NEAR(mu[6], 0.3, 0.01);
  // A 1 s contact of 3 N·m on joint 1, rising over 0.2 s: one event; afterwards the learned
  // noise and offset are what they were (the rise before the announcement stays out).
  auto push = [](double t) {
    JointVector v = offset(0.8);
    if (t >= 21.0 && t < 22.0) v[0] += 3.0 * std::min(1.0, (t - 21.0) / 0.2);
    return v;
  };
  feed(m, 20.0, 30.0, sigma, push, run);
  ASSERT_EQ(run.started.size(), 1u);
  EXPECT_EQ(run.ended.size(), 1u);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR((*last_.thresholds)[j], th[j], 0.1 * th[j]);
  EXPECT_NEAR((*last_.offset)[0], 0.8, 0.01);
}

// The floor holds where the noise is smaller; until warmed up, the fixed thresholds serve.
TEST_F(Adaptive, TheFloorAndTheFixedThresholdsBeforeWarmUp) {
  CollisionMonitor m(model_, options_);
  const JointVector floor = adaptiveFloor(model_, m.options().detector);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(floor[j], 0.005 * model_.torqueLimit()[j], 1e-12);
  Transitions run;
  feed(
      m, 0.0, 1.0, 0.001, [](double) { return offset(0.0); }, run);
  EXPECT_EQ(*last_.thresholds, m.options().detector.thresholds);  // not yet: the paper's
  feed(
      m, 1.0, 5.0, 0.001, [](double) { return offset(0.0); }, run);
  EXPECT_EQ(*last_.thresholds, floor);
}

// After a touch the estimate can stay at a new level (a sensor's hysteresis): the event ends
// once it has settled, the new level becomes the offset, and the threshold of that joint rises
// above the shift. A static load, which keeps its peak, stays one event.
TEST_F(Adaptive, AnEventThatSettledAtANewOffsetEnds) {
  Transitions run;
  const double sigma = 0.002;
  auto monitor = warmedUp(sigma, run);
  CollisionMonitor& m = *monitor;
  auto touch = [](double t) {
    JointVector v = offset(0.0);
    if (t >= 5.0 && t < 5.3) v[0] += 4.0;
    if (t >= 5.3) v[4] += 0.2;  // joint 5 stays 0.2 N·m off after the touch
    return v;
  };
  feed(m, 5.0, 8.0, sigma, touch, run);
  ASSERT_EQ(run.started.size(), 1u);
  ASSERT_EQ(run.ended.size(), 1u);
  // It ended where the touch did: the first sample of the stretch it settled over.
  EXPECT_NEAR(run.ended[0].t_end, 5.3, 0.002);
  EXPECT_NEAR((*last_.offset)[4], 0.2, 0.01);
  // Twice the shift, forgotten over the 2.4 s of quiet since (window 10 s): well above the floor.
  EXPECT_GT((*last_.thresholds)[4], 2.0 * 0.2 * std::exp(-2.5 / 10.0) - 0.01);
  // A static load of 2 N·m on joint 1 for 6 s: one event, still on at its end.
  auto load = [](double t) {
    JointVector v = offset(0.0);
    v[4] += 0.2;
    if (t >= 10.0 && t < 16.0) v[0] += 2.0;
    return v;
  };
  feed(m, 8.0, 16.0, sigma, load, run);
  ASSERT_EQ(run.started.size(), 2u);
  EXPECT_EQ(run.ended.size(), 1u);
  EXPECT_TRUE(last_.detection.in_collision);
}

// Touches 0.35 s apart, each leaving joint 5 a little further off (a sensor's hysteresis, as
// after the real Panda's touches of link 6): each touch is its own event, since an event that
// settled is over at once; the release hold does not run again after the settling time.
TEST_F(Adaptive, TouchesThatFollowASettledOneAreTheirOwnEvents) {
  Transitions run;
  const double sigma = 0.002;
  auto monitor = warmedUp(sigma, run);
  CollisionMonitor& m = *monitor;
  const double period = 0.3 + 0.35, t0 = 5.0;  // 0.3 s touches, 0.35 s apart
  auto touches = [&](double t) {
    JointVector v = offset(0.0);
    const int k = static_cast<int>(std::floor((t - t0) / period));
    if (k >= 0 && k < 4) {
      if (t - t0 - k * period < 0.3) v[0] += 4.0;
      v[4] += 0.1 * (k + (t - t0 - k * period >= 0.3 ? 1 : 0));
    } else if (k >= 4) {
      v[4] += 0.4;
    }
    return v;
  };
  feed(m, t0, t0 + 4 * period + 1.0, sigma, touches, run);
  ASSERT_EQ(run.started.size(), 4u);
  ASSERT_EQ(run.ended.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_NEAR(run.started[k].t_start, t0 + k * period, 0.002) << "touch " << k + 1;
    EXPECT_NEAR(run.ended[k].t_end, t0 + k * period + 0.3, 0.002) << "touch " << k + 1;
  }
}

// Thresholds learned on an arm at rest do not hold once it moves (a model's error grows with
// the motion): σ warms up again on the moving arm, the fixed thresholds bounding it meanwhile,
// so the motion's larger noise raises no event. Without the rule (speed_factor 0) it does.
TEST_F(Adaptive, WarmUpAgainWhenTheArmMovesFasterThanItWasLearnedAt) {
  const double rest = 0.005, moving = 0.03;  // τ_ext noise at rest and in motion, N·m
  auto run = [&](double speed_factor, Transitions& events) {
    options_.detector.adaptive.floor_nm = JointVector::Constant(7, 0.01);
    options_.detector.adaptive.speed_factor = speed_factor;
    CollisionMonitor m(model_, options_);
    const auto quiet = [](double) { return offset(0.0); };
    feed(m, 0.0, 5.0, rest, quiet, events);  // standing: learned at 6 × 0.005
    EXPECT_NEAR((*last_.thresholds)[0], 6.0 * rest, 0.15 * 6.0 * rest);
    feed(m, 5.0, 6.0, moving, quiet, events, 0.5);  // moving at 0.5 rad/s
    JointVector during = *last_.thresholds;
    feed(m, 6.0, 20.0, moving, quiet, events, 0.5);
    return std::make_pair(during, JointVector(*last_.thresholds));
  };
  Transitions with, without;
  const auto [during, after] = run(AdaptiveThresholdOptions{}.speed_factor, with);
  EXPECT_TRUE(with.started.empty()) << with.started.size() << " events";
  for (int j = 0; j < 7; ++j) {
    EXPECT_GE(during[j], model_.defaults().thresholds[j]) << "joint " << j + 1;  // the fixed
    EXPECT_NEAR(after[j], 6.0 * moving, 0.15 * 6.0 * moving) << "joint " << j + 1;
  }
  run(0.0, without);
  EXPECT_GT(without.started.size(), 0u);
  // A speed below rest_speed is standing: the thresholds stay learned ones.
  options_.detector.adaptive.speed_factor = AdaptiveThresholdOptions{}.speed_factor;
  CollisionMonitor m(model_, options_);
  Transitions slow;
  feed(
      m, 0.0, 5.0, rest, [](double) { return offset(0.0); }, slow);
  feed(
      m, 5.0, 8.0, rest, [](double) { return offset(0.0); }, slow, 0.04);
  EXPECT_NEAR((*last_.thresholds)[0], 6.0 * rest, 0.15 * 6.0 * rest);
}

TEST_F(Adaptive, AReactionsMotionIsNotLearnedFromAndMeetsTheFixedThresholds) {
  // A reaction moves the arm otherwise than the plan did (on a light arm, its retreat's τ_ext
  // crossed thresholds learned on the plan: false reactions in cascade). While the closed loop
  // says a reaction is on, and for warmup_s after, the fixed thresholds bound the learned ones
  // and nothing is learned.
  const JointVector fixed = model_.defaults().thresholds;
  const auto moved = [&](double) {
    JointVector v = offset(0.0);
    v[1] = 0.5 * fixed[1];  // the reaction's motion: half the fixed threshold on joint 2
    return v;
  };
  const auto quiet = [](double) { return offset(0.0); };
  Transitions held;
  auto m = warmedUp(0.005, held);
  const JointVector learned = *last_.thresholds;
  ASSERT_LT(learned[1], 0.1 * fixed[1]);
  feed(*m, 5.0, 6.0, 0.02, moved, held, 0.0, [&] { m->setReacting(true); });
  EXPECT_TRUE(held.started.empty()) << held.started.size() << " events";
  for (int j = 0; j < 7; ++j) EXPECT_GE((*last_.thresholds)[j], fixed[j]) << "joint " << j + 1;
  feed(*m, 6.0, 7.9, 0.005, quiet, held);  // within warmup_s (2 s) of the reaction's end
  EXPECT_TRUE(held.started.empty());
  EXPECT_GE((*last_.thresholds)[1], fixed[1]);
  feed(*m, 7.9, 9.0, 0.005, quiet, held);  // the hold is over: what was learned before it
  for (int j = 0; j < 7; ++j)
    EXPECT_NEAR((*last_.thresholds)[j], learned[j], 0.2 * learned[j]) << "joint " << j + 1;
  // Without it, the same motion is an event at once.
  Transitions told_nothing;
  auto plain = warmedUp(0.005, told_nothing);
  feed(*plain, 5.0, 6.0, 0.02, moved, told_nothing);
  ASSERT_FALSE(told_nothing.started.empty());
  EXPECT_LT(told_nothing.started.front().t_start, 5.01);
}

TEST_F(Adaptive, RejectsBadOptions) {
  options_.detector.adaptive.multiple = 0.0;
  EXPECT_THROW(CollisionMonitor(model_, options_), Error);
  options_.detector.adaptive.multiple = 6.0;
  options_.detector.adaptive.floor_nm = JointVector::Constant(3, 0.1);
  EXPECT_THROW(CollisionMonitor(model_, options_), Error);
  options_.detector.adaptive.floor_nm = JointVector::Constant(7, -0.1);
  EXPECT_THROW(CollisionMonitor(model_, options_), Error);
  options_.detector.adaptive.floor_nm = JointVector();
  options_.detector.adaptive.speed_factor = -1.0;
  EXPECT_THROW(CollisionMonitor(model_, options_), Error);
  options_.detector.adaptive.speed_factor = 2.0;
  // Checked whether or not they are on, each field by name.
  options_.detector.adaptive.enabled = false;
  EXPECT_NO_THROW(CollisionMonitor(model_, options_));
  for (double AdaptiveThresholdOptions::*field :
       {&AdaptiveThresholdOptions::settle_fraction, &AdaptiveThresholdOptions::hysteresis_multiple,
        &AdaptiveThresholdOptions::floor_fraction, &AdaptiveThresholdOptions::window_s}) {
    MonitorOptions bad = options_;
    bad.detector.adaptive.*field = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(CollisionMonitor(model_, bad), Error);
  }
  options_.detector.adaptive.settle_fraction = 1.5;
  try {
    CollisionMonitor refused(model_, options_);
    ADD_FAILURE() << "settle_fraction 1.5 accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("option settle_fraction must be finite and in [0, 1]"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace proprio
