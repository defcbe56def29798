// The streaming pipeline: one chain of the stages for every front end.
#include "proprio/pipeline/pipeline.h"

#include "proprio/core/error.h"
#include "proprio/localization/events_json.h"

namespace proprio {

CollisionPipeline::CollisionPipeline(const RobotModel& model, const PipelineOptions& options)
    : options_(options) {
  monitor_ = std::make_unique<CollisionMonitor>(model, options_.monitor);
  if (!options_.learned_models.empty()) {
    learned_ = std::make_unique<LearnedModels>(model, options_.learned_models, options_.learned);
    const char* const running = toString(options_.monitor.estimator);
    if (learned_->estimator() != running) {
      const std::string why = "the learned models in " + options_.learned_models +
                              " were trained on the " + learned_->estimator() + " estimate, not " +
                              running;
      if (options_.learned_must_match) throw Error(why);
      notes_.push_back(why + ": not used");
      learned_.reset();
    }
  }
  const bool learned_hardness = learned_ && learned_->classifiesHardness();
  const bool localize =
      options_.localization == PipelineLocalization::kOn ||
      (options_.localization == PipelineLocalization::kForHardness && !learned_hardness);
  options_.localizer.rise.observer_gain = observerLagGain(monitor_->options());
  if (localize)
    localizer_ = std::make_unique<EventLocalizer>(model, monitor_->options().detector.thresholds,
                                                  options_.localizer);
  // Without a learned hardness model, an event's hardness is its rise's (it needs the localizer).
  classes_ = EventClassTracker(options_.localizer.rise, localizer_ && !learned_hardness);
  if (options_.react) reaction_ = std::make_unique<Reaction>(model, options_.reaction);
  method_ = localizer_ ? std::string("threshold+") + toString(options_.localizer.method)
                       : std::string("threshold");
}

CollisionPipeline::~CollisionPipeline() = default;

const RobotModel& CollisionPipeline::model() const { return monitor_->model(); }

void CollisionPipeline::classified(PipelineOutput& out) {
  out.classified = true;
  if (reaction_) reaction_->classify(classes_.id(), classes_.classes());
}

const PipelineOutput& CollisionPipeline::update(const Sample& sample,
                                                const JointVector* nominal_q) {
  PipelineOutput& out = out_;
  out = PipelineOutput{};
  const MonitorOutput& mo = monitor_->update(sample);
  out.monitor = &mo;
  // Every sample, quiet ones too: the localizer measures the noise, each event's baseline and
  // the start of its rise on them.
  if (localizer_) {
    out.estimated = localizer_->update(sample, mo);
    out.estimate = &localizer_->estimate();
  }
  if (learned_) {
    const LearnedOutput& lo = learned_->update(sample, mo);
    out.learned = &lo;
    if (lo.classified) {
      classes_.learned(lo.classified_event, {lo.hardness, lo.motion, lo.intent});
      classified(out);
    }
  }
  const bool accepted = mo.status == Status::kOk;
  // The rise's hardness once measured (never with a learned one, so that the event's class and
  // the reaction's do not change when the model's comes).
  if (accepted && mo.event && localizer_ && classes_.rise(mo.event->id, localizer_->rise()))
    classified(out);
  out.classes_event = classes_.id();
  out.classes = &classes_.classes();
  if (reaction_) {
    const ReactionCommand& c = reaction_->update(sample, mo, nominal_q);
    out.reaction = &c;
    out.reacting = c.mode != ReactionCommand::Mode::kNominal;
    monitor_->setReacting(out.reacting);
  }
  out.event_changed =
      accepted && mo.event &&
      (mo.detection.transition != Transition::kNone || out.estimated || out.classified);
  if (out.event_changed) {
    CollisionEvent& c = collision_;
    c.phase = mo.detection.transition;
    c.event = *mo.event;
    c.located = out.estimate && out.estimate->valid;
    if (c.located) c.estimate = *out.estimate;
    c.classes = classes_.id() == mo.event->id ? classes_.classes() : EventClasses{};
    c.t = sample.t;
    out.collision = &c;
  }
  return out;
}

bool CollisionPipeline::setPayload(const Payload& payload) {
  if (!monitor_->setPayload(payload)) return false;
  reset();
  return true;
}

std::string CollisionPipeline::toJson(const CollisionEvent& c) const {
  const MonitorOptions& o = monitor_->options();
  return eventToJson(c.event, model().dof(), method_, toString(o.estimator),
                     o.detector.continuous_after_s, c.t, c.located ? &c.estimate : nullptr,
                     &c.classes);
}

void CollisionPipeline::reset() {
  monitor_->reset();
  if (localizer_) localizer_->reset();
  if (learned_) learned_->reset();
  if (reaction_) reaction_->reset();
  out_ = PipelineOutput{};
}

}  // namespace proprio
