#include "proprio/train/evaluation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "proprio/core/monitor.h"
#include "proprio/sim/synthetic.h"

namespace proprio {
namespace {

// 10 s at 100 Hz with true contacts on [2, 3) s (link 4) and [6, 6.5) s (link 2).
Recording twoContacts() {
  Recording r;
  r.meta.labelled = true;
  r.meta.joints = 7;
  for (int i = 0; i < 1000; ++i) {
    Sample s = Sample::zeros(7);
    s.t = i * 0.01;
    TruthSample t;
    if (s.t >= 2.0 - 1e-9 && s.t < 3.0 - 1e-9) {
      t.contact = true;
      t.link = 4;
      t.event = 1;
    }
    if (s.t >= 6.0 - 1e-9 && s.t < 6.5 - 1e-9) {
      t.contact = true;
      t.link = 2;
      t.event = 2;
    }
    r.samples.push_back(s);
    r.truth.push_back(t);
    r.traj.push_back(1);
  }
  return r;
}

Event ev(double t0, double t_det, double t1, int link) {
  Event e;
  e.t_start = t0;
  e.t_detect = t_det;
  e.t_end = t1;
  e.link = link;
  e.peak_tau_ext.setZero(7);
  return e;
}

TEST(EvaluateDetection, CountsFoundMissedFalseAlarmsAndDelay) {
  const Recording r = twoContacts();
  // One right detection 30 ms late, one false alarm far from any contact.
  const std::vector<Event> events = {ev(2.02, 2.03, 3.05, 4), ev(8.0, 8.01, 8.2, 1)};
  std::vector<char> pred(r.samples.size(), 0);
  for (size_t i = 0; i < pred.size(); ++i) {
    const double t = r.samples[i].t;
    const double e = 1e-9;
    pred[i] = (t >= 2.03 - e && t < 3.05 - e) || (t >= 8.01 - e && t < 8.2 - e);
  }
  const DetectionMetrics m = evaluateDetection(r, events, pred);
  EXPECT_EQ(m.truth_events, 2);
  EXPECT_EQ(m.detected_truth_events, 1);
  EXPECT_EQ(m.missed_events, 1);
  EXPECT_EQ(m.false_alarms, 1);
  EXPECT_DOUBLE_EQ(m.event_recall, 0.5);
  EXPECT_NEAR(m.false_alarms_per_hour, 1.0 / (9.99 / 3600.0), 1e-6);
  EXPECT_NEAR(m.delay_ms_median, 30.0, 1e-6);
  EXPECT_DOUBLE_EQ(m.link_accuracy, 1.0);
  // Wrong frames: 2.00-2.03 (3), 3.00-3.05 (5), the false alarm 8.01-8.2 (19), the missed 6.0-6.5
  // (50).
  EXPECT_NEAR(m.frame_accuracy, 1.0 - 77.0 / 1000.0, 1e-9);
}

TEST(EvaluateDetection, AStuckAlarmFindsAtMostOneContact) {
  const Recording r = twoContacts();
  // One event from 0.5 s to the end: it covers both contacts but started before either.
  const std::vector<Event> stuck = {ev(0.5, 0.51, 9.9, 4)};
  const DetectionMetrics m = evaluateDetection(r, stuck, std::vector<char>(r.samples.size(), 1));
  EXPECT_EQ(m.detected_truth_events, 0);
  // Starting at the first contact, it finds that one, not the second as well.
  const std::vector<Event> long_one = {ev(2.0, 2.01, 9.9, 4)};
  EXPECT_EQ(
      evaluateDetection(r, long_one, std::vector<char>(r.samples.size(), 1)).detected_truth_events,
      1);
}

TEST(EvaluateDetection, UnlabelledRecordingHasNoRecall) {
  Recording r = twoContacts();
  r.meta.labelled = false;
  const DetectionMetrics m = evaluateDetection(r, {}, std::vector<char>(r.samples.size(), 0));
  EXPECT_EQ(m.truth_events, 0);
}

}  // namespace
}  // namespace proprio

