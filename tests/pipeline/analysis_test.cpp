// analyzeRecording: the events of the offline run, each with the final estimate the stream made
// (the event localizer's at the event's end), restarted across time gaps as runOffline is; the
// localizer's noise the whole recording's quiet RMS, or measured causally, or the options' own.
#include "proprio/pipeline/analysis.h"

#include <gtest/gtest.h>

#include "proprio/core/offline.h"
#include "proprio/sim/synthetic.h"
#include "proprio/train/evaluation.h"

namespace proprio {
namespace {

Recording pushes(std::uint64_t seed) {
  SyntheticOptions so;
  so.duration_s = 20.0;
  so.push_interval_s = 3.0;
  so.links = {5, 6, 7};
  so.seed = seed;
  return makeSyntheticRecording(RobotModel::load("iiwa14"), "iiwa14", so);
}

TEST(AnalyzeRecording, TheOfflineEventsWithTheStreamsFinalEstimates) {
  const RobotModel model = RobotModel::load("iiwa14");
  const Recording rec = pushes(6);
  AnalysisOptions ao;
  ao.keep_tau_ext = true;
  ao.noise = AnalysisNoise::kCausal;
  const RecordingAnalysis a = analyzeRecording(model, rec, {}, ao);
  EXPECT_EQ(a.joint_noise_nm.size(), 0);
  const OfflineResult offline = runOffline(model, rec, {});
  ASSERT_GE(offline.events.size(), 3u);
  ASSERT_EQ(a.events.size(), offline.events.size());
  for (size_t i = 0; i < a.events.size(); ++i) {
    EXPECT_EQ(a.events[i].id, offline.events[i].id);
    EXPECT_EQ(a.events[i].t_start, offline.events[i].t_start);
    EXPECT_EQ(a.events[i].t_end, offline.events[i].t_end) << "event " << i;
  }
  ASSERT_EQ(a.estimates.size(), a.events.size());
  ASSERT_EQ(a.tau_ext.size(), rec.samples.size());
  // The final estimates, by hand: the event localizer's estimate at each event's end.
  CollisionMonitor monitor(model);
  EventLocalizerOptions eo;
  eo.rise.observer_gain = observerLagGain(monitor.options());
  EventLocalizer loc(model, monitor.options().detector.thresholds, eo);
  size_t k = 0, located = 0;
  for (const Sample& s : rec.samples) {
    const MonitorOutput& m = monitor.update(s);
    loc.update(s, m);
    if (m.detection.transition != Transition::kEnded) continue;
    ASSERT_LT(k, a.estimates.size());
    EXPECT_EQ(a.estimates[k].valid, loc.estimate().valid);
    if (loc.estimate().valid) {
      ++located;
      EXPECT_EQ(a.estimates[k].link, loc.estimate().link);
      EXPECT_TRUE(a.estimates[k].point.isApprox(loc.estimate().point, 1e-12));
      EXPECT_EQ(a.estimates[k].t, loc.peakTime());
      EXPECT_TRUE(a.classes[k].hardness != nullptr);  // the rise's, once measured
    }
    ++k;
  }
  EXPECT_EQ(k, a.events.size());
  EXPECT_GT(located, 2u);
  // Scored against the labels: the pushes on links 5-7 are found there.
  const LocalizationRun run = scoreEstimates(model, rec, static_cast<long>(a.events.size()),
                                             a.estimates, a.tau_ext, eo.rise);
  EXPECT_EQ(run.events, static_cast<long>(a.events.size()));
  EXPECT_GT(run.evaluated, 2);
  EXPECT_GE(run.link_accuracy, 0.6);
  EXPECT_EQ(run.tau_error_rms.size(), 7);
}

// By default the localizer holds the recording's quiet RMS (of the monitor's τ_ext less its
// baseline, 0.3 s from any event) from the first sample on: the estimates are those of an event
// localizer given that noise and measuring none. A noise in the options is held instead.
TEST(AnalyzeRecording, HoldsTheRecordingsQuietNoiseOrTheOptionsOwn) {
  const RobotModel model = RobotModel::load("iiwa14");
  const Recording rec = pushes(8);
  const RecordingAnalysis a = analyzeRecording(model, rec);
  OfflineOptions oo;
  oo.keep_tau_ext = true;
  const JointVector quiet =
      quietTorqueRms(rec, runOffline(model, rec, oo), 0.3, 200, EventLocalizerOptions{}.baseline);
  ASSERT_EQ(quiet.size(), 7);
  ASSERT_EQ(a.joint_noise_nm.size(), 7);
  EXPECT_TRUE(a.joint_noise_nm.isApprox(quiet, 1e-12));
  CollisionMonitor monitor(model);
  EventLocalizerOptions eo;
  eo.rise.observer_gain = observerLagGain(monitor.options());
  eo.localizer.noise.joint_nm = quiet;
  eo.measure_noise = false;
  EventLocalizer loc(model, monitor.options().detector.thresholds, eo);
  size_t k = 0;
  for (const Sample& s : rec.samples) {
    const MonitorOutput& m = monitor.update(s);
    loc.update(s, m);
    if (m.detection.transition != Transition::kEnded) continue;
    ASSERT_LT(k, a.estimates.size());
    ASSERT_EQ(a.estimates[k].valid, loc.estimate().valid);
    if (loc.estimate().valid)
      EXPECT_TRUE(a.estimates[k].point.isApprox(loc.estimate().point, 1e-12)) << "event " << k;
    ++k;
  }
  EXPECT_EQ(k, a.events.size());
  // Measured causally, nothing is held.
  AnalysisOptions causal;
  causal.noise = AnalysisNoise::kCausal;
  EXPECT_EQ(analyzeRecording(model, rec, {}, causal).joint_noise_nm.size(), 0);
  PipelineOptions given;
  given.localizer.localizer.noise.joint_nm = JointVector::Constant(7, 0.4);
  for (const AnalysisNoise n : {AnalysisNoise::kRecording, AnalysisNoise::kCausal}) {
    AnalysisOptions ao;
    ao.noise = n;
    const RecordingAnalysis g = analyzeRecording(model, rec, given, ao);
    EXPECT_TRUE(g.joint_noise_nm.isApprox(JointVector::Constant(7, 0.4)));
  }
}

TEST(AnalyzeRecording, RestartsAcrossATimeGap) {
  const RobotModel model = RobotModel::load("iiwa14");
  Recording rec = pushes(7);
  for (size_t i = rec.samples.size() / 2; i < rec.samples.size(); ++i) rec.samples[i].t += 5.0;
  const RecordingAnalysis a = analyzeRecording(model, rec);
  EXPECT_EQ(a.resets, 1);
  EXPECT_EQ(a.events.size(), runOffline(model, rec, {}).events.size());
}

}  // namespace
}  // namespace proprio
