#include "proprio/core/reaction.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/util/option_check.h"
#include "proprio/core/error.h"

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

const char* toString(ReactionCommand::Mode m) {
  switch (m) {
    case ReactionCommand::Mode::kNominal:
      return "nominal";
    case ReactionCommand::Mode::kHold:
      return "hold";
    case ReactionCommand::Mode::kTorque:
      return "torque";
  }
  return "?";
}

namespace {

// "key=value" pairs of a rule's match, comma-separated; each key once, each value one of two.
void parseMatch(std::string_view text, std::string_view whole, ReactionRule& rule) {
  auto bad = [&](const std::string& why) {
    return Error("reaction rule '" + std::string(whole) + "': " + why +
                 " (e.g. 'intent=intended:none', 'hardness=hard,motion=dynamic:reflex', "
                 "'*:stop')");
  };
  if (text == "*") return;
  while (!text.empty()) {
    const size_t comma = text.find(',');
    const std::string_view pair = text.substr(0, comma);
    text = comma == std::string_view::npos ? std::string_view() : text.substr(comma + 1);
    const size_t eq = pair.find('=');
    if (eq == std::string_view::npos) throw bad("'" + std::string(pair) + "' is not key=value");
    const std::string_view key = pair.substr(0, eq), value = pair.substr(eq + 1);
    std::string* field = key == "hardness" ? &rule.hardness
                         : key == "motion" ? &rule.motion
                         : key == "intent" ? &rule.intent
                                           : nullptr;
    if (!field) throw bad("unknown class '" + std::string(key) + "' (hardness, motion, intent)");
    const auto [a, b] = classValues(key);
    if (!field->empty()) throw bad("'" + std::string(key) + "' given twice");
    if (value != a && value != b)
      throw bad(std::string(key) + " is '" + a + "' or '" + b + "', got '" + std::string(value) +
                "'");
    *field = std::string(value);
  }
}

bool matches(const std::string& want, const char* have) {
  return want.empty() || (have != nullptr && want == have);
}

}  // namespace

void checkOptions(const ReactionOptions& o) {
  const char* const who = "reaction";
  detail::requireIn(who, "reflex_rad", o.reflex_rad, 0.0, 1.0);
  detail::requireIn(who, "reflex_s", o.reflex_s, 0.0, 10.0);
  detail::requireNonNegative(who, "compliance_damping", o.compliance_damping);
  detail::requireNonNegative(who, "compliance_s", o.compliance_s);
  detail::requireIn(who, "hold_s", o.hold_s, 0.0, 100.0);
  detail::requireNonNegative(who, "recover_s", o.recover_s);
  detail::requireIn(who, "recover_speed", o.recover_speed, 0.0, 10.0, true);
  detail::requireNonNegative(who, "recover_tolerance", o.recover_tolerance);
  detail::requirePositive(who, "admittance_damping", o.admittance_damping);
  detail::requirePositive(who, "admittance_max_speed", o.admittance_max_speed);
  detail::requireNonNegative(who, "limit_margin", o.limit_margin);
}

ReactionRule parseReactionRule(std::string_view text) {
  const size_t colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0)
    throw Error("reaction rule '" + std::string(text) +
                "': MATCH:STRATEGY (e.g. 'intent=intended:none', '*:stop')");
  ReactionRule rule;
  rule.strategy = parseReactionStrategy(text.substr(colon + 1));
  parseMatch(text.substr(0, colon), text, rule);
  return rule;
}

DetectorOptions reactionDetectorOptions(DetectorOptions base) {
  base.min_duration_s = 0.003;
  return base;
}

std::vector<ReactionRule> defaultReactionPolicy() {
  ReactionRule intended;
  intended.intent = "intended";
  intended.strategy = ReactionStrategy::kNone;
  return {intended};
}

ReactionStrategy Reaction::choose(const EventClasses& c) const {
  for (const ReactionRule& r : options_.policy)
    if (matches(r.hardness, c.hardness) && matches(r.motion, c.motion) &&
        matches(r.intent, c.intent))
      return r.strategy;
  return options_.strategy;
}

void Reaction::classify(int event_id, const EventClasses& classes) {
  class_event_ = event_id;
  class_strategy_ = choose(classes);
  class_pending_ = true;
}