namespace proprio {
namespace {

// The true torque ratio from the labels (point, force, link through the model's Jacobian)
// bounds the noise-free robot estimate of the synthetic sequence, a low-pass of the same J^T F.
TEST(TruthTorqueRatio, MatchesTheTorqueTheLabelsImply) {
  const RobotModel model = RobotModel::load("iiwa14");
  SyntheticOptions so;
  so.duration_s = 30.0;
  so.torque_noise = 0.0;
  const Recording rec = makeSyntheticRecording(model, "iiwa14", so);
  const JointVector th = model.defaults().thresholds;
  const auto ratio = truthTorqueRatio(model, rec, th);
  std::map<int, double> robot, robot_cross;
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const int e = rec.truth[i].event;
    if (e <= 0) continue;
    const double r = rec.samples[i].tau_ext_robot.cwiseAbs().cwiseQuotient(th).maxCoeff();
    robot[e] = std::max(robot[e], r);
    if (r >= 1.0 && !robot_cross.count(e)) robot_cross[e] = rec.samples[i].t;
  }
  ASSERT_GT(ratio.size(), 3u);
  ASSERT_EQ(ratio.size(), robot.size());
  int crossing = 0;
  for (const auto& [e, r] : ratio) {
    EXPECT_LE(robot[e], r.peak_ratio * (1.0 + 1e-9)) << "event " << e;
    // every push lasts ≥ 0.2 s, the filter settles
    EXPECT_GE(robot[e], 0.9 * r.peak_ratio) << "event " << e;
    // A first-order low-pass never exceeds the largest input so far: its torque crosses a
    // threshold no sooner than the true one (the bound), and within the filter's lag of it.
    EXPECT_EQ(r.peak_ratio >= 1.0, !std::isnan(r.t_cross)) << "event " << e;
    if (robot_cross.count(e)) {
      ++crossing;
      EXPECT_GE(robot_cross[e], r.t_cross - 1e-9) << "event " << e;
      EXPECT_LE(robot_cross[e], r.t_cross + 0.25) << "event " << e;
    }
  }
  EXPECT_GT(crossing, 0);
}

}  // namespace
}  // namespace proprio

