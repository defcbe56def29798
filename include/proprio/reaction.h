// The robot's reaction to a detected collision, one call per sample after
// CollisionMonitor::update: which joint command to send instead of the normal one, and when to
// go back to it. Strategies after De Luca et al. 2006 and Haddadin et al. 2008 (docs/reaction.md):
//   stop        hold the position the arm had when the collision was detected;
//   reflex      retreat a little along the estimated external torque (the arm moves the way
//               the force on it pushes), then give way as the admittance while the contact
//               lasts, and hold;
//   compliance  gravity compensation only (plus a little damping): the arm floats away from
//               the contact, then holds once the contact is over (or after compliance_s);
//   admittance  the position reference follows τ_ext (q̇_ref = τ_ext / D_a): the arm gives way
//               as a damper would, then holds.
// Recovery: once the event has ended and hold_s has passed, the normal command returns. Given
// the normal position reference (the controller's q_cmd), the held reference walks to it at
// most recover_speed per joint and hands over on reaching it (or after recover_max_s); without
// one, the normal command is blended in over recover_s. Constructed once; update() allocates
// nothing, throws nothing.
#pragma once

#include <cstdint>
#include <string_view>

#include "proprio/monitor.h"

namespace proprio {

enum class ReactionStrategy : std::uint8_t { kNone, kStop, kReflex, kCompliance, kAdmittance };
/// "none", "stop", "reflex", "compliance", "admittance"; throws proprio::Error otherwise.
ReactionStrategy parseReactionStrategy(std::string_view name);
const char* toString(ReactionStrategy s);

struct ReactionOptions {
  ReactionStrategy strategy = ReactionStrategy::kStop;
  /// Reflex: a retreat along the external torque at detection, Δq = reflex_rad · τ_ext /
  /// max_j |τ_ext,j| (the most loaded joint moves reflex_rad), reached over reflex_s; while the
  /// event lasts after it, the arm keeps giving way as with the admittance. (A torque reflex
  /// τ = K_R τ_ext feeds the observer's own error back and, with a model error, set the
  /// simulated arm swinging: docs/reaction.md.)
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
  /// Recovery toward the normal reference: its largest joint speed, rad/s; the longest walk,
  /// s; the handover once every joint is this close, rad. Without a normal reference: the
  /// blend's duration, s.
  double recover_speed = 0.1;
  double recover_max_s = 4.0;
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

const char* toString(ReactionCommand::State s);

class Reaction {
 public:
  /// Throws proprio::Error on bad options.
  Reaction(const RobotModel& model, const ReactionOptions& options = {});
  /// After CollisionMonitor::update(sample) returned `out`; `nominal_q`: the normal position
  /// reference at this sample (the controller's q_cmd) when there is one, for the recovery.
  /// Allocation-free.
  const ReactionCommand& update(const Sample& sample, const MonitorOutput& out,
                                const JointVector* nominal_q = nullptr);
  void reset();
  const ReactionCommand& command() const { return cmd_; }
  const ReactionOptions& options() const { return options_; }

 private:
  void start(const Sample& s, const MonitorOutput& out);
  void react(const Sample& s, const MonitorOutput& out);
  void hold(const JointVector& q);
  void giveWay(const MonitorOutput& out, double dt);
  void keepInLimits(const Sample& s);
  void recover(const Sample& s, const JointVector* nominal_q);
  JointVector retreat_, start_q_;  // the reflex's Δq and the pose it starts from
  RobotModel model_;
  ReactionOptions options_;
  ReactionCommand cmd_;
  double t_end_ = 0.0;  // when the event that is being reacted to ended
  bool ended_ = false;
  double last_t_ = 0.0;
};

}  // namespace proprio
