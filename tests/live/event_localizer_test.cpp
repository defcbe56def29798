// EventLocalizer over a CollisionMonitor stream of synthetic pushes with known links.
#include "proprio/event_localizer.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace proprio