Reaction::Reaction(const RobotModel& model, const ReactionOptions& options)
    : model_(model), options_(options) {
  checkOptions(options);
  const int n = model.dof();
  retreat_.setZero(n);
  start_q_.setZero(n);
  prev_nominal_.setZero(n);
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
  event_id_ = class_event_ = 0;
  class_pending_ = false;
  have_prev_nominal_ = false;
}

void Reaction::hold(const JointVector& q) {
  cmd_.mode = ReactionCommand::Mode::kHold;
  cmd_.q_ref = q;
  cmd_.dq_ref.setZero();
}

void Reaction::start(const Sample& s, const MonitorOutput& out, ReactionStrategy strategy) {
  active_ = strategy;
  cmd_.mode = ReactionCommand::Mode::kHold;
  cmd_.tau.setZero();
  cmd_.damping.setZero();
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
  switch (active_) {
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

// The classes of the event being reacted to (or about to be) arrived: switch to the policy's
// strategy for them, or with kNone stop reacting and recover.
void Reaction::applyClasses(const Sample& s, const MonitorOutput& out) {
  using State = ReactionCommand::State;
  if (!class_pending_ || class_event_ != event_id_) return;
  class_pending_ = false;
  if (cmd_.state != State::kReacting && cmd_.state != State::kHolding) return;
  if (class_strategy_ == active_) return;
  if (class_strategy_ == ReactionStrategy::kNone) {
    active_ = ReactionStrategy::kNone;
    cmd_.state = State::kRecovering;
    hold(s.q);
    t_end_ = s.t;
    last_t_ = s.t;
    return;
  }
  start(s, out, class_strategy_);
}

const ReactionCommand& Reaction::update(const Sample& s, const MonitorOutput& out,
                                        const JointVector* nominal_q) {
  using State = ReactionCommand::State;
  if (out.status != Status::kOk) return cmd_;  // a bad sample changes nothing
  if (out.detection.transition == Transition::kStarted && out.event) event_id_ = out.event->id;
  if (out.detection.escalated) {
    // The policy's strategy for this event when its classes are known, else the default.
    const bool known = class_event_ == event_id_ && class_event_ != 0;
    const ReactionStrategy strategy = known ? class_strategy_ : options_.strategy;
    if (known) class_pending_ = false;
    if (strategy != ReactionStrategy::kNone) start(s, out, strategy);
  }
  if (cmd_.state == State::kIdle) {
    rememberNominal(nominal_q);
    return cmd_;
  }
  applyClasses(s, out);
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
  rememberNominal(nominal_q);
  return cmd_;
}

// Back to the normal command: the held reference moves with the normal one and closes the gap
// to it at most recover_speed (then hands over), or without one the normal command is blended in
// over recover_s.
void Reaction::recover(const Sample& s, const JointVector* nominal_q) {
  const double elapsed = s.t - t_end_;
  bool done;
  if (nominal_q && nominal_q->size() == cmd_.q_ref.size()) {
    const double dt = std::max(0.0, s.t - last_t_);
    const double step = options_.recover_speed * dt;
    double gap = 0.0;
    for (int j = 0; j < cmd_.q_ref.size(); ++j) {
      const double follow = have_prev_nominal_ ? (*nominal_q)[j] - prev_nominal_[j] : 0.0;
      const double d = follow + std::clamp((*nominal_q)[j] - (cmd_.q_ref[j] + follow), -step, step);
      cmd_.q_ref[j] += d;
      cmd_.dq_ref[j] = dt > 0.0 ? d / dt : 0.0;
      gap = std::max(gap, std::abs((*nominal_q)[j] - cmd_.q_ref[j]));
    }
    cmd_.mode = ReactionCommand::Mode::kHold;
    cmd_.blend = 1.0;
    done = gap <= options_.recover_tolerance;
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

// The normal reference's last value, for the recovery to follow its motion.
void Reaction::rememberNominal(const JointVector* nominal_q) {
  have_prev_nominal_ = nominal_q && nominal_q->size() == prev_nominal_.size();
  if (have_prev_nominal_) prev_nominal_ = *nominal_q;
}

}  // namespace proprio