namespace proprio {
namespace {

// The noise per joint of τ_ext on the quiet samples: the samples within the margin of an event
// do not count, NaNs do not count, and too few quiet samples give no answer.
TEST(QuietTorqueRms, MeasuresTheNoiseAwayFromEvents) {
  const Recording rec = twoContacts();
  OfflineResult det;
  det.events = {ev(2.0, 2.05, 3.0, 4), ev(6.0, 6.05, 6.5, 2)};
  for (const Sample& s : rec.samples) {
    JointVector tau(7);
    for (int j = 0; j < 7; ++j)
      tau[j] = (j + 1) * 0.1 * (static_cast<int>(s.t * 100.0 + 0.5) % 2 ? 1 : -1);
    const bool near_event = (s.t > 1.7 && s.t < 3.3) || (s.t > 5.7 && s.t < 6.8);
    if (near_event) tau.setConstant(50.0);  // contact torques: must not count
    det.tau_ext.push_back(tau);
  }
  det.tau_ext[10][0] = std::numeric_limits<double>::quiet_NaN();
  const JointVector rms = quietTorqueRms(rec, det, 0.3);
  ASSERT_EQ(rms.size(), 7);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(rms[j], (j + 1) * 0.1, 1e-9) << "joint " << j + 1;
  // A margin that leaves fewer quiet samples than asked for: no answer.
  EXPECT_EQ(quietTorqueRms(rec, det, 0.3, 100000).size(), 0);
  // An ongoing event hides everything after its start (and its margin).
  det.events.back().t_end = Event::kOpen;
  EXPECT_EQ(quietTorqueRms(rec, det, 0.3, 1).size(), 7);
  EXPECT_EQ(quietTorqueRms(rec, det, 6.0, 1).size(), 0);
}

// Less its baseline, the noise is that of what changes: a constant offset of τ_ext (the model's
// error at a still pose) is not noise; the baseline's window must itself be quiet.
TEST(QuietTorqueRms, LessItsBaselineAnOffsetIsNotNoise) {
  const Recording rec = twoContacts();
  OfflineResult det;
  det.events = {ev(2.0, 2.05, 3.0, 4), ev(6.0, 6.05, 6.5, 2)};
  for (const Sample& s : rec.samples) {
    JointVector tau = JointVector::Constant(7, 0.3);  // the offset
    tau[0] += 0.05 * (static_cast<int>(s.t * 100.0 + 0.5) % 2 ? 1 : -1);
    const bool near_event = (s.t > 1.7 && s.t < 3.3) || (s.t > 5.7 && s.t < 6.8);
    if (near_event) tau.setConstant(50.0);
    det.tau_ext.push_back(tau);
  }
  const JointVector plain = quietTorqueRms(rec, det, 0.3, 10);
  const JointVector less = quietTorqueRms(rec, det, 0.3, 10, TorqueBaseline{0.2, 0.1});
  ASSERT_EQ(less.size(), 7);
  EXPECT_NEAR(plain[1], 0.3, 1e-9);
  EXPECT_NEAR(less[1], 0.0, 1e-9);    // the offset is gone
  EXPECT_NEAR(less[0], 0.05, 0.005);  // the alternating part stays
  EXPECT_NEAR(baselineBefore(rec, det.tau_ext, 5.0, -1e9, TorqueBaseline{0.2, 0.1})[3], 0.3, 1e-12);
  // A window reaching into an event's samples is cut at `not_before`.
  EXPECT_NEAR(baselineBefore(rec, det.tau_ext, 3.5, 3.3, TorqueBaseline{1.0, 0.1})[3], 0.3, 1e-12);
  EXPECT_EQ(baselineBefore(rec, det.tau_ext, 3.5, 3.3, TorqueBaseline{0.0, 0.1})[3], 0.0);
  // An event that starts right after the previous one ended (no sample between the end + gap
  // and the start − gap): the fallback (the previous event's baseline), else zero.
  const JointVector previous = JointVector::Constant(7, 0.7);
  EXPECT_EQ(baselineBefore(rec, det.tau_ext, 3.15, 3.1, TorqueBaseline{0.2, 0.1}, &previous)[3],
            0.7);
  EXPECT_EQ(baselineBefore(rec, det.tau_ext, 3.15, 3.1, TorqueBaseline{0.2, 0.1})[3], 0.0);
  EXPECT_NEAR(baselineBefore(rec, det.tau_ext, 5.0, -1e9, TorqueBaseline{0.2, 0.1}, &previous)[3],
              0.3, 1e-12);
}

// An offset on the wrist joints, as the real Panda's estimate carries at a pose, pins contacts
// to the distal links; the baseline removes it and the link choice returns to what it is
// without the offset.
TEST(LocalizeEvents, TheBaselineRemovesAnOffsetOfTheEstimate) {
  const RobotModel model = RobotModel::load("iiwa14");
  SyntheticOptions so;
  so.duration_s = 60.0;
  so.links = {3, 4, 5};
  so.seed = 21;
  so.torque_noise = 0.02;
  so.amplitude = 0.0;  // a still pose: the offset is constant
  const Recording rec = makeSyntheticRecording(model, "iiwa14", so);
  OfflineOptions oo;
  oo.keep_tau_ext = true;
  OfflineResult det = runOffline(model, rec, oo);
  const JointVector th = CollisionMonitor(model).options().detector.thresholds;
  LocalizerOptions lo;
  lo.noise.joint_nm = JointVector::Constant(7, 0.05);
  const EventTorqueOptions none{0.02, TorqueBaseline{0.0, 0.1}, false};
  const EventTorqueOptions with{0.02, TorqueBaseline{}, false};
  const LocalizationRun clean =
      localizeEvents(model, rec, det, th, LocalizationMethod::kSurface, lo, none);
  for (JointVector& t : det.tau_ext) {
    t[5] += 0.3;
    t[6] -= 0.4;
  }
  const LocalizationRun offset =
      localizeEvents(model, rec, det, th, LocalizationMethod::kSurface, lo, none);
  const LocalizationRun removed =
      localizeEvents(model, rec, det, th, LocalizationMethod::kSurface, lo, with);
  ASSERT_GE(clean.evaluated, 8);
  if (std::getenv("PROPRIO_TEST_DEBUG"))
    std::printf("clean %d offset %d removed %d of %d\n", clean.link_right, offset.link_right,
                removed.link_right, clean.evaluated);
  EXPECT_LE(offset.link_right, clean.evaluated / 4);  // the offset puts them on link 7
  EXPECT_GE(removed.link_right, clean.link_right - 1);
  // Every estimate says when its point holds: its event's torque peak.
  for (size_t i = 0; i < removed.estimates.size(); ++i)
    EXPECT_EQ(removed.estimates[i].t, rec.samples[removed.sample[i]].t);
  // Per true link, the point errors of the events given that link are theirs alone: as many as
  // the confusion's diagonal, each one of the link's errors.
  for (const LocalizationRun* run : {&clean, &offset}) {
    ASSERT_EQ(run->point_err2_by_link_right.size(), run->confusion.size());
    int right = 0;
    for (size_t k = 1; k < run->confusion.size(); ++k) {
      const auto& mine = run->point_err2_by_link_right[k];
      EXPECT_EQ(static_cast<int>(mine.size()), run->confusion[k][k]) << k;
      right += static_cast<int>(mine.size());
      for (double e : mine)
        EXPECT_NE(
            std::find(run->point_err2_by_link[k].begin(), run->point_err2_by_link[k].end(), e),
            run->point_err2_by_link[k].end());
    }
    EXPECT_EQ(right, run->link_right);
  }
}

// Runs over several recordings combine exactly: counts add up, the RMSEs and medians are over
// all the events, the per-joint RMS over all the contacts, the timing over all estimates.
TEST(CombineRuns, FiguresAreThoseOverAllEvents) {
  LocalizationRun a, b;
  a.events = 3;
  a.evaluated = 2;
  a.link_right = 1;
  a.point_evaluated = 2;
  a.point_err2 = {0.01, 0.04};  // 10 and 20 cm
  a.angle_deg = {1.0, 3.0};
  a.us = {10.0, 30.0};
  a.tau_err2_sum = JointVector::Constant(2, 2.0);
  a.tau_true2_sum = JointVector::Constant(2, 8.0);
  a.tau_count = 2;
  b.events = 1;
  b.evaluated = 1;
  b.link_right = 1;
  b.point_evaluated = 1;
  b.point_err2 = {0.09};  // 30 cm
  b.angle_deg = {2.0};
  b.us = {20.0};
  b.tau_err2_sum = JointVector::Constant(2, 1.0);
  b.tau_true2_sum = JointVector::Constant(2, 4.0);
  b.tau_count = 1;
  computeFigures(a);
  EXPECT_NEAR(a.rmse_point_cm, 100.0 * std::sqrt(0.025), 1e-9);
  a.point_err2_by_link_right = {{}, {0.01}};
  b.point_err2_by_link_right = {{}, {0.09}, {0.04}};
  const LocalizationRun all = combineRuns({a, b});
  ASSERT_EQ(all.rmse_point_cm_by_link_right.size(), 3u);
  EXPECT_NEAR(all.rmse_point_cm_by_link_right[1], 100.0 * std::sqrt(0.05), 1e-9);
  EXPECT_NEAR(all.rmse_point_cm_by_link_right[2], 20.0, 1e-9);
  EXPECT_EQ(all.events, 4);
  EXPECT_EQ(all.evaluated, 3);
  EXPECT_NEAR(all.link_accuracy, 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(all.rmse_point_cm, 100.0 * std::sqrt((0.01 + 0.04 + 0.09) / 3.0), 1e-9);
  EXPECT_NEAR(all.force_angle_deg_median, 2.0, 1e-12);
  EXPECT_NEAR(all.us_median, 20.0, 1e-12);
  EXPECT_NEAR(all.us_max, 30.0, 1e-12);
  EXPECT_EQ(all.estimates_made, 3);
  ASSERT_EQ(all.tau_error_rms.size(), 2);
  EXPECT_NEAR(all.tau_error_rms[0], 1.0, 1e-12);  // sqrt(3 / 3)
  EXPECT_NEAR(all.tau_true_rms[1], 2.0, 1e-12);   // sqrt(12 / 3)
  // One run combined alone is itself.
  const LocalizationRun same = combineRuns({a});
  EXPECT_EQ(same.rmse_point_cm, a.rmse_point_cm);
  EXPECT_EQ(same.link_accuracy, a.link_accuracy);
}

// Choosing a setting by the link: the most right, then the lower log loss, then the earlier.
TEST(LocalizationRuns, TheBestByLinkCountsRightLinksThenLogLossThenOrder) {
  auto run = [](int right, double log_loss) {
    LocalizationRun r;
    r.evaluated = 10;
    r.link_right = right;
    r.log_loss_sum = log_loss;
    return r;
  };
  EXPECT_EQ(bestByLink({}), 0u);
  EXPECT_EQ(bestByLink({run(6, 1.0), run(8, 9.0), run(7, 0.1)}), 1u);
  // A tie on the links goes to the lower log loss, wherever it stands.
  EXPECT_EQ(bestByLink({run(8, 5.0), run(8, 3.0), run(8, 4.0)}), 1u);
  // A full tie goes to the earlier.
  EXPECT_EQ(bestByLink({run(8, 3.0), run(8, 3.0)}), 0u);
  EXPECT_EQ(bestByLink({run(5, 3.0), run(8, 3.0), run(8, 3.0)}), 1u);
}

}  // namespace
}  // namespace proprio
