#include "proprio/reaction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "proprio/error.h"

namespace proprio {

ReactionStrategy parseReactionStrategy(std::string_view name) {
  for (ReactionStrategy s :
       {ReactionStrategy::kNone, ReactionStrategy::kStop, ReactionStrategy::kReflex,
        ReactionStrategy::kCompliance, ReactionStrategy::kAdmittance})
    if (name == toString(s)) return s;
  throw Error("reaction strategy: 'none', 'stop', 'reflex', 'compliance' or 'admittance', got '" +
              std::string(name) + "'");
}

const char* toString(ReactionStrategy s) {
  switch (s) {
    case ReactionStrategy::kNone:
      return "none";
    case ReactionStrategy::kStop:
      return "stop";
    case ReactionStrategy::kReflex:
      return "reflex";
    case ReactionStrategy::kCompliance:
      return "compliance";
    case ReactionStrategy::kAdmittance:
      return "admittance";
  }
  return "?";
}

const char* toString(ReactionCommand::State s) {
  switch (s) {
    case ReactionCommand::State::kIdle:
      return "idle";
    case ReactionCommand::State::kReacting:
      return "reacting";
    case ReactionCommand::State::kHolding:
      return "holding";
    case ReactionCommand::State::kRecovering:
      return "recovering";
  }
  return "?";
}

namespace {

void requireNonNegative(double v, const char* what) {
  if (!(v >= 0.0) || !std::isfinite(v))
    throw Error(std::string("reaction: ") + what + " must be finite and not negative, got " +
                std::to_string(v));
}

}  // namespace

Reaction::Reaction(const RobotModel& model, const ReactionOptions& options)
    : model_(model), options_(options) {
  requireNonNegative(options.reflex_rad, "reflex_rad");
  requireNonNegative(options.reflex_s, "reflex_s");
  requireNonNegative(options.compliance_damping, "compliance_damping");
  requireNonNegative(options.compliance_s, "compliance_s");
  requireNonNegative(options.hold_s, "hold_s");
  requireNonNegative(options.recover_s, "recover_s");
  requireNonNegative(options.recover_speed, "recover_speed");
  requireNonNegative(options.recover_max_s, "recover_max_s");
  requireNonNegative(options.recover_tolerance, "recover_tolerance");
  if (!(options.admittance_damping > 0.0) || !std::isfinite(options.admittance_damping))
    throw Error("reaction: admittance_damping must be positive");
  if (!(options.admittance_max_speed > 0.0) || !std::isfinite(options.admittance_max_speed))
    throw Error("reaction: admittance_max_speed must be positive");
  requireNonNegative(options.limit_margin, "limit_margin");
  const int n = model.dof();
  retreat_.setZero(n);
  start_q_.setZero(n);
  cmd_.q_ref.setZero(n);
  cmd_.dq_ref.setZero(n);
  cmd_.tau.setZero(n);
  cmd_.damping.setZero(n);
}

void Reaction::reset() {
  cmd_.mode = ReactionCommand::Mode::kNominal;
  cmd_.state = ReactionCommand::State::kIdle;
  cmd_.blend = 0.0;
  cmd_.tau.setZero();
  cmd_.dq_ref.setZero();
  cmd_.damping.setZero();
  ended_ = false;
}

void Reaction::hold(const JointVector& q) {
  cmd_.mode = ReactionCommand::Mode::kHold;
  cmd_.q_ref = q;
  cmd_.dq_ref.setZero();
}

void Reaction::start(const Sample& s, const MonitorOutput& out) {
  cmd_.state = ReactionCommand::State::kReacting;
  cmd_.t_start = s.t;
  cmd_.blend = 1.0;
  ended_ = false;
  hold(s.q);
  last_t_ = s.t;
  start_q_ = s.q;
  const double largest = out.tau_ext.cwiseAbs().maxCoeff();
  if (largest > 0.0)
    retreat_ = (options_.reflex_rad / largest) * out.tau_ext;
  else
    retreat_.setZero();
}

// The admittance: the position reference moves along τ_ext at τ_ext / D_a (capped).
void Reaction::giveWay(const MonitorOutput& out, double dt) {
  const double v = options_.admittance_max_speed;
  for (int j = 0; j < cmd_.dq_ref.size(); ++j)
    cmd_.dq_ref[j] = std::clamp(out.tau_ext[j] / options_.admittance_damping, -v, v);
  cmd_.q_ref += dt * cmd_.dq_ref;
}

// No reference beyond the position limits less the margin, and no torque pushing a joint that
// is already within the margin further out (a joint limit's constraint would read as a contact
// that never ends).
void Reaction::keepInLimits(const Sample& s) {
  const JointVector& lo = model_.positionLower();
  const JointVector& hi = model_.positionUpper();
  const double m = options_.limit_margin;
  for (int j = 0; j < cmd_.q_ref.size(); ++j) {
    if (!std::isfinite(lo[j]) || !std::isfinite(hi[j]) || hi[j] - lo[j] <= 2.0 * m) continue;
    const double clamped = std::clamp(cmd_.q_ref[j], lo[j] + m, hi[j] - m);
    if (clamped != cmd_.q_ref[j]) cmd_.dq_ref[j] = 0.0;
    cmd_.q_ref[j] = clamped;
    if (cmd_.mode != ReactionCommand::Mode::kTorque) continue;
    if ((s.q[j] >= hi[j] - m && cmd_.tau[j] > 0.0) || (s.q[j] <= lo[j] + m && cmd_.tau[j] < 0.0))
      cmd_.tau[j] = 0.0;
  }
}

// The strategy's command while the event lasts (and, for the reflex, its push).
void Reaction::react(const Sample& s, const MonitorOutput& out) {
  const double elapsed = s.t - cmd_.t_start, dt = std::max(0.0, s.t - last_t_);
  last_t_ = s.t;
  switch (options_.strategy) {
    case ReactionStrategy::kNone:
    case ReactionStrategy::kStop:
      return;  // holding where it was detected
    case ReactionStrategy::kReflex:
      if (elapsed < options_.reflex_s) {  // the retreat, at a constant speed
        const double f = (elapsed + dt) / options_.reflex_s;
        cmd_.q_ref = start_q_ + std::min(1.0, f) * retreat_;
        cmd_.dq_ref = retreat_ / options_.reflex_s;
        return;
      }
      if (!ended_)
        giveWay(out, dt);  // still in contact: keep yielding
      else
        cmd_.dq_ref.setZero();
      return;
    case ReactionStrategy::kCompliance:
      if (!ended_ && elapsed < options_.compliance_s) {
        cmd_.mode = ReactionCommand::Mode::kTorque;
        cmd_.tau.setZero();
        cmd_.damping.setConstant(options_.compliance_damping);
      } else if (cmd_.mode == ReactionCommand::Mode::kTorque) {
        hold(s.q);
      }
      return;
    case ReactionStrategy::kAdmittance:
      if (!ended_)
        giveWay(out, dt);
      else
        cmd_.dq_ref.setZero();
      return;
  }
}

const ReactionCommand& Reaction::update(const Sample& s, const MonitorOutput& out,
                                        const JointVector* nominal_q) {
  using State = ReactionCommand::State;
  if (options_.strategy == ReactionStrategy::kNone) return cmd_;
  if (out.status != Status::kOk) return cmd_;  // a bad sample changes nothing
  const bool started = out.detection.transition == Transition::kStarted;
  if (started) {
    start(s, out);
  } else if (cmd_.state == State::kIdle) {
    return cmd_;
  }
  if (!out.detection.in_collision && !ended_) {
    ended_ = true;
    t_end_ = s.t;
  }
  if (cmd_.state == State::kReacting) {
    react(s, out);
    keepInLimits(s);
    if (ended_ && cmd_.mode == ReactionCommand::Mode::kHold) cmd_.state = State::kHolding;
  }
  if (cmd_.state == State::kHolding && s.t - t_end_ >= options_.hold_s) {
    cmd_.state = State::kRecovering;
    t_end_ = s.t;  // recovering from here
    last_t_ = s.t;
  }
  if (cmd_.state == State::kRecovering) recover(s, nominal_q);
  return cmd_;
}

// Back to the normal command: the held reference walks to the normal one at most recover_speed
// (then hands over), or without one the normal command is blended in over recover_s.
void Reaction::recover(const Sample& s, const JointVector* nominal_q) {
  const double elapsed = s.t - t_end_;
  bool done;
  if (nominal_q && nominal_q->size() == cmd_.q_ref.size()) {
    const double dt = std::max(0.0, s.t - last_t_);
    const double step = options_.recover_speed * dt;
    double gap = 0.0;
    for (int j = 0; j < cmd_.q_ref.size(); ++j) {
      const double d = std::clamp((*nominal_q)[j] - cmd_.q_ref[j], -step, step);
      cmd_.q_ref[j] += d;
      cmd_.dq_ref[j] = dt > 0.0 ? d / dt : 0.0;
      gap = std::max(gap, std::abs((*nominal_q)[j] - cmd_.q_ref[j]));
    }
    cmd_.mode = ReactionCommand::Mode::kHold;
    cmd_.blend = 1.0;
    done = gap <= options_.recover_tolerance || elapsed >= options_.recover_max_s;
  } else {
    cmd_.blend = options_.recover_s > 0.0 ? 1.0 - elapsed / options_.recover_s : 0.0;
    done = cmd_.blend <= 0.0;
  }
  last_t_ = s.t;
  if (!done) return;
  cmd_.blend = 0.0;
  cmd_.state = ReactionCommand::State::kIdle;
  cmd_.mode = ReactionCommand::Mode::kNominal;
  cmd_.dq_ref.setZero();
}

}  // namespace proprio
