// EventLocalizer over a CollisionMonitor stream of synthetic pushes with known links.
#include "proprio/event_localizer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "proprio/evaluation.h"
#include "proprio/offline.h"
#include "proprio/synthetic.h"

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

// The final estimate of each event is the offline one (`proprio localize`): the same torque
// peak and the same mean τ_ext within average_s of it, the noise left at the options' own.
TEST(EventLocalizer, FinalEstimateIsTheOfflineOneAtTheAveragedPeak) {
  const RobotModel model = RobotModel::load("iiwa14");
  SyntheticOptions so;
  so.duration_s = 30.0;
  so.links = {4, 5, 6, 7};
  so.seed = 9;
  so.torque_noise = 0.2;
  const Recording rec = makeSyntheticRecording(model, "iiwa14", so);
  CollisionMonitor monitor(model);
  const JointVector& th = monitor.options().detector.thresholds;
  OfflineOptions oo;
  oo.keep_tau_ext = true;
  const OfflineResult det = runOffline(model, rec, oo);
  ASSERT_GE(det.events.size(), 3u);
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
      std::vector<ContactEstimate> finals;
      for (const Sample& s : rec.samples) {
        const MonitorOutput& out = monitor.update(s);
        if (loc.update(s, out) && out.detection.transition == Transition::kEnded)
          finals.push_back(loc.estimate());
      }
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

}  // namespace
}  // namespace proprio
