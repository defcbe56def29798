// The whole streaming chain in one object: sample checks and τ_ext (CollisionMonitor), each
// event's contact point and force (EventLocalizer), its learned classes (LearnedModels), its
// hardness from the rise where no learned model gives one (EventClassTracker), and the reaction
// (Reaction), which tells the monitor while it moves the arm. Constructed once from a model and
// one options struct; update() per sample. Every front end that streams (the ROS node, the
// simulator's closed loop, Python's per-sample API) holds one, so each wires the chain the same
// way. update() does not throw or do I/O and, with the surface localizer and the default SVM
// detector, allocates nothing (a test counts every malloc); the one sample per event at which a
// learned model set decides the classes runs OpenCV's forests, which allocate.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "proprio/core/monitor.h"
#include "proprio/core/reaction.h"
#include "proprio/core/rise.h"
#include "proprio/learned/learned.h"
#include "proprio/localization/event_localizer.h"

namespace proprio {

/// Where the pipeline localizes events.
enum class PipelineLocalization : std::uint8_t {
  kOff,          ///< never: no point, force or rise (no hardness from the rise either)
  kOn,           ///< every event (EventLocalizer)
  kForHardness,  ///< only where no learned hardness model is loaded: for the rise's hardness
};

struct PipelineOptions {
  /// Estimator, detector, calibration and sample checks.
  MonitorOptions monitor;
  PipelineLocalization localization = PipelineLocalization::kOn;
  /// The event localizer's options. Its rise.observer_gain is set from the monitor's options
  /// (observerLagGain): the lag the monitor's τ_ext carries.
  EventLocalizerOptions localizer;
  /// A model set's directory (proprio train --out, or LearnedModels::defaultDirectory); empty:
  /// no learned models.
  std::string learned_models;
  LearnedOptions learned;
  /// A model set trained on another estimator than the monitor's: refused (proprio::Error) when
  /// true; left out and said in notes() when false.
  bool learned_must_match = true;
  /// Run a reaction (Reaction) with these options: its command in PipelineOutput::reaction.
  bool react = false;
  ReactionOptions reaction;
};

/// One event as the pipeline reports it at a sample where something about it changed: what every
/// front end publishes (a JSON Lines event, a ROS event message). A plain value (no heap): it
/// can be copied out of the control loop through an SpscQueue (spsc_queue.h).
struct CollisionEvent {
  /// kStarted, kEnded, or kNone for an update while it lasts (a new estimate, new classes).
  Transition phase = Transition::kNone;
  Event event;  ///< times, threshold link, peak torque (as of this sample)
  /// The localizer's estimate is valid: link, point, force, link probabilities, spread.
  bool located = false;
  ContactEstimate estimate;
  /// Its classes so far (null members: not decided). The strings are static.
  EventClasses classes;
  double t = 0.0;  ///< the sample's time, s
};

/// What one sample gave. Pointers stay valid until the next update() or reset().
struct PipelineOutput {
  /// Status, τ_ext, detection state and event (the monitor's output).
  const MonitorOutput* monitor = nullptr;
  /// The localizer made a new estimate on this sample (at an event's start, every period while
  /// it lasts, at its end).
  bool estimated = false;
  /// The localizer's last estimate; null without localization.
  const ContactEstimate* estimate = nullptr;
  /// The learned models' output for this sample; null without a model set.
  const LearnedOutput* learned = nullptr;
  /// The current event's classes changed on this sample (learned, or its rise's hardness).
  bool classified = false;
  /// The event the classes are of (0: none yet) and its classes.
  int classes_event = 0;
  const EventClasses* classes = nullptr;
  /// The reaction's command; null without a reaction.
  const ReactionCommand* reaction = nullptr;
  /// The reaction's command moves the arm off its plan (mode != kNominal).
  bool reacting = false;
  /// What an adapter publishes an event message for: the sample was accepted, an event is over
  /// it, and it started or ended here, was estimated anew or classified.
  bool event_changed = false;
  /// With event_changed, the event as it stands now; else null.
  const CollisionEvent* collision = nullptr;
};

/// The streaming pipeline: monitor → event localizer → learned classes → rise hardness →
/// reaction → monitor.setReacting.
class CollisionPipeline {
 public:
  /// Allocates everything it will need and loads the learned models.
  /// @param model the robot (held as a shared handle: a temporary is safe)
  /// @param options the options of every stage
  /// @throws proprio::Error when a stage refuses its options, the model set cannot be loaded
  ///   or (with learned_must_match) was trained on another estimator
  CollisionPipeline(const RobotModel& model, const PipelineOptions& options = {});
  ~CollisionPipeline();
  CollisionPipeline(const CollisionPipeline&) = delete;
  CollisionPipeline& operator=(const CollisionPipeline&) = delete;

  /// One control cycle. Does not throw or do I/O; a rejected sample leaves every stage's state
  /// as it was.
  /// @param sample the sample of this cycle
  /// @param nominal_q the normal joint reference of this cycle, for the reaction's recovery
  ///   (null: the reaction keeps its own)
  /// @return what the stages gave; valid until the next call
  const PipelineOutput& update(const Sample& sample, const JointVector* nominal_q = nullptr);
  /// Forgets every stage's history (the localizer keeps its measured noise); the next sample
  /// starts afresh.
  void reset();
  /// A new load on the last link from the next sample on (CollisionMonitor::setPayload): the
  /// monitor corrects for it and every stage starts afresh (reset()). Does not throw or do I/O;
  /// allocation-free when PipelineOptions::monitor has a calibration or a payload set.
  /// @param payload the load now on the last link (mass 0: none)
  /// @return false, changing nothing, for a payload that is not finite or of negative mass
  bool setPayload(const Payload& payload);

  /// @return the robot
  const RobotModel& model() const;
  /// @return the options as given, with the localizer's observer gain filled in
  const PipelineOptions& options() const { return options_; }
  /// @return the monitor (its options hold the thresholds filled in from the model)
  const CollisionMonitor& monitor() const { return *monitor_; }
  /// @return the event localizer, or null without localization
  const EventLocalizer* localizer() const { return localizer_.get(); }
  /// @return the learned models, or null without a model set
  const LearnedModels* learned() const { return learned_.get(); }
  /// @return the reaction, or null without one
  const Reaction* reaction() const { return reaction_.get(); }
  /// @return the method tag of its events: "threshold", "threshold+surface", "threshold+paper"
  const std::string& method() const { return method_; }
  /// @return what the constructor decided that a user should hear (a model set left out)
  const std::vector<std::string>& notes() const { return notes_; }
  /// The event as a JSON Lines object of ../shared/DATASET.md (eventToJson with this
  /// pipeline's method, estimator and continuous_after). Allocates: for the consumer of the
  /// events, not the control loop.
  /// @param c an event this pipeline reported
  /// @return one line of JSON, no newline
  std::string toJson(const CollisionEvent& c) const;

 private:
  void classified(PipelineOutput& out);
  PipelineOptions options_;
  std::unique_ptr<CollisionMonitor> monitor_;
  std::unique_ptr<EventLocalizer> localizer_;
  std::unique_ptr<LearnedModels> learned_;
  std::unique_ptr<Reaction> reaction_;
  EventClassTracker classes_;
  std::string method_;
  std::vector<std::string> notes_;
  PipelineOutput out_;
  CollisionEvent collision_;
};

}  // namespace proprio
