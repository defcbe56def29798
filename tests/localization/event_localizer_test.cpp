// EventLocalizer over a CollisionMonitor stream of synthetic pushes with known links.
#include "proprio/localization/event_localizer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "proprio/core/offline.h"
#include "proprio/localization/several_contacts.h"
#include "proprio/sim/simulator.h"
#include "proprio/sim/synthetic.h"
#include "proprio/train/evaluation.h"
#include "support/alloc_counter.h"

namespace proprio {
namespace {

TEST(EventLocalizer, EstimatesAtStartWhileOngoingAndAtThePeak) {
  const RobotModel model = RobotModel::load("iiwa14");
  SyntheticOptions so;
  so.duration_s = 30.0;
  so.links = {6, 7};
  so.seed = 5;
  const Recording rec = makeSyntheticRecording(model, "iiwa14", so);
  CollisionMonitor monitor(model);
  for (const auto method : {LocalizationMethod::kSurface, LocalizationMethod::kPaper}) {
    EventLocalizerOptions eo;
    eo.method = method;
    eo.period_s = 0.1;
    EventLocalizer loc(model, monitor.options().detector.thresholds, eo);
    monitor.reset();
    int starts = 0, ends = 0, updates = 0, right = 0, judged = 0;
    for (size_t i = 0; i < rec.samples.size(); ++i) {
      const MonitorOutput& out = monitor.update(rec.samples[i]);
      if (!loc.update(rec.samples[i], out)) continue;
      const Transition tr = out.detection.transition;
      starts += tr == Transition::kStarted;
      ends += tr == Transition::kEnded;
      updates += tr == Transition::kNone;
      if (tr == Transition::kEnded && loc.estimate().valid) {
        // The truth at the event's peak is not at hand here; the links pushed are 6 and 7.
        ++judged;
        right += loc.estimate().link >= 6;
      }
    }
    SCOPED_TRACE(toString(method));
    EXPECT_GE(starts, 4);
    EXPECT_EQ(starts, ends);
    EXPECT_GT(updates, starts);  // pushes last 0.2-2.5 s, refreshed every 0.1 s
    ASSERT_GT(judged, 0);
    EXPECT_GE(static_cast<double>(right) / judged, 0.8) << right << "/" << judged;
  }
}

// The noise it measures on the quiet samples while streaming is the offline measure's
// (quietTorqueRms over the same monitor's τ_ext), up to the exponential window.
TEST(EventLocalizer, MeasuresTheJointNoiseOnQuietSamples) {
  const RobotModel model = RobotModel::load("iiwa14");
  SyntheticOptions so;
  so.duration_s = 30.0;
  so.push_interval_s = 4.0;
  so.seed = 7;
  so.torque_noise = 0.2;
  const Recording rec = makeSyntheticRecording(model, "iiwa14", so);
  CollisionMonitor monitor(model);
  EventLocalizerOptions eo;
  eo.noise_window_s = 1000.0;  // a plain mean, as offline
  EventLocalizer loc(model, monitor.options().detector.thresholds, eo);
  EXPECT_EQ(loc.jointNoise().size(), 0);
  for (const Sample& s : rec.samples) loc.update(s, monitor.update(s));
  OfflineOptions oo;
  oo.keep_tau_ext = true;
  const OfflineResult det = runOffline(model, rec, oo);
  ASSERT_GE(det.events.size(), 2u);
  const JointVector offline = quietTorqueRms(rec, det, 0.3, 200, eo.baseline);
  const JointVector online = loc.jointNoise();
  ASSERT_EQ(online.size(), 7);
  ASSERT_EQ(offline.size(), 7);
  for (int j = 0; j < 7; ++j) {
    EXPECT_NEAR(online[j], offline[j], 0.1 * offline[j]) << "joint " << j + 1;
    EXPECT_GT(online[j], 0.01);  // it sees the sensor noise (the observer filters it)
  }
  // Without measuring, nothing.
  eo.measure_noise = false;
  EventLocalizer off(model, monitor.options().detector.thresholds, eo);
  monitor.reset();
  for (const Sample& s : rec.samples) off.update(s, monitor.update(s));
  EXPECT_EQ(off.jointNoise().size(), 0);
}

// Every sample of rec through the monitor and the localizer: each event's final estimate.
std::vector<ContactEstimate> streamedFinals(CollisionMonitor& monitor, EventLocalizer& loc,
                                            const Recording& rec) {
  std::vector<ContactEstimate> finals;
  for (const Sample& s : rec.samples) {
    const MonitorOutput& out = monitor.update(s);
    if (loc.update(s, out) && out.detection.transition == Transition::kEnded)
      finals.push_back(loc.estimate());
  }
  return finals;
}

// The stream's final estimates and localizeEvents' over the same detection `det` (from
// runOffline with `oo`), the noise left at the options' own in both.
struct BothWays {
  std::vector<ContactEstimate> finals;
  LocalizationRun run;
};
BothWays bothWays(const RobotModel& model, const Recording& rec, const OfflineOptions& oo,
                  const OfflineResult& det) {
  CollisionMonitor monitor(model, oo.monitor);
  const JointVector& th = monitor.options().detector.thresholds;
  EventLocalizerOptions eo;
  eo.measure_noise = false;
  EventLocalizer loc(model, th, eo);
  BothWays b;
  b.finals = streamedFinals(monitor, loc, rec);
  b.run = localizeEvents(model, rec, det, th, LocalizationMethod::kSurface, {},
                         EventTorqueOptions{eo.average_s, eo.baseline, false, RiseOptions{}});
  return b;
}

// 30 s of synthetic pushes on links 4–7 of the iiwa 14 at 1 kHz with 0.2 N·m of torque noise,
// their offline detection (τ_ext kept) and a monitor for the stream.
struct FourLinkPushes {
  RobotModel model;
  Recording rec;
  OfflineResult det;
  CollisionMonitor monitor;
  FourLinkPushes()
      : model(RobotModel::load("iiwa14")),
        rec(pushes(model)),
        det(detect(model, rec)),
        monitor(model) {}
  static Recording pushes(const RobotModel& model) {
    SyntheticOptions so;
    so.duration_s = 30.0;
    so.links = {4, 5, 6, 7};
    so.seed = 9;
    so.torque_noise = 0.2;
    return makeSyntheticRecording(model, "iiwa14", so);
  }
  static OfflineResult detect(const RobotModel& model, const Recording& rec) {
    OfflineOptions oo;
    oo.keep_tau_ext = true;
    return runOffline(model, rec, oo);
  }
};

// The final estimate of each event is the offline one (`proprio localize`): the same torque
// peak and the same mean τ_ext within average_s of it, the noise left at the options' own.
TEST(EventLocalizer, FinalEstimateIsTheOfflineOneAtTheAveragedPeak) {
  FourLinkPushes f;
  auto& [model, rec, det, monitor] = f;
  ASSERT_GE(det.events.size(), 3u);
  const JointVector& th = monitor.options().detector.thresholds;
  int rises = 0;
  for (const double average_s : {0.0, 0.02})
    for (const TorqueBaseline baseline : {TorqueBaseline{0.0, 0.1}, TorqueBaseline{}}) {
      SCOPED_TRACE(average_s);
      SCOPED_TRACE(baseline.window_s);
      EventLocalizerOptions eo;
      eo.measure_noise = false;
      eo.average_s = average_s;
      eo.baseline = baseline;
      EventLocalizer loc(model, th, eo);
      monitor.reset();
      const std::vector<ContactEstimate> finals = streamedFinals(monitor, loc, rec);
      const LocalizationRun run =
          localizeEvents(model, rec, det, th, LocalizationMethod::kSurface, {},
                         EventTorqueOptions{average_s, baseline, false, RiseOptions{}});
      ASSERT_EQ(finals.size(), run.estimates.size());
      for (size_t i = 0; i < finals.size(); ++i) {
        ASSERT_EQ(finals[i].valid, run.estimates[i].valid) << "event " << i;
        EXPECT_EQ(finals[i].link, run.estimates[i].link) << "event " << i;
        EXPECT_LT((finals[i].point - run.estimates[i].point).norm(), 1e-9) << "event " << i;
        EXPECT_EQ(finals[i].t, run.estimates[i].t) << "event " << i;
        // The rise, from the ring as from the whole recording.
        ASSERT_EQ(std::isnan(finals[i].rise_s), std::isnan(run.estimates[i].rise_s)) << i;
        if (!std::isnan(finals[i].rise_s)) {
          EXPECT_NEAR(finals[i].rise_s, run.estimates[i].rise_s, 1e-12) << "event " << i;
          ++rises;
        }
      }
    }
  EXPECT_GT(rises, 8);  // most events have a rise
}

// A strike's torque peaks within the few samples between its first over threshold and its
// announcement (the monitor's evidence or minimum duration): the stream looks back over them, so
// its peak, and so its final estimate, is the offline one's there too.
TEST(EventLocalizer, APeakBeforeTheAnnouncementIsTheOfflineOne) {
  const RobotModel model = RobotModel::load("iiwa14");
  SimulationOptions so;
  so.scenario = "hard_dynamic";
  so.duration_s = 60.0;
  so.seed = 3;
  const Recording rec = simulate(model, "iiwa14", so);
  OfflineOptions oo;
  oo.monitor.detector.announce_evidence_s = 0.0;  // announced after the minimum duration, 10 ms
  oo.keep_tau_ext = true;
  const OfflineResult det = runOffline(model, rec, oo);
  const auto [finals, run] = bothWays(model, rec, oo, det);
  ASSERT_EQ(finals.size(), run.estimates.size());
  int before = 0;
  for (size_t i = 0; i < finals.size(); ++i) {
    EXPECT_EQ(finals[i].t, run.estimates[i].t) << "event " << i;
    EXPECT_LT((finals[i].point - run.estimates[i].point).norm(), 1e-9) << "event " << i;
    before += run.estimates[i].t < det.events[i].t_detect;
  }
  EXPECT_GE(before, 1) << "no event of the recording peaks before it is announced";
}

// A contact that starts right after another ended has no sample in its baseline window: it keeps
// the previous event's baseline (the pose's offset), in the stream as offline, not none.
TEST(EventLocalizer, AnEventRightAfterAnotherKeepsTheBaselineBeforeIt) {
  const RobotModel model = RobotModel::load("iiwa14");
  Recording rec;
  rec.meta.rate_hz = 1000.0;
  JointVector q = JointVector::Zero(7);
  q << 0.3, 0.6, -0.2, -1.2, 0.4, 0.9, 0.1;
  JointVector offset = JointVector::Zero(7);
  offset[1] = 1.5;  // under the 2.5 N·m threshold of joint 2
  offset[3] = -1.0;
  JointVector push = JointVector::Zero(7);
  push << 0.0, 8.0, 0.5, 4.0, 0.3, 0.0, 0.0;
  for (int k = 0; k < 3000; ++k) {
    Sample s = Sample::zeros(7);
    s.t = k * 0.001;
    s.q = q;
    s.has_tau_ext_robot = true;
    // Pushes over [1.0, 1.3) and [1.47, 1.77), each rising to its peak and back (one peak):
    // the second starts 0.17 s after the first ended.
    double level = 0.0;
    for (const double t0 : {1.0, 1.47})
      if (s.t >= t0 && s.t < t0 + 0.3) level = 1.0 - std::abs(s.t - t0 - 0.15) / 0.15;
    s.tau_ext_robot = offset + level * push;
    rec.samples.push_back(s);
    rec.traj.push_back(0);
  }
  OfflineOptions oo;
  oo.monitor.estimator = EstimatorKind::kRobot;
  oo.keep_tau_ext = true;
  const OfflineResult det = runOffline(model, rec, oo);
  ASSERT_EQ(det.events.size(), 2u);
  ASSERT_LT(det.events[1].t_start - det.events[0].t_end, 0.2);  // the window is empty
  const auto [finals, run] = bothWays(model, rec, oo, det);
  ASSERT_EQ(finals.size(), 2u);
  ASSERT_EQ(run.estimates.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    ASSERT_TRUE(finals[i].valid && run.estimates[i].valid) << "event " << i;
    EXPECT_LT((finals[i].point - run.estimates[i].point).norm(), 1e-9) << "event " << i;
    // Both pushes are the same torque less the same offset: the same contact.
    EXPECT_LT((finals[i].point - finals[0].point).norm(), 1e-9) << "event " << i;
    EXPECT_LT((finals[i].force - finals[0].force).norm(), 1e-6) << "event " << i;
  }
}

// With method track the stream gives the contact tracker each event's samples from its first
// over threshold to its end, less the baseline, as localizeEvents does (one contact): the final
// estimates are the offline tracker's. While an event lasts there is an estimate at every
// update, and the per-sample work allocates nothing.
TEST(EventLocalizer, TrackMethodIsTheOfflineTrackerOverTheSameSamples) {
  FourLinkPushes f;
  auto& [model, rec, det, monitor] = f;
  ASSERT_GE(det.events.size(), 3u);
  const JointVector& th = monitor.options().detector.thresholds;
  EventLocalizerOptions eo;
  eo.method = LocalizationMethod::kTrack;
  eo.measure_noise = false;
  eo.period_s = 0.1;
  EventLocalizer loc(model, th, eo);
  std::vector<ContactEstimate> finals;
  int ongoing = 0, tracked = 0;
  size_t allocations = 0;
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const MonitorOutput& out = monitor.update(rec.samples[i]);
    bool made = false;
    {
      const test::CountAllocations count;
      made = loc.update(rec.samples[i], out);
      allocations += count.count();
    }
    if (!made) continue;
    const Transition tr = out.detection.transition;
    if (tr == Transition::kEnded) finals.push_back(loc.estimate());
    if (tr == Transition::kNone) {
      ++ongoing;
      tracked += loc.estimate().valid;
    }
  }
  EXPECT_TRUE(test::counterSeesAllocations());
  EXPECT_EQ(allocations, 0u);
  SeveralContactsOptions one;
  one.max_contacts = 1;
  const LocalizationRun run = localizeEvents(
      model, rec, det, th, LocalizationMethod::kTrack, {},
      EventTorqueOptions{eo.average_s, eo.baseline, false, RiseOptions{}}, nullptr, &one);
  ASSERT_EQ(finals.size(), run.estimates.size());
  for (size_t i = 0; i < finals.size(); ++i) {
    ASSERT_TRUE(finals[i].valid) << "event " << i;
    EXPECT_EQ(finals[i].link, run.estimates[i].link) << "event " << i;
    EXPECT_LT((finals[i].point - run.estimates[i].point).norm(), 1e-9) << "event " << i;
    EXPECT_EQ(finals[i].t, run.estimates[i].t) << "event " << i;
  }
  EXPECT_GT(ongoing, 10);
  EXPECT_EQ(tracked, ongoing);
}

// localizeEvents also scores each event's causal estimate, 200 ms after its first sample, against
// the labels at that sample: one per estimated event (the surface method's from that sample's
// torque alone); the event method has none.
TEST(EventLocalizer, OfflineTrackerScoresItsCausalEstimate) {
  FourLinkPushes f;
  auto& [model, rec, det, monitor] = f;
  ASSERT_GE(det.events.size(), 3u);
  const JointVector& th = monitor.options().detector.thresholds;
  const LocalizationRun run = localizeEvents(model, rec, det, th, LocalizationMethod::kTrack);
  ASSERT_EQ(run.causal.size(), 1u);
  const LocalizationRun& c = run.causal.front();
  EXPECT_EQ(c.events, run.events);
  EXPECT_EQ(c.estimated, run.estimated);
  EXPECT_GT(c.evaluated, 0);
  EXPECT_TRUE(std::isfinite(c.link_accuracy));
  const LocalizationRun surface = localizeEvents(model, rec, det, th, LocalizationMethod::kSurface);
  ASSERT_EQ(surface.causal.size(), 1u);
  EXPECT_EQ(surface.causal.front().estimated, surface.estimated);
  EXPECT_GT(surface.causal.front().evaluated, 0);
  EXPECT_TRUE(localizeEvents(model, rec, det, th, LocalizationMethod::kEvent).causal.empty());
  // Over several recordings the causal runs combine as the final ones do.
  const LocalizationRun both = combineRuns({run, run});
  ASSERT_EQ(both.causal.size(), 1u);
  EXPECT_EQ(both.causal.front().evaluated, 2 * c.evaluated);
  EXPECT_DOUBLE_EQ(both.causal.front().link_accuracy, c.link_accuracy);
}

}  // namespace
}  // namespace proprio
