// The rise of an event's torque (rise.h): against ramps put through the momentum observer's own
// recurrence, and against the simulator's force pushes, whose label is their force's rise.
#include "proprio/core/rise.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "proprio/core/offline.h"
#include "proprio/sim/simulator.h"
#include "proprio/train/evaluation.h"

namespace proprio {
namespace {

// τ_ext of a force ramping from 0 to 1 over ramp_s from t = 0.5 s (then held), in a fixed
// direction, as the observer sees it: through its discrete first-order lag at `rate_hz` (gain 0:
// the torque itself).
struct RampStream {
  std::vector<double> t;
  std::vector<JointVector> tau;
};
RampStream ramp(double ramp_s, double rate_hz, double gain) {
  RampStream s;
  JointVector dir(7);
  dir << 0.1, -0.8, 0.3, 0.5, -0.2, 0.1, 0.05;
  const double dt = 1.0 / rate_hz;
  double r = 0.0;
  for (int k = 0; k * dt < 1.5; ++k) {
    const double t = k * dt;
    // The mean of the ramp's force over the step (what the momentum's change integrates).
    auto force = [&](double x) { return std::clamp((x - 0.5) / ramp_s, 0.0, 1.0); };
    double mean = 0.0;
    for (int m = 0; m < 20; ++m) mean += force(t - dt + (m + 0.5) * dt / 20) / 20;
    r = gain > 0.0 ? r + gain * dt * (mean - r) : force(t);
    s.t.push_back(t);
    s.tau.push_back(10.0 * r * dir);
  }
  return s;
}

double riseOf(const RampStream& s, const RiseOptions& o) {
  const JointVector inv = JointVector::Constant(7, 1.0);
  long first = 0;  // the first sample over a threshold of 1 N·m
  while (first < static_cast<long>(s.t.size()) &&
         s.tau[static_cast<size_t>(first)].cwiseAbs().maxCoeff() <= 1.0)
    ++first;
  return torqueRise(
      0, first, static_cast<long>(s.t.size()), [&](long k) { return s.t[static_cast<size_t>(k)]; },
      [&](long k) -> const JointVector& { return s.tau[static_cast<size_t>(k)]; },
      JointVector::Zero(7), inv, o);
}

// A linear ramp of duration T rises 10-90 % in 0.8 T; the observer's lag (ln 9 / K for a step)
// comes off in quadrature. Without the plateau rule (the peak is the window's), exactly; with
// it (the defaults), the peak is taken where the observer's approach flattens, a little early.
TEST(Rise, RecoversARampThroughTheObserversLag) {
  for (const double rate : {1000.0, 100.0})
    for (const double ramp_s : {0.01, 0.03, 0.05, 0.1, 0.2}) {
      SCOPED_TRACE(rate);
      SCOPED_TRACE(ramp_s);
      RiseOptions o;
      o.window_s = 0.4;
      o.plateau_rise = 0.0;  // never a plateau
      o.observer_gain = 0.0;
      // The torque itself: exact up to the interpolation between samples.
      EXPECT_NEAR(riseOf(ramp(ramp_s, rate, 0.0), o), 0.8 * ramp_s, rate < 500 ? 4e-3 : 1e-3);
      // Through the observer at K = 40 (a step rises in 55 ms), its lag removed.
      o.observer_gain = 40.0;
      const double lagged = riseOf(ramp(ramp_s, rate, 40.0), o);
      EXPECT_NEAR(lagged, 0.8 * ramp_s, 0.8 * ramp_s < 0.03 ? 0.012 : 0.006);
      // Without the correction a fast ramp reads as slow as the lag.
      o.observer_gain = 0.0;
      EXPECT_GT(riseOf(ramp(ramp_s, rate, 40.0), o), 0.95 * stepRise(40.0, 1.0 / rate));
      // The defaults (the default monitor's K = 40): short of the truth by at most 25 ms, and on
      // the right side of 40 ms.
      const RiseOptions d;
      const double rise = riseOf(ramp(ramp_s, rate, 40.0), d);
      EXPECT_LE(rise, 0.8 * ramp_s + 0.006);
      EXPECT_GE(rise, 0.8 * ramp_s - 0.025);
      if (ramp_s != 0.05) EXPECT_STREQ(riseHardness(rise, d), ramp_s < 0.05 ? "hard" : "soft");
    }
}

// A step through the discrete observer: ln 9 / K in the continuous limit (55 ms at K = 40), and
// faster at 100 Hz, where each sample moves the estimate 40 % of the way.
TEST(Rise, StepRiseOfTheDiscreteObserver) {
  EXPECT_NEAR(stepRise(40.0, 0.0), std::log(9.0) / 40.0, 1e-12);
  EXPECT_NEAR(stepRise(40.0, 0.001), 0.05383, 1e-5);
  EXPECT_NEAR(stepRise(40.0, 0.01), 0.04301, 1e-5);
  EXPECT_EQ(stepRise(0.0, 0.01), 0.0);
  // Sampled: 1 − 0.6^k reaches 10 % and 90 % of a step where the interpolated crossings say.
  RiseOptions o;
  o.window_s = 1.0;
  o.observer_gain = 0.0;  // the raw rise
  const RampStream s = ramp(1e-6, 100.0, 40.0);
  EXPECT_NEAR(riseOf(s, o), stepRise(40.0, 0.01), 4e-3);
}

TEST(Rise, UnknownWithoutAQuietSampleBeforeThePeakAndCappedByTheWindow) {
  const RampStream s = ramp(0.2, 1000.0, 0.0);
  RiseOptions o;
  o.window_s = 0.4;
  o.observer_gain = 0.0;  // the torque itself
  const JointVector inv = JointVector::Constant(7, 1.0);
  auto time_at = [&](long k) { return s.t[static_cast<size_t>(k)]; };
  auto tau_at = [&](long k) -> const JointVector& { return s.tau[static_cast<size_t>(k)]; };
  const long n = static_cast<long>(s.t.size());
  // Reading back only from the middle of the ramp: no sample below 10 % of the peak.
  EXPECT_TRUE(std::isnan(torqueRise(600, 620, n, time_at, tau_at, JointVector::Zero(7), inv, o)));
  // A first sample outside [begin, end), or no torque at all: unknown.
  EXPECT_TRUE(std::isnan(torqueRise(0, n, n, time_at, tau_at, JointVector::Zero(7), inv, o)));
  EXPECT_TRUE(std::isnan(torqueRise(0, 10, 400, time_at, tau_at, JointVector::Zero(7), inv, o)));
  // The peak is sought within window_s of the first sample: 0.1 s into a 0.2 s ramp (starting
  // at 10 % of it) the rise is that of the ramp's first 0.12 s, 10-90 % of it.
  o.window_s = 0.1;
  EXPECT_NEAR(torqueRise(0, 520, n, time_at, tau_at, JointVector::Zero(7), inv, o), 0.8 * 0.12,
              2e-3);
}

// Physics: the simulator's force pushes are labelled hard when their force rises 10-90 % in
// under 40 ms; from the momentum observer's τ_ext at 100 Hz (sensor noise, model error, the arm
// reacting under its impedance control) the rise tells them apart. (Held-out figures over 20
// minutes: docs/design/learning.md.)
TEST(Rise, TellsHardFromSoftForcePushesByTheirForcesRise) {
  const RobotModel model = RobotModel::load("iiwa14");
  SimulationOptions so;
  so.scenario = "force_push";
  so.duration_s = 300.0;  // about 55 events
  so.output_rate_hz = 100.0;
  so.seed = 31;
  const Recording rec = simulate(model, "iiwa14", so);
  OfflineOptions oo;
  oo.keep_tau_ext = true;
  const OfflineResult det = runOffline(model, rec, oo);
  EventTorqueOptions torque{0.02, TorqueBaseline{}, false, RiseOptions{}};
  torque.rise.observer_gain = observerLagGain(oo.monitor);
  const JointVector th = withModelDefaults(model, oo.monitor.detector).thresholds;
  const LocalizationRun run =
      localizeEvents(model, rec, det, th, LocalizationMethod::kSurface, {}, torque);
  const auto& c = run.rise_confusion;
  const int hard = c[0][0] + c[0][1], soft = c[1][0] + c[1][1];
  ASSERT_GE(hard, 5);
  ASSERT_GE(soft, 5);
  EXPECT_GE(run.rise_hardness_balanced, 0.85)
      << "hard as hard " << c[0][0] << "/" << hard << ", soft as soft " << c[1][1] << "/" << soft;
  // Without the observer's lag removed, hard pushes read as soft.
  torque.rise.observer_gain = 0.0;
  const LocalizationRun lagged =
      localizeEvents(model, rec, det, th, LocalizationMethod::kSurface, {}, torque);
  EXPECT_LT(lagged.rise_confusion[0][0], c[0][0] / 2);
}

// An event's classes from the learned models and its rise, whichever comes first; a new event
// starts afresh; the rise never stands in for a learned hardness model.
TEST(EventClassTracker, MergesTheLearnedClassesAndTheRise) {
  EventClassTracker t;  // hard under 40 ms
  EXPECT_EQ(t.id(), 0);
  EXPECT_FALSE(t.rise(1, NAN));  // not measured yet
  EXPECT_EQ(t.classes().hardness, nullptr);
  EXPECT_TRUE(t.rise(1, 0.02));
  EXPECT_STREQ(t.classes().hardness, "hard");
  EXPECT_STREQ(t.classes().hardness_from, "rise");
  EXPECT_FALSE(t.rise(1, 0.3));  // an event's first measured rise is its rise
  EXPECT_STREQ(t.classes().hardness, "hard");
  t.learned(1, {nullptr, "static", "accidental"});  // a set without a hardness model
  EXPECT_STREQ(t.classes().hardness, "hard");
  EXPECT_STREQ(t.classes().motion, "static");
  t.learned(1, {"soft", "static", "accidental"});  // a learned hardness is kept
  EXPECT_STREQ(t.classes().hardness, "soft");
  EXPECT_STREQ(t.classes().hardness_from, "model");
  // The next event: learned first, then its rise fills the missing hardness.
  t.learned(2, {nullptr, "dynamic", "intended"});
  EXPECT_EQ(t.id(), 2);
  EXPECT_EQ(t.classes().hardness, nullptr);
  EXPECT_TRUE(t.rise(2, 0.1));
  EXPECT_STREQ(t.classes().hardness, "soft");
  EXPECT_STREQ(t.classes().intent, "intended");
  // A rise of a third event forgets the second's classes.
  EXPECT_TRUE(t.rise(3, 0.01));
  EXPECT_EQ(t.classes().intent, nullptr);
  EXPECT_STREQ(t.classes().hardness, "hard");

  EventClassTracker model_only(RiseOptions{}, false);
  EXPECT_FALSE(model_only.rise(1, 0.02));
  EXPECT_EQ(model_only.classes().hardness, nullptr);
  RiseOptions slow;
  slow.hard_below_s = 0.2;
  EventClassTracker lenient(slow);
  EXPECT_TRUE(lenient.rise(1, 0.1));
  EXPECT_STREQ(lenient.classes().hardness, "hard");  // the threshold is the options'
}

}  // namespace
}  // namespace proprio
