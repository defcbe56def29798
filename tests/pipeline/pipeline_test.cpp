// CollisionPipeline: the stages it chains give what they give alone, wired as the front ends
// need them (the rise's hardness, the reaction told of classes and telling the monitor), and
// the per-sample path allocates nothing.
#include "proprio/pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "proprio/core/error.h"
#include "proprio/sim/synthetic.h"
#include "support/alloc_counter.h"

namespace proprio {
namespace {

Recording pushes(const RobotModel& model, double duration_s, std::uint64_t seed) {
  SyntheticOptions so;
  so.duration_s = duration_s;
  so.push_interval_s = 3.0;
  so.links = {4, 6};
  so.seed = seed;
  return makeSyntheticRecording(model, "iiwa14", so);
}

// With localization and no reaction, the pipeline's events and estimates are those of a monitor
// and an event localizer wired by hand (the localizer's rise given the monitor's lag), and each
// event's hardness is its rise's once measured.
TEST(CollisionPipeline, GivesWhatTheMonitorAndTheEventLocalizerGiveAlone) {
  const RobotModel model = RobotModel::load("iiwa14");
  const Recording rec = pushes(model, 20.0, 3);
  CollisionPipeline pipeline(model);
  EXPECT_EQ(pipeline.method(), "threshold+surface");
  ASSERT_NE(pipeline.localizer(), nullptr);
  EXPECT_EQ(pipeline.learned(), nullptr);
  EXPECT_EQ(pipeline.reaction(), nullptr);
  CollisionMonitor monitor(model);
  EventLocalizerOptions eo;
  eo.rise.observer_gain = observerLagGain(monitor.options());
  EventLocalizer localizer(model, monitor.options().detector.thresholds, eo);
  int events = 0, estimates = 0, hardness = 0, changed = 0;
  for (const Sample& s : rec.samples) {
    const PipelineOutput& p = pipeline.update(s);
    const MonitorOutput& m = monitor.update(s);
    const bool estimated = localizer.update(s, m);
    ASSERT_EQ(p.monitor->status, m.status);
    ASSERT_EQ(p.monitor->detection.transition, m.detection.transition) << "t " << s.t;
    ASSERT_TRUE(p.monitor->tau_ext.isApprox(m.tau_ext));
    ASSERT_EQ(p.estimated, estimated) << "t " << s.t;
    EXPECT_EQ(p.reaction, nullptr);
    events += m.detection.transition == Transition::kStarted;
    changed += p.event_changed;
    ASSERT_EQ(p.collision != nullptr, p.event_changed);
    if (p.collision) {
      EXPECT_EQ(p.collision->phase, m.detection.transition);
      EXPECT_EQ(p.collision->event.id, m.event->id);
      EXPECT_EQ(p.collision->located, localizer.estimate().valid);
      EXPECT_EQ(p.collision->t, s.t);
      if (p.collision->located) EXPECT_EQ(p.collision->estimate.link, localizer.estimate().link);
      const std::string json = pipeline.toJson(*p.collision);
      EXPECT_NE(json.find("\"method\":\"threshold+surface\""), std::string::npos) << json;
    }
    if (!estimated) continue;
    ++estimates;
    ASSERT_NE(p.estimate, nullptr);
    EXPECT_EQ(p.estimate->link, localizer.estimate().link);
    EXPECT_TRUE(p.estimate->point.isApprox(localizer.estimate().point, 1e-12));
    if (m.event && p.classes_event == m.event->id && p.classes->hardness) {
      ++hardness;
      EXPECT_STREQ(p.classes->hardness_from, "rise");
      EXPECT_STREQ(p.classes->hardness, localizer.rise() < eo.rise.hard_below_s ? "hard" : "soft");
    }
  }
  EXPECT_GE(events, 3);
  EXPECT_GT(estimates, events);
  EXPECT_GT(hardness, 0);
  EXPECT_GE(changed, estimates);  // every estimate is news, and so is each start and end
}

// The reaction reacts to the escalated collisions and tells the monitor while its command is on;
// the shipped learned models classify each event and the reaction is told (a policy on them).
TEST(CollisionPipeline, ReactsAndClassifies) {
  const RobotModel model = RobotModel::load("iiwa14");
  const Recording rec = pushes(model, 15.0, 4);
  PipelineOptions o;
  o.react = true;
  o.reaction.strategy = ReactionStrategy::kReflex;
  o.learned_models = LearnedModels::defaultDirectory(model);
  ASSERT_FALSE(o.learned_models.empty());
  o.localization = PipelineLocalization::kForHardness;
  CollisionPipeline pipeline(model, o);
  ASSERT_NE(pipeline.learned(), nullptr);
  // The shipped set classifies hardness: the rise is not needed, so nothing is localized.
  ASSERT_TRUE(pipeline.learned()->classifiesHardness());
  EXPECT_EQ(pipeline.localizer(), nullptr);
  int reacting = 0, classified = 0, learned_hardness = 0;
  for (const Sample& s : rec.samples) {
    const PipelineOutput& p = pipeline.update(s);
    ASSERT_NE(p.reaction, nullptr);
    ASSERT_NE(p.learned, nullptr);
    EXPECT_EQ(p.reacting, p.reaction->mode != ReactionCommand::Mode::kNominal);
    reacting += p.reacting;
    if (!p.classified) continue;
    ++classified;
    EXPECT_EQ(p.classes_event, p.learned->classified_event);
    learned_hardness += p.classes->hardness != nullptr && p.classes->hardness_from != nullptr &&
                        std::string(p.classes->hardness_from) == "model";
  }
  EXPECT_GT(reacting, 0);
  EXPECT_GT(classified, 0);
  EXPECT_EQ(learned_hardness, classified);
  // Reset forgets the reaction.
  pipeline.reset();
  EXPECT_FALSE(pipeline.update(rec.samples.front()).reacting);
}

TEST(CollisionPipeline, RefusesOrLeavesOutAModelSetOfAnotherEstimator) {
  const RobotModel model = RobotModel::load("iiwa14");
  PipelineOptions o;
  o.monitor.estimator = EstimatorKind::kDirect;  // the shipped set is the momentum observer's
  o.learned_models = LearnedModels::defaultDirectory(model);
  try {
    CollisionPipeline p(model, o);
    FAIL() << "a set of another estimator was taken";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("momentum estimate, not direct"), std::string::npos)
        << e.what();
  }
  o.learned_must_match = false;
  CollisionPipeline p(model, o);
  EXPECT_EQ(p.learned(), nullptr);
  ASSERT_EQ(p.notes().size(), 1u);
  EXPECT_NE(p.notes()[0].find("not used"), std::string::npos);
  o.localization = PipelineLocalization::kOff;
  EXPECT_EQ(CollisionPipeline(model, o).method(), "threshold");
  // A stage's refusal reaches the caller.
  o.localization = PipelineLocalization::kOn;
  o.localizer.period_s = -1.0;
  EXPECT_THROW(CollisionPipeline(model, o), Error);
}

// The whole chain without learned models (whose class decision runs OpenCV's forests):
// monitor, surface localizer and reaction, with rejected samples and a reset, allocate nothing.
TEST(NoAllocation, InCollisionPipelineUpdate) {
  const RobotModel model = RobotModel::load("iiwa14");
  const Recording rec = pushes(model, 12.0, 5);
  PipelineOptions o;
  o.react = true;
  o.reaction.strategy = ReactionStrategy::kReflex;
  o.localizer.noise_min_s = 0.5;
  o.monitor.detector.adaptive.enabled = true;
  CollisionPipeline pipeline(model, o);
  ASSERT_TRUE(test::counterSeesAllocations());
  int estimates = 0, reacting = 0;
  size_t allocations = 0;
  {
    test::CountAllocations guard;
    for (const Sample& s : rec.samples) {
      const PipelineOutput& p = pipeline.update(s, &s.q);
      estimates += p.estimated;
      reacting += p.reacting;
    }
    Sample bad = rec.samples.back();
    bad.tau[0] = std::numeric_limits<double>::quiet_NaN();
    pipeline.update(bad);
    pipeline.reset();
    pipeline.update(rec.samples.front());
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_GT(estimates, 4);
  EXPECT_GT(reacting, 0);
}

}  // namespace
}  // namespace proprio
