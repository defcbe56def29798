#include "proprio/core/reaction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "proprio/core/error.h"
#include "proprio/sim/simulator.h"
#include "support/alloc_counter.h"

namespace proprio {
namespace {

using Mode = ReactionCommand::Mode;
using State = ReactionCommand::State;

const RobotModel& iiwa() {
  static const RobotModel m = RobotModel::load("iiwa14");
  return m;
}

// A monitor output by hand: in collision on [start, end), τ_ext constant.
struct Script {
  MonitorOutput out;
  Sample s = Sample::zeros(7);
  double start, end;
  Script(double t0, double t1) : start(t0), end(t1) { out.tau_ext = JointVector::Constant(7, 2.0); }
  const MonitorOutput& at(double t, bool was_in) {
    s.t = t;
    s.q = JointVector::Constant(7, 0.1 * t);
    const bool in = t >= start && t < end;
    out.status = Status::kOk;
    out.detection.in_collision = in;
    out.detection.transition = in && !was_in   ? Transition::kStarted
                               : !in && was_in ? Transition::kEnded
                                               : Transition::kNone;
    // One level: a collision from its announcement.
    out.detection.collision = in;
    out.detection.escalated = out.detection.transition == Transition::kStarted;
    return out;
  }
};

// Runs a reaction through a scripted collision [1, 1.2) s at 1 kHz; returns the command per ms.
std::map<int, ReactionCommand> run(const ReactionOptions& o, double until = 4.0) {
  Reaction r(iiwa(), o);
  Script sc(1.0, 1.2);
  std::map<int, ReactionCommand> log;
  bool in = false;
  for (int ms = 0; ms <= static_cast<int>(1000 * until); ++ms) {
    const MonitorOutput& out = sc.at(1e-3 * ms, in);
    in = out.detection.in_collision;
    log[ms] = r.update(sc.s, out);
  }
  return log;
}

TEST(Reaction, StopHoldsWhereItWasDetectedThenRecovers) {
  ReactionOptions o;
  o.strategy = ReactionStrategy::kStop;
  o.hold_s = 0.5;
  o.recover_s = 1.0;
  const auto log = run(o);
  EXPECT_EQ(log.at(999).mode, Mode::kNominal);
  EXPECT_EQ(log.at(999).state, State::kIdle);
  EXPECT_EQ(log.at(1000).mode, Mode::kHold);
  EXPECT_EQ(log.at(1000).state, State::kReacting);
  EXPECT_DOUBLE_EQ(log.at(1150).q_ref[0], 0.1);  // the q of the detection sample, t = 1 s
  EXPECT_EQ(log.at(1300).state, State::kHolding);
  // Holding ends 0.5 s after the event's end (1.2 s); the blend falls linearly over 1 s.
  EXPECT_EQ(log.at(1699).state, State::kHolding);
  EXPECT_EQ(log.at(1700).state, State::kRecovering);
  EXPECT_NEAR(log.at(2200).blend, 0.5, 1e-9);
  EXPECT_EQ(log.at(2701).state, State::kIdle);
  EXPECT_EQ(log.at(2701).mode, Mode::kNominal);
}

TEST(Reaction, RecoveryWalksToTheNormalReferenceAtABoundedSpeed) {
  ReactionOptions o;
  o.strategy = ReactionStrategy::kStop;
  o.hold_s = 0.5;
  o.recover_speed = 0.2;
  Reaction r(iiwa(), o);
  Script sc(1.0, 1.2);
  const JointVector nominal = JointVector::Constant(7, 0.4);  // the plan moved on meanwhile
  bool in = false;
  double handed_over = -1.0, fastest = 0.0;
  for (int ms = 0; ms <= 6000 && handed_over < 0; ++ms) {
    const MonitorOutput& out = sc.at(1e-3 * ms, in);
    in = out.detection.in_collision;
    const ReactionCommand& c = r.update(sc.s, out, &nominal);
    if (c.state == State::kRecovering) fastest = std::max(fastest, c.dq_ref.cwiseAbs().maxCoeff());
    if (ms > 1000 && c.state == State::kIdle) handed_over = 1e-3 * ms;
  }
  // Held at q(1 s) = 0.1 until 1.7 s, then 0.3 rad to go at 0.2 rad/s.
  EXPECT_NEAR(handed_over, 3.175, 0.002);  // within recover_tolerance (5 mrad): 25 ms early
  EXPECT_NEAR(fastest, 0.2, 1e-9);
}

TEST(Reaction, RecoveryFollowsAMovingReferenceAndNeverJumps) {
  ReactionOptions o;
  o.strategy = ReactionStrategy::kStop;
  o.hold_s = 0.5;
  o.recover_speed = 0.1;
  Reaction r(iiwa(), o);
  Script sc(1.0, 1.2);
  bool in = false;
  double handed_over = -1.0, largest_step = 0.0, gap_at_handover = -1.0;
  JointVector prev_ref;
  for (int ms = 0; ms <= 20000 && handed_over < 0; ++ms) {
    // The plan runs on at 0.3 rad/s, three times the recovery's closing speed.
    const JointVector nominal = JointVector::Constant(7, 0.3 * 1e-3 * ms);
    const MonitorOutput& out = sc.at(1e-3 * ms, in);
    in = out.detection.in_collision;
    const ReactionCommand& c = r.update(sc.s, out, &nominal);
    if (c.state == State::kRecovering) {
      if (prev_ref.size() > 0)
        largest_step = std::max(largest_step, (c.q_ref - prev_ref).cwiseAbs().maxCoeff());
      prev_ref = c.q_ref;
      gap_at_handover = (nominal - c.q_ref).cwiseAbs().maxCoeff();
    }
    if (ms > 1000 && c.state == State::kIdle) handed_over = 1e-3 * ms;
  }
  // Held at q(1 s) = 0.1 until 1.7 s; the plan is then at 0.51 and the gap 0.41 rad closes at
  // 0.1 rad/s: about 4.1 s later, with every step the plan's 0.3 mrad plus at most 0.1 mrad.
  EXPECT_NEAR(handed_over, 1.7 + 0.405 / 0.1, 0.01);
  EXPECT_LE(largest_step, 0.4e-3 + 1e-9);
  EXPECT_LE(gap_at_handover, o.recover_tolerance + 1e-9);
}

TEST(Reaction, ReflexRetreatsAlongTheExternalTorqueThenGivesWay) {
  ReactionOptions o;
  o.strategy = ReactionStrategy::kReflex;
  o.reflex_rad = 0.05;
  o.reflex_s = 0.1;
  const auto log = run(o);
  // τ_ext is 2 N·m on every joint: each moves reflex_rad, linearly over reflex_s.
  EXPECT_EQ(log.at(1050).mode, Mode::kHold);
  EXPECT_NEAR(log.at(1049).q_ref[3] - 0.1, 0.025, 1e-9);  // halfway (q was 0.1 at detection)
  EXPECT_NEAR(log.at(1049).dq_ref[3], 0.5, 1e-9);
  EXPECT_NEAR(log.at(1099).q_ref[3] - 0.1, 0.05, 1e-9);
  EXPECT_NEAR(log.at(1150).dq_ref[0], 0.1, 1e-12);  // still in contact: giving way (τ / D_a)
  EXPECT_EQ(log.at(1300).dq_ref.norm(), 0.0);       // over: it stays
}

TEST(Reaction, NoCommandDrivesAJointPastItsLimit) {
  ReactionOptions o;
  o.strategy = ReactionStrategy::kAdmittance;
  o.admittance_max_speed = 0.5;
  Reaction r(iiwa(), o);
  const double hi = iiwa().positionUpper()[0];
  Sample s = Sample::zeros(7);
  s.q[0] = hi - 0.06;
  MonitorOutput out;
  out.tau_ext = JointVector::Constant(7, 50.0);  // pushing every joint up at the cap speed
  for (int ms = 0; ms < 1000; ++ms) {
    s.t = 1e-3 * ms;
    out.detection.in_collision = true;
    out.detection.transition = ms == 0 ? Transition::kStarted : Transition::kNone;
    const ReactionCommand& c = r.update(s, out);
    ASSERT_LE(c.q_ref[0], hi - o.limit_margin + 1e-12) << ms;
  }
  EXPECT_EQ(r.command().dq_ref[0], 0.0);  // stopped at the margin
}

TEST(Reaction, ComplianceFloatsAtMostItsTimeAdmittanceFollowsTheTorque) {
  ReactionOptions o;
  o.strategy = ReactionStrategy::kCompliance;
  o.compliance_s = 0.1;
  o.compliance_damping = 2.0;
  auto log = run(o);
  EXPECT_EQ(log.at(1050).mode, Mode::kTorque);
  EXPECT_EQ(log.at(1050).tau.norm(), 0.0);
  EXPECT_EQ(log.at(1050).damping[2], 2.0);
  EXPECT_EQ(log.at(1150).mode, Mode::kHold);  // the float is over before the event
  o.strategy = ReactionStrategy::kAdmittance;
  o.admittance_damping = 20.0;
  log = run(o);
  EXPECT_EQ(log.at(1100).mode, Mode::kHold);
  EXPECT_NEAR(log.at(1100).dq_ref[0], 0.1, 1e-12);            // τ_ext / D_a
  EXPECT_NEAR(log.at(1100).q_ref[0] - 0.1, 0.1 * 0.1, 1e-3);  // integrated for 0.1 s
  EXPECT_EQ(log.at(1300).dq_ref.norm(), 0.0);                 // over: it stays
}

TEST(Reaction, BadSamplesChangeNothingAndNoneNeverActs) {
  ReactionOptions o;
  o.strategy = ReactionStrategy::kStop;
  Reaction r(iiwa(), o);
  Script sc(0.0, 1.0);
  MonitorOutput out = sc.at(0.0, false);
  out.status = Status::kNonFinite;
  EXPECT_EQ(r.update(sc.s, out).state, State::kIdle);  // a started event on a bad sample
  o.strategy = ReactionStrategy::kNone;
  const auto log = run(o);
  for (const auto& [ms, c] : log) ASSERT_EQ(c.mode, Mode::kNominal) << ms;
  EXPECT_EQ(parseReactionStrategy("reflex"), ReactionStrategy::kReflex);
  EXPECT_THROW(parseReactionStrategy("dodge"), Error);
  o.admittance_damping = 0.0;
  EXPECT_THROW(Reaction(iiwa(), o), Error);
}

// Two levels: a contact-level event starts nothing; its collision level starts the reaction.
TEST(Reaction, StartsAtTheCollisionLevelNotAtTheContactLevel) {
  ReactionOptions o;
  o.strategy = ReactionStrategy::kStop;
  Reaction r(iiwa(), o);
  Script sc(1.0, 2.0);
  bool in = false;
  double started = -1.0;
  for (int ms = 0; ms <= 2500; ++ms) {
    MonitorOutput out = sc.at(1e-3 * ms, in);
    in = out.detection.in_collision;
    out.detection.collision = in && ms >= 1300;  // the collision level from 1.3 s on
    out.detection.escalated = ms == 1300;
    if (r.update(sc.s, out).state == State::kReacting && started < 0) started = 1e-3 * ms;
  }
  EXPECT_NEAR(started, 1.3, 1e-9);
}

// The policy on the learned classes: an intended contact classified before its collision level
// gets no reaction; one classified intended during a reaction ends it (recovery at once); an
// accidental soft one gets the rule's strategy.
TEST(Reaction, ThePolicyFollowsTheLearnedClasses) {
  ReactionOptions o;
  o.strategy = ReactionStrategy::kReflex;
  o.policy = {parseReactionRule("intent=intended:none"),
              parseReactionRule("hardness=soft,intent=accidental:admittance")};
  const EventClasses intended{"soft", "dynamic", "intended"};
  const EventClasses soft{"soft", "static", "accidental"};
  const EventClasses hard{"hard", "dynamic", "accidental"};
  Reaction r(iiwa(), o);
  EXPECT_EQ(r.choose(intended), ReactionStrategy::kNone);
  EXPECT_EQ(r.choose(soft), ReactionStrategy::kAdmittance);
  EXPECT_EQ(r.choose(hard), ReactionStrategy::kReflex);  // no rule: the default
  EXPECT_EQ(r.choose(EventClasses{}), ReactionStrategy::kReflex);

  // Classified (intended) at 1.2 s, collision level at 1.5 s: nothing.
  auto drive = [&](const EventClasses* classes, int classify_ms, int escalate_ms) {
    Reaction x(iiwa(), o);
    Script sc(1.0, 2.0);
    bool in = false;
    std::map<int, ReactionCommand> log;
    for (int ms = 0; ms <= 3000; ++ms) {
      MonitorOutput out = sc.at(1e-3 * ms, in);
      in = out.detection.in_collision;
      Event e;
      e.id = 1;
      out.event = in ? &e : nullptr;
      out.detection.escalated = ms == escalate_ms;
      if (classes && ms == classify_ms) x.classify(1, *classes);
      log[ms] = x.update(sc.s, out);
    }
    return log;
  };
  const auto ignored = drive(&intended, 1200, 1500);
  for (const auto& [ms, c] : ignored) ASSERT_EQ(c.mode, Mode::kNominal) << ms;
  const auto ended = drive(&intended, 1200, 1000);  // reacting from 1 s, intended at 1.2 s
  EXPECT_EQ(ended.at(1100).state, State::kReacting);
  EXPECT_EQ(ended.at(1201).state, State::kRecovering);
  const auto switched = drive(&soft, 1200, 1000);
  EXPECT_EQ(switched.at(1100).state, State::kReacting);
  EXPECT_GT(switched.at(1250).dq_ref.norm(), 0.0);  // admittance: the reference follows τ_ext
  EXPECT_NEAR(switched.at(1250).t_start, 1.2, 1e-9);

  EXPECT_EQ(parseReactionRule("*:stop").strategy, ReactionStrategy::kStop);
  EXPECT_EQ(parseReactionRule("motion=static:compliance").motion, "static");
  for (const char* bad : {"intent=intended", "intent=maybe:none", "colour=red:stop",
                          "intent=intended,intent=accidental:none", "hardness:reflex", ":none"})
    EXPECT_THROW(parseReactionRule(bad), Error) << bad;
}

TEST(Reaction, UpdateAllocatesNothing) {
  ASSERT_TRUE(test::counterSeesAllocations());
  for (ReactionStrategy st : {ReactionStrategy::kStop, ReactionStrategy::kReflex,
                              ReactionStrategy::kCompliance, ReactionStrategy::kAdmittance}) {
    ReactionOptions o;
    o.strategy = st;
    Reaction r(iiwa(), o);
    Script sc(0.5, 0.8);
    bool in = false;
    size_t allocations = 0;
    {
      test::CountAllocations guard;
      for (int ms = 0; ms < 3000; ++ms) {
        const MonitorOutput& out = sc.at(1e-3 * ms, in);
        in = out.detection.in_collision;
        r.update(sc.s, out);
      }
      allocations = guard.count();
    }
    EXPECT_EQ(allocations, 0u) << toString(st);
  }
}

// Closed loop in the simulator: an empty hook leaves the simulation as it was, and reacting
// lowers what the contacts do to the robot (physics: the simulator's own contact forces).
double meanImpulse(const Recording& rec) {
  std::map<int, double> impulse;
  for (size_t i = 1; i < rec.truth.size(); ++i)
    if (rec.truth[i].event > 0 && rec.truth[i].has_force)
      impulse[rec.truth[i].event] +=
          rec.truth[i].force.norm() * (rec.samples[i].t - rec.samples[i - 1].t);
  double sum = 0.0;
  for (const auto& [e, v] : impulse) sum += v;
  return impulse.empty() ? 0.0 : sum / static_cast<double>(impulse.size());
}

TEST(ClosedLoop, AHookThatNeverCommandsChangesNothing) {
  SimulationOptions o;
  o.scenario = "hard_static";
  o.duration_s = 8.0;
  o.seed = 3;
  const Recording open = simulate(iiwa(), "iiwa14", o);
  o.react = [](const Sample&, const JointVector&) -> const ReactionCommand* { return nullptr; };
  const Recording hooked = simulate(iiwa(), "iiwa14", o);
  ASSERT_EQ(open.samples.size(), hooked.samples.size());
  for (size_t i = 0; i < open.samples.size(); ++i) {
    ASSERT_EQ(open.samples[i].tau, hooked.samples[i].tau) << i;
    ASSERT_EQ(open.samples[i].q, hooked.samples[i].q) << i;
  }
}

TEST(ClosedLoop, TheReflexCutsTheForceTimeIntegralOfStaticContacts) {
  SimulationOptions o;
  o.scenario = "hard_static";
  o.duration_s = 40.0;
  o.seed = 11;
  const Recording open = simulate(iiwa(), "iiwa14", o);
  CollisionMonitor monitor(iiwa());
  ReactionOptions ro;
  ro.strategy = ReactionStrategy::kReflex;
  Reaction reaction(iiwa(), ro);
  int commands = 0;
  o.react = [&](const Sample& s, const JointVector& q_cmd) -> const ReactionCommand* {
    const ReactionCommand& c = reaction.update(s, monitor.update(s), &q_cmd);
    commands += c.mode != Mode::kNominal;
    return &c;
  };
  const Recording closed = simulate(iiwa(), "iiwa14", o);
  EXPECT_GT(commands, 0);
  const double before = meanImpulse(open), after = meanImpulse(closed);
  EXPECT_GT(before, 1.0);
  EXPECT_LT(after, 0.5 * before) << "mean impulse " << before << " -> " << after << " N*s";
}

}  // namespace
}  // namespace proprio
