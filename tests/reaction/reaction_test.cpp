#include "proprio/reaction.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "proprio/error.h"
#include "proprio/simulator.h"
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
