// The robot's reaction to a detected collision, one call per sample after
// CollisionMonitor::update: which joint command to send instead of the normal one, and when to
// go back to it. Strategies after De Luca et al. 2006 and Haddadin et al. 2008
// (docs/design/reaction.md):
//   stop        hold the position the arm had when the collision was detected;
//   reflex      retreat a little along the estimated external torque (the arm moves the way
//               the force on it pushes), then give way as the admittance while the contact
//               lasts, and hold;
//   compliance  gravity compensation only (plus a little damping): the arm floats away from
//               the contact, then holds once the contact is over (or after compliance_s);
//   admittance  the position reference follows τ_ext (q̇_ref = τ_ext / D_a): the arm gives way
//               as a damper would, then holds.
// Recovery: once the event has ended and hold_s has passed, the normal command returns. Given
// the normal position reference (the controller's q_cmd), the held reference moves as the normal
// one does and closes the gap to it at most recover_speed per joint, and hands over only on
// reaching it (never with a gap: a step in the reference would throw the arm); without
// one, the normal command is blended in over recover_s. Constructed once; update() allocates
// nothing, throws nothing.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "proprio/core/monitor.h"

namespace proprio {

enum class ReactionStrategy : std::uint8_t { kNone, kStop, kReflex, kCompliance, kAdmittance };
/// @param name "none", "stop", "reflex", "compliance" or "admittance"
/// @return that strategy
/// @throws proprio::Error naming `name` otherwise
ReactionStrategy parseReactionStrategy(std::string_view name);
/// @param s a strategy
/// @return its name, as parseReactionStrategy reads it
const char* toString(ReactionStrategy s);

/// One row of the reaction policy: the strategy for a collision whose learned classes match.
/// An empty field matches anything; a class not decided matches only an empty field.
struct ReactionRule {
  std::string hardness;  ///< "hard", "soft" or empty
  std::string motion;    ///< "static", "dynamic" or empty
  std::string intent;    ///< "accidental", "intended" or empty
  ReactionStrategy strategy = ReactionStrategy::kStop;
};
/// A policy rule: "intent=intended:none", "hardness=hard,motion=dynamic:reflex", "*:stop"
/// (matches anything).
/// @param text the rule, MATCH:STRATEGY
/// @return the rule
/// @throws proprio::Error naming the text otherwise
ReactionRule parseReactionRule(std::string_view text);
/// @return the default policy: an intended contact (a person guiding the arm) gets no reaction
///   (intent=intended:none)
std::vector<ReactionRule> defaultReactionPolicy();

struct ReactionOptions {
  /// The strategy before the collision's classes are known and when no rule matches.
  ReactionStrategy strategy = ReactionStrategy::kStop;
  /// Rules tried in order on the classes the learned models gave the event (Reaction::classify);
  /// the first match gives the strategy. kNone leaves the contact alone: a collision level
  /// reached later starts nothing, and a reaction already on recovers at once.
  std::vector<ReactionRule> policy = defaultReactionPolicy();
  /// Reflex: a retreat along the external torque at detection, Δq = reflex_rad · τ_ext /
  /// max_j |τ_ext,j| (the most loaded joint moves reflex_rad), reached over reflex_s; while the
  /// event lasts after it, the arm keeps giving way as with the admittance. (A torque reflex
  /// τ = K_R τ_ext feeds the observer's own error back and, with a model error, set the
  /// simulated arm swinging: docs/design/reaction.md.)
  double reflex_rad = 0.05;
  double reflex_s = 0.1;
  /// No command drives a joint closer than this to its position limit, rad.
  double limit_margin = 0.05;
  /// Compliance: damping on every joint while floating, N·m·s/rad, and the longest float, s
  /// (with the nominal model's gravity compensation a robot with a model error sags; the float
  /// also ends with the event).
  double compliance_damping = 2.0;
  double compliance_s = 0.3;
  /// Admittance: D_a of q̇_ref = τ_ext / D_a, N·m·s/rad, and the largest |q̇_ref|, rad/s.
  double admittance_damping = 20.0;
  double admittance_max_speed = 0.5;
  /// After the event ended: hold this long, s.
  double hold_s = 0.5;
  /// Recovery toward the normal reference: the speed at which the gap to it closes, per joint,
  /// rad/s (on top of the normal reference's own motion, which the held one follows); the
  /// handover once every joint is this close, rad. Without a normal reference: the blend's
  /// duration, s.
  double recover_speed = 0.1;
  double recover_tolerance = 0.005;
  double recover_s = 1.0;
};

/// What to send this sample.
struct ReactionCommand {
  enum class Mode : std::uint8_t {
    kNominal,  ///< the normal command (the controller's own)
    kHold,     ///< joint impedance around q_ref, dq_ref with gravity compensation
    kTorque,   ///< gravity compensation plus tau
  };
  enum class State : std::uint8_t { kIdle, kReacting, kHolding, kRecovering };
  Mode mode = Mode::kNominal;
  State state = State::kIdle;
  JointVector q_ref, dq_ref;  ///< kHold, rad and rad/s
  JointVector tau;            ///< kTorque: on top of gravity compensation, N·m
  JointVector damping;        ///< kTorque: −damping·q̇ is added too, N·m·s/rad
  /// Weight of this command against the normal one (1 reacting and holding, falling to 0 while
  /// recovering): send blend · this + (1 − blend) · normal.
  double blend = 0.0;
  double t_start = 0.0;  ///< when the current reaction began, s
};

/// @param s a reaction state
/// @return its name
const char* toString(ReactionCommand::State s);
/// @param m a command mode
/// @return "nominal", "hold" or "torque"
const char* toString(ReactionCommand::Mode m);

/// The detector settings for a monitor whose events start a reaction: an event announced after
/// 3 ms over threshold instead of 10 ms (a reaction wants the onset sooner; chosen on
/// simulation seed 2, measured on seed 3 with 0 false starts in 10 min of free motion:
/// docs/design/reaction.md).
/// @param base the other detector options
/// @return base with that minimum duration
DetectorOptions reactionDetectorOptions(DetectorOptions base = {});

/// Checks every field of a ReactionOptions (Reaction's constructor calls it): reflex_rad in
/// [0, 1] rad, reflex_s in [0, 10] s, hold_s in [0, 100] s, recover_speed in (0, 10] rad/s, the
/// admittance's damping and top speed positive, the other durations and gains finite and >= 0.
/// @param options the options
/// @throws proprio::Error naming the field, the rule and the value
void checkOptions(const ReactionOptions& options);

/// What the robot does about a collision, per sample: a command for the controller (hold a
/// position, or a joint torque) while a reaction is on, then the recovery.
class Reaction {
 public:
  /// Allocates everything it will need.
  /// @param model the robot (held as a shared handle)
  /// @param options strategy, policy, gains and recovery
  /// @throws proprio::Error naming the option that is negative, not finite or (admittance
  ///   damping, maximum speed) not positive
  Reaction(const RobotModel& model, const ReactionOptions& options = {});
  /// One control cycle, after CollisionMonitor::update(sample) returned `out`. A reaction starts
  /// when the monitor's event reaches the collision level (DetectionState::escalated; with one
  /// level, when it is announced). Allocation-free.
  /// @param sample the sample the monitor was given
  /// @param out what the monitor returned for it
  /// @param nominal_q the normal position reference at this sample (the controller's q_cmd)
  ///   when there is one, for the recovery; null: blend back over recover_s
  /// @return the command for this cycle; valid until the next call
  const ReactionCommand& update(const Sample& sample, const MonitorOutput& out,
                                const JointVector* nominal_q = nullptr);
  /// The learned models decided the classes of an event (LearnedOutput::classified): the policy's
  /// strategy for them applies to that event from the next update on (before its collision
  /// level: the one it will get; during its reaction: a switch, or with kNone a recovery at
  /// once). Allocation-free; the strings need not outlive the call.
  /// @param event_id the monitor's event id
  /// @param classes its hardness, motion and intent
  void classify(int event_id, const EventClasses& classes);
  /// @param classes an event's hardness, motion and intent
  /// @return the policy's strategy for them (the first rule that matches, else options().strategy)
  ReactionStrategy choose(const EventClasses& classes) const;
  /// Forgets any reaction and the classes; the next update starts afresh.
  void reset();
  /// @return the strategy of the reaction on now (or the last one)
  ReactionStrategy strategy() const { return active_; }
  /// @return the last command update() returned
  const ReactionCommand& command() const { return cmd_; }
  /// @return the options it runs with
  const ReactionOptions& options() const { return options_; }

 private:
  void start(const Sample& s, const MonitorOutput& out, ReactionStrategy strategy);
  void applyClasses(const Sample& s, const MonitorOutput& out);
  void react(const Sample& s, const MonitorOutput& out);
  void hold(const JointVector& q);
  void giveWay(const MonitorOutput& out, double dt);
  void keepInLimits(const Sample& s);
  void recover(const Sample& s, const JointVector* nominal_q);
  void rememberNominal(const JointVector* nominal_q);
  JointVector retreat_, start_q_;  // the reflex's Δq and the pose it starts from
  JointVector prev_nominal_;       // the normal reference at the previous update
  bool have_prev_nominal_ = false;
  RobotModel model_;
  ReactionOptions options_;
  ReactionCommand cmd_;
  double t_end_ = 0.0;  // when the event that is being reacted to ended
  bool ended_ = false;
  double last_t_ = 0.0;
  ReactionStrategy active_ = ReactionStrategy::kNone;
  int event_id_ = 0;     // the monitor's current event
  int class_event_ = 0;  // the event classify() was last told of
  bool class_pending_ = false;
  ReactionStrategy class_strategy_ = ReactionStrategy::kNone;
};

}  // namespace proprio
