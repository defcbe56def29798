// The simulator against physics and the recording contract.
#include "proprio/sim/simulator.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "proprio/core/dynamics.h"
#include "proprio/core/error.h"
#include "proprio/core/offline.h"
#include "proprio/core/skeleton.h"
#include "proprio/core/validate.h"
#include "proprio/train/evaluation.h"
#include "support/helpers.h"

namespace proprio {
namespace {
namespace fs = std::filesystem;

// Half the deepest penetration of a contact in the scene, m: the soft pusher's contact
// (solref 0.03 s) sinks up to about 3 cm into a link under 150 N, and MuJoCo applies the force
// at mid-penetration while the label sits on the link's surface.
constexpr double kPenetration = 0.02;

const RobotModel& iiwa() {
  static const RobotModel m = RobotModel::load("iiwa14");
  return m;
}

// An exact simulated robot: no model error, ideal sensors.
SimulationOptions idealSensors(const std::string& scenario, double seconds, std::uint64_t seed) {
  SimulationOptions o;
  o.scenario = scenario;
  o.duration_s = seconds;
  o.seed = seed;
  o.torque_noise = o.torque_offset = o.ripple_amplitude = 0.0;
  o.velocity_noise = 0.0;
  o.encoder_bits = 48;
  o.mass_error = o.com_error_m = 0.0;
  return o;
}

int eventCount(const Recording& r) {
  int n = 0;
  for (const auto& t : r.truth) n = std::max(n, t.event);
  return n;
}

// Per labelled event: its hardness label, the peak of its labelled force and the force's
// 10-90 % rise time, s.
struct EventForce {
  std::string hardness;
  double peak = 0.0, rise = 0.0;
};
std::map<int, EventForce> eventForces(const Recording& rec) {
  std::map<int, std::vector<std::pair<double, double>>> force;  // event -> (t, |F|)
  std::map<int, EventForce> out;
  for (size_t i = 0; i < rec.truth.size(); ++i) {
    const TruthSample& t = rec.truth[i];
    if (t.event <= 0) continue;
    force[t.event].push_back({rec.samples[i].t, t.force.norm()});
    out[t.event].hardness = t.hardness;
  }
  for (const auto& [id, f] : force) {
    double peak = 0.0;
    for (const auto& [t, F] : f) peak = std::max(peak, F);
    double t10 = -1.0, t90 = -1.0;
    for (const auto& [t, F] : f) {
      if (t10 < 0.0 && F >= 0.1 * peak) t10 = t;
      if (t90 < 0.0 && F >= 0.9 * peak) t90 = t;
    }
    out[id].peak = peak;
    out[id].rise = t90 - t10;
  }
  return out;
}

// The torque the sensors read is what moves the links with the contact forces: on every
// sample, M q̈ + C q̇ + g − τ = Σ J(p)ᵀ F with q̈ from the next sample's velocity (MuJoCo's
// semi-implicit Euler step), the dynamics from our nominal model and the contact from the
// ground-truth labels. Away from contacts the balance is zero.
// The force pushes (a force at a body-fixed point, no MuJoCo contact) obey the same balance,
// to a millimetre: their point is where the force acts, the label put onto the nearest capsule
// surface (where capsules of a link overlap, a millimetre away).
class TorqueBalance : public ::testing::TestWithParam<std::pair<const char*, double>> {};

TEST_P(TorqueBalance, MeasuredTorqueMinusModelTorqueIsJacobianTransposeForce) {
  const auto [scenario, tolerance] = GetParam();
  const Recording rec = simulate(iiwa(), "iiwa14", idealSensors(scenario, 30.0, 3));
  ASSERT_GE(eventCount(rec), 3);
  Dynamics dyn(iiwa());
  PointJacobian J;
  const double dt = 1.0 / rec.meta.rate_hz;
  double worst_free = 0.0, worst_rel = 0.0;  // worst_rel: N·m per N of force
  int checked = 0, several = 0;
  for (size_t i = 0; i + 1 < rec.samples.size(); ++i) {
    const Sample& s = rec.samples[i];
    const TruthSample& t = rec.truth[i];
    dyn.update(s.q, s.dq);
    const JointVector ddq = (rec.samples[i + 1].dq - s.dq) / dt;
    const JointVector residual = dyn.massMatrix() * ddq + dyn.bias() - s.tau;
    if (!t.contact) {
      // A sample just before a contact already carries the first contact impulse of the step.
      if (i + 1 < rec.truth.size() && !rec.truth[i + 1].contact)
        worst_free = std::max(worst_free, residual.cwiseAbs().maxCoeff());
      continue;
    }
    // Every contact labelled (several where the recording labels them: two_push, post_push).
    if (t.n_contacts != 1 + static_cast<int>(t.further.size()) || t.force.norm() < 5.0) continue;
    dyn.pointJacobianWorld(t.link, t.point, J);
    JointVector jtf = J.transpose() * t.force;
    double force = t.force.norm();
    for (const ContactLabel& c : t.further) {
      dyn.pointJacobianWorld(c.link, c.point, J);
      jtf += J.transpose() * c.force;
      force += c.force.norm();
    }
    worst_rel = std::max(worst_rel, (residual - jtf).cwiseAbs().maxCoeff() / force);
    ++checked;
    several += t.further.empty() ? 0 : 1;
  }
  EXPECT_GT(checked, 100);
  if (std::string(scenario) == "two_push" || std::string(scenario) == "post_push")
    EXPECT_GT(several, 1000);
  EXPECT_LT(worst_free, 1e-6);
  // The labelled point is on the link's surface; MuJoCo applies the force mid-penetration. A
  // revolute joint's torque changes by at most |F| · offset, so the largest error per newton is
  // the largest offset: under kPenetration.
  EXPECT_LT(worst_rel, tolerance);
}

INSTANTIATE_TEST_SUITE_P(Simulator, TorqueBalance,
                         ::testing::Values(std::make_pair("soft_dynamic", kPenetration),
                                           std::make_pair("force_push", 1e-3),
                                           std::make_pair("two_push", 1e-3),
                                           std::make_pair("post_push", kPenetration)),
                         [](const auto& info) { return std::string(info.param.first); });

// Two contacts at once (DATASET.md §4), two pushes or a post and a push: each episode holds two
// contacts on two links together for a while, each with its id (1 the contact that began first)
// kept when their forces cross, the stronger in the main columns; the recording passes the
// validator and loads back the same.
class SeveralContacts : public ::testing::TestWithParam<const char*> {};

TEST_P(SeveralContacts, BothAreLabelledWithTheirIds) {
  const Recording rec = simulate(iiwa(), "iiwa14", idealSensors(GetParam(), 60.0, 4));
  const bool post = std::string(GetParam()) == "post_push";
  ASSERT_GT(eventCount(rec), 5);
  struct Seen {
    std::set<int> links_of_1, links_of_2;
    double together_s = 0.0;
  };
  std::map<int, Seen> seen;
  const double dt = 1.0 / rec.meta.rate_hz;
  for (const TruthSample& t : rec.truth) {
    if (!t.contact) continue;
    Seen& s = seen[t.event];
    ASSERT_TRUE(t.contact_id == 1 || t.contact_id == 2) << t.contact_id;
    (t.contact_id == 1 ? s.links_of_1 : s.links_of_2).insert(t.link);
    if (t.further.empty()) continue;
    ASSERT_EQ(t.further.size(), 1u);
    const ContactLabel& c = t.further[0];
    EXPECT_EQ(c.id, 3 - t.contact_id);
    EXPECT_NE(c.link, t.link);
    EXPECT_LE(c.force.norm(), t.force.norm() + 1e-9);
    (c.id == 1 ? s.links_of_1 : s.links_of_2).insert(c.link);
    s.together_s += dt;
  }
  // A post's contact can end before the push begins (the arm slides off it): then they are two
  // events, and the post's is held together with the push in most episodes, not all.
  int both = 0, held_together = 0;
  for (const auto& [event, s] : seen) {
    if (s.links_of_1.empty()) {
      EXPECT_TRUE(post) << "event " << event;
      continue;
    }
    // One link per push: its id follows it whichever is stronger. A post may press on adjacent
    // links where they meet at a joint (on the iiwa's short wrist links, on three in turn).
    const int span = *s.links_of_1.rbegin() - *s.links_of_1.begin() + 1;
    if (post) {
      EXPECT_EQ(static_cast<size_t>(span), s.links_of_1.size()) << "event " << event;
    } else {
      EXPECT_EQ(s.links_of_1.size(), 1u) << "event " << event;
    }
    EXPECT_LE(s.links_of_2.size(), 1u) << "event " << event;
    if (s.links_of_2.empty()) continue;  // the second push can be cut by the recording's end
    EXPECT_EQ(s.links_of_1.count(*s.links_of_2.begin()), 0u) << "event " << event;
    ++both;
    held_together += s.together_s >= 0.5 ? 1 : 0;
    if (!post) EXPECT_GE(s.together_s, 0.5) << "event " << event;
  }
  EXPECT_GE(both, 5);
  EXPECT_GE(2 * held_together, both);
  const fs::path dir = fs::temp_directory_path() /
                       ("proprio_" + std::string(GetParam()) + "_" + std::to_string(::getpid()));
  rec.save(dir.string());
  const ValidationReport report = validateRecording(dir.string());
  EXPECT_TRUE(report.violations.empty()) << report.violations[0];
  const Recording back = Recording::load(dir.string());
  for (size_t i = 0; i < rec.truth.size(); ++i) {
    ASSERT_EQ(back.truth[i].further.size(), rec.truth[i].further.size()) << i;
    ASSERT_EQ(back.truth[i].contact_id, rec.truth[i].contact_id) << i;
    for (size_t k = 0; k < rec.truth[i].further.size(); ++k)
      ASSERT_EQ(back.truth[i].further[k].force, rec.truth[i].further[k].force) << i;
  }
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Simulator, SeveralContacts, ::testing::Values("two_push", "post_push"),
                         [](const auto& info) { return std::string(info.param); });

// A force push is labelled hard when its force rises 10-90 % in under 40 ms, soft otherwise: the
// label is the physical quantity, measured here on the labelled force.
TEST(Simulator, ForcePushesAreHardOrSoftByTheirRiseTime) {
  const Recording rec = simulate(iiwa(), "iiwa14", idealSensors("force_push", 120.0, 8));
  int hard = 0, soft = 0;
  for (const auto& [id, e] : eventForces(rec)) {
    EXPECT_EQ(e.hardness, e.rise < 0.04 ? "hard" : "soft") << "event " << id << " rise " << e.rise;
    (e.hardness == "hard" ? hard : soft) += 1;
  }
  EXPECT_GE(hard, 5);
  EXPECT_GE(soft, 5);
}

// With the default sensors (noise, offset, ripple) the same balance holds within the sensor's
// own errors, during a sustained push.
TEST(Simulator, StaticPushMatchesWithinSensorNoise) {
  SimulationOptions o = idealSensors("static_load", 40.0, 5);
  o.torque_noise = 0.05;
  o.torque_offset = 0.1;
  o.ripple_amplitude = 0.05;
  const Recording rec = simulate(iiwa(), "iiwa14", o);
  Dynamics dyn(iiwa());
  PointJacobian J;
  const double dt = 1.0 / rec.meta.rate_hz;
  const double bound = o.torque_offset + o.ripple_amplitude + 5.0 * o.torque_noise;
  int checked = 0, outside = 0;
  for (size_t i = 0; i + 1 < rec.samples.size(); ++i) {
    const TruthSample& t = rec.truth[i];
    if (!t.contact || t.n_contacts != 1 || t.force.norm() < 20.0) continue;
    const Sample& s = rec.samples[i];
    dyn.update(s.q, s.dq);
    const JointVector ddq = (rec.samples[i + 1].dq - s.dq) / dt;
    dyn.pointJacobianWorld(t.link, t.point, J);
    const JointVector err = dyn.massMatrix() * ddq + dyn.bias() - s.tau - J.transpose() * t.force;
    // On top of the sensor errors, the point offset: the label is on the surface, MuJoCo applies
    // the force mid-penetration; a revolute joint's torque moves by at most |F| per metre.
    const JointVector allowed = JointVector::Constant(7, bound + kPenetration * t.force.norm());
    if ((err.cwiseAbs().array() > allowed.array()).any()) {
      ++outside;
      if (outside < 4)
        ADD_FAILURE() << "t=" << rec.samples[i].t << " link " << t.link << " |F| " << t.force.norm()
                      << "\n err " << err.transpose() << "\n allowed " << allowed.transpose();
    }
    ++checked;
  }
  ASSERT_GT(checked, 1000);
  EXPECT_EQ(outside, 0);
}

TEST(Simulator, ContactPointsLieOnTheRobotsSurface) {
  const Recording rec = simulate(iiwa(), "iiwa14", idealSensors("mixed", 40.0, 7));
  ASSERT_GT(eventCount(rec), 3);
  // The robot's collision geoms, from MuJoCo's own geometry of the nominal model.
  const mjModel* m = iiwa().mj();
  mjData* d = mj_makeData(m);
  double worst = 0.0;
  int checked = 0;
  for (size_t i = 0; i < rec.samples.size(); i += 5) {
    const TruthSample& t = rec.truth[i];
    if (!t.contact || t.n_contacts != 1) continue;
    for (int j = 0; j < 7; ++j) d->qpos[j] = rec.samples[i].q[j];
    mj_kinematics(m, d);
    double best = 1e9;
    for (int g = 0; g < m->ngeom; ++g) {
      if (m->geom_bodyid[g] != iiwa().linkBody(t.link) || m->geom_type[g] != mjGEOM_CAPSULE)
        continue;
      const Eigen::Vector3d c(d->geom_xpos + 3 * g);
      const Eigen::Vector3d axis(d->geom_xmat[9 * g + 2], d->geom_xmat[9 * g + 5],
                                 d->geom_xmat[9 * g + 8]);
      const double h = m->geom_size[3 * g + 1], r = m->geom_size[3 * g];
      const double u = std::clamp((t.point - c).dot(axis), -h, h);
      best = std::min(best, std::abs((t.point - (c + u * axis)).norm() - r));
    }
    worst = std::max(worst, best);
    ++checked;
  }
  mj_deleteData(d);
  EXPECT_GT(checked, 50);
  EXPECT_LT(worst, 1e-3);  // within a millimetre of the capsule surface
}

// Moving objects strike: they reach the link at their approach speed, and a rigid object's
// stiff contact turns that into a sharp rise of force, a soft pusher's into a slow one. (When
// both arrived at rest and pressed over the same time, both rose in about 70 ms.)
TEST(Simulator, HardObjectsStrikeSharplySoftPushersPressSlowly) {
  const Recording rec = simulate(iiwa(), "iiwa14", idealSensors("mixed", 120.0, 5));
  std::map<std::string, std::vector<double>> rise;
  for (const auto& [id, e] : eventForces(rec))
    if (e.peak >= 5.0) rise[e.hardness].push_back(e.rise);
  ASSERT_GE(rise["hard"].size(), 5u);
  ASSERT_GE(rise["soft"].size(), 5u);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double hard = median(rise["hard"]), soft = median(rise["soft"]);
  EXPECT_LT(hard, 0.04) << "hard objects' median rise, s";
  EXPECT_GT(soft, 3.0 * hard) << "soft pushers' median rise " << soft << " s against " << hard;
}

// Every robot moves: a pair of capsules that is close at home in every pose (the Panda's wrist)
// held the planner at home for ever; each joint now travels over a recording, and the Panda's
// posts are met.
TEST(Simulator, EveryBuiltInRobotMoves) {
  for (const char* name : {"iiwa14", "panda"}) {
    SCOPED_TRACE(name);
    const RobotModel model = RobotModel::load(name);
    SimulationOptions o;
    o.scenario = "hard_static";
    o.duration_s = 60.0;
    o.seed = 3;
    o.output_rate_hz = 100.0;
    const Recording rec = simulate(model, name, o);
    JointVector lo = rec.samples.front().q, hi = lo;
    for (const Sample& s : rec.samples) {
      lo = lo.cwiseMin(s.q);
      hi = hi.cwiseMax(s.q);
    }
    for (int j = 0; j < model.dof(); ++j) EXPECT_GT(hi[j] - lo[j], 0.5) << "joint " << j + 1;
    EXPECT_GT(eventCount(rec), 3);
  }
}

// --randomize: the same seed draws the same robot, sensors and contacts, another seed others,
// every value inside its documented range, and the options carry what was drawn.
TEST(Randomize, DrawsEveryParameterInItsRangeFromTheSeed) {
  const SimulationOptions base;
  Randomization a, b, c;
  const SimulationOptions oa = randomize(base, 11, &a);
  randomize(base, 11, &b);
  randomize(base, 12, &c);
  ASSERT_EQ(a, b);
  EXPECT_NE(a, c);
  const std::map<std::string, std::pair<double, double>> range = {
      {"mass_error", {0.0, 0.08}},
      {"com_error_m", {0.0, 0.008}},
      {"payload_kg", {0.0, 1.0}},
      {"torque_noise", {0.01, 0.15}},
      {"torque_offset", {0.0, 0.3}},
      {"ripple_amplitude", {0.0, 0.1}},
      {"velocity_noise", {0.0005, 0.005}},
      {"robot_estimate_cutoff_hz", {10.0, 40.0}},
      {"robot_estimate_noise", {0.01, 0.1}},
      {"stiffness", {100.0, 400.0}},
      {"damping_ratio", {0.5, 1.0}},
      {"speed_scale", {0.2, 0.5}},
      {"contact_timeconst_scale", {0.5, 2.0}},
      {"approach_speed_scale", {0.5, 1.5}},
      {"force_scale", {0.6, 1.3}},
      {"touch_wander_scale", {0.6, 1.4}},
      {"robot_seed", {11.0, 11.0}}};
  ASSERT_EQ(a.size(), range.size());
  for (const auto& [name, value] : a) {
    ASSERT_TRUE(range.count(name)) << name;
    EXPECT_GE(value, range.at(name).first) << name;
    EXPECT_LE(value, range.at(name).second) << name;
  }
  EXPECT_EQ(oa.stiffness, a[9].second);
  EXPECT_EQ(oa.robot_seed, 11u);
  EXPECT_EQ(oa.scenario, base.scenario);  // the scenario and the run are the caller's
}

// The contact options act on the physics.
// A smaller force scale gives soft pushers (whose force is their spring times its depth)
// smaller forces; faster objects' strikes rise faster.
TEST(Randomize, ForceAndSpeedScaleTheContacts) {
  // Median over the events of the peak force and of its 10-90 % rise time.
  auto medians = [](const char* scenario, double speed, double force) {
    SimulationOptions o = idealSensors(scenario, 90.0, 7);
    o.approach_speed_scale = speed;
    o.force_scale = force;
    const Recording rec = simulate(iiwa(), "iiwa14", o);
    std::vector<double> peaks, rises;
    for (const auto& [id, e] : eventForces(rec)) {
      if (e.peak < 5.0) continue;
      peaks.push_back(e.peak);
      rises.push_back(e.rise);
    }
    auto median = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      return v.empty() ? 0.0 : v[v.size() / 2];
    };
    return std::make_pair(median(peaks), median(rises));
  };
  const auto nominal = medians("soft_dynamic", 1.0, 1.0);
  const auto gentle = medians("soft_dynamic", 1.0, 0.5);
  ASSERT_GT(nominal.first, 10.0);
  EXPECT_LT(gentle.first, 0.8 * nominal.first)
      << "median peak force " << gentle.first << " against " << nominal.first;
  const auto slow = medians("hard_dynamic", 0.5, 1.0);
  const auto fast = medians("hard_dynamic", 1.5, 1.0);
  EXPECT_LT(fast.second, slow.second)
      << "median strike rise " << fast.second << " s against " << slow.second;
}

// A strike that bounces off between two output instants is a collision the arm feels, and is
// labelled: seed 9's first hard object strikes link 6 for 3 ms at 96-123 N (t = 9.824-9.826 s),
// between the 100 Hz instants, whose labels show at most a touch without force. The labels used
// to drop it as a graze, and the detector's event on it counted as a false alarm.
TEST(Simulator, StrikesBetweenOutputInstantsAreLabelled) {
  SimulationOptions o;
  o.scenario = "hard_dynamic";
  o.duration_s = 12.0;
  o.seed = 9;
  o.output_rate_hz = 100.0;
  const Recording rec = simulate(iiwa(), "iiwa14", o);
  bool strike = false;
  for (size_t i = 0; i < rec.samples.size(); ++i)
    if (std::abs(rec.samples[i].t - 9.83) < 1e-6)
      strike = rec.truth[i].contact && rec.truth[i].event > 0 && rec.truth[i].link == 6;
  EXPECT_TRUE(strike) << "the strike at t = 9.83 s is not labelled";
  const OfflineResult det = runOffline(iiwa(), rec, OfflineOptions{});
  const DetectionMetrics m = evaluateDetection(rec, det.events, det.in_collision);
  EXPECT_GE(m.truth_events, 2);
  EXPECT_EQ(m.false_alarms, 0) << "a detection away from every labelled contact";
}

TEST(Simulator, RecordingsPassTheValidatorAndEventsAreWellFormed) {
  const fs::path dir = fs::temp_directory_path() / ("proprio_sim_" + std::to_string(::getpid()));
  for (const std::string& scenario : scenarioNames()) {
    const Recording rec = simulate(iiwa(), "iiwa14", idealSensors(scenario, 25.0, 11));
    rec.save(dir.string());
    const ValidationReport r = validateRecording(dir.string());
    EXPECT_TRUE(r.violations.empty())
        << scenario << ": " << (r.violations.empty() ? "" : r.violations[0]);
    if (scenario == "free")
      EXPECT_EQ(r.events, 0);
    else
      EXPECT_GT(r.events, 1) << scenario;
    // Each event: one label set, the scenario's.
    for (const auto& t : rec.truth) {
      if (!t.contact) continue;
      if (scenario == "guided" || scenario == "touch")
        EXPECT_EQ(t.intent, "intended");
      else
        EXPECT_EQ(t.intent, "accidental");
      if (scenario == "hard_static") EXPECT_EQ(t.hardness + t.motion, "hardstatic");
      if (scenario == "soft_dynamic") EXPECT_EQ(t.hardness + t.motion, "softdynamic");
      if (scenario == "touch") EXPECT_EQ(t.hardness + t.motion, "softstatic");
    }
  }
  fs::remove_all(dir);
}

TEST(Simulator, FreeMotionStaysInsideTheLimitsWithoutSelfCollision) {
  const Recording rec = simulate(iiwa(), "iiwa14", idealSensors("free", 120.0, 13));
  const RobotModel& m = iiwa();
  // Self-collision by MuJoCo's own collision detection on the nominal model: geom pairs of
  // links at least two apart that are not already touching at the home pose.
  const mjModel* mm = m.mj();
  mjData* d = mj_makeData(mm);
  auto linkOf = [&](int g) {
    for (int k = 1; k <= m.dof(); ++k)
      if (mm->geom_bodyid[g] == m.linkBody(k)) return k;
    return 0;
  };
  auto touching = [&](const JointVector& q) {
    std::set<std::pair<int, int>> pairs;
    for (int j = 0; j < m.dof(); ++j) d->qpos[j] = q[j];
    mj_forward(mm, d);
    for (int c = 0; c < d->ncon; ++c) {
      const int a = linkOf(d->contact[c].geom1), b = linkOf(d->contact[c].geom2);
      if (std::abs(a - b) >= 2) pairs.insert({d->contact[c].geom1, d->contact[c].geom2});
    }
    return pairs;
  };
  const auto at_home = touching(rec.samples.front().q);
  double travelled = 0.0;
  for (size_t i = 0; i < rec.samples.size(); i += 10) {
    const Sample& s = rec.samples[i];
    for (int j = 0; j < m.dof(); ++j) {
      ASSERT_GE(s.q[j], m.positionLower()[j]) << "joint " << j + 1 << " t=" << s.t;
      ASSERT_LE(s.q[j], m.positionUpper()[j]) << "joint " << j + 1 << " t=" << s.t;
      ASSERT_LE(std::abs(s.dq[j]), m.velocityLimit()[j]) << "joint " << j + 1 << " t=" << s.t;
      ASSERT_LE(std::abs(s.tau[j]), m.torqueLimit()[j]);
    }
    for (const auto& p : touching(s.q))
      ASSERT_TRUE(at_home.count(p)) << "self-collision at t=" << s.t;
    if (i >= 10) travelled += (s.q - rec.samples[i - 10].q).norm();
  }
  mj_deleteData(d);
  EXPECT_GT(travelled, 20.0);  // it really moved (rad, summed over joints)
  std::set<long long> trajectories(rec.traj.begin(), rec.traj.end());
  EXPECT_GT(trajectories.size(), 3u);
}

// An arm the simulator was not written for, from its URDF alone (Kinova's Gen3, light wrist
// links): at 1 kHz physics the default impedance law would diverge at some poses, and the
// simulator divides its step there; the arm moves inside its limits.
TEST(Simulator, AnArmFromItsUrdfWithTheStepItsImpedanceNeedsOrARefusal) {
  // The Gen3's light wrist and its aligned axes: at 1 kHz the default law diverges at home and
  // wherever joint axes line up (it spun at 20–30 rad/s before the step was divided there).
  const std::string urdf = test::dataFile("gen3/gen3.urdf");
  const RobotModel gen3 = RobotModel::load(urdf);
  SimulationOptions o;
  o.scenario = "free";
  o.duration_s = 20.0;
  o.seed = 4;
  const Recording rec = simulate(gen3, urdf, o);
  JointVector lo = rec.samples.front().q, hi = lo;
  for (const Sample& s : rec.samples) {
    for (int j = 0; j < gen3.dof(); ++j)
      ASSERT_LE(std::abs(s.dq[j]), gen3.velocityLimit()[j]) << "joint " << j + 1 << " t=" << s.t;
    lo = lo.cwiseMin(s.q);
    hi = hi.cwiseMax(s.q);
  }
  EXPECT_GT((hi - lo).minCoeff(), 0.1);  // every joint moved
  EXPECT_NE(rec.meta.notes.find("substeps on"), std::string::npos) << rec.meta.notes;
  // An arm whose law is stable at 1 kHz is simulated as before, undivided.
  const Recording iiwa_rec = simulate(iiwa(), "iiwa14", idealSensors("free", 2.0, 4));
  EXPECT_EQ(iiwa_rec.meta.notes.find("substeps"), std::string::npos) << iiwa_rec.meta.notes;
  // A law no division of the step makes stable is refused, not written.
  o.stiffness = 1e6;
  o.duration_s = 1.0;
  try {
    simulate(gen3, urdf, o);
    ADD_FAILURE() << "no refusal at 1e6 N*m/rad";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("diverges on this arm's inertia"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("even with 64 physics steps"), std::string::npos)
        << e.what();
  }
}

TEST(Simulator, SameSeedSameRecordingAndOptionsAreChecked) {
  const auto a = simulate(iiwa(), "iiwa14", idealSensors("hard_dynamic", 8.0, 21));
  const auto b = simulate(iiwa(), "iiwa14", idealSensors("hard_dynamic", 8.0, 21));
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (size_t i = 0; i < a.samples.size(); ++i) {
    ASSERT_EQ(a.samples[i].q, b.samples[i].q);
    ASSERT_EQ(a.samples[i].tau, b.samples[i].tau);
    ASSERT_EQ(a.truth[i].event, b.truth[i].event);
  }
  SimulationOptions bad;
  bad.scenario = "earthquake";
  EXPECT_THROW(simulate(iiwa(), "iiwa14", bad), Error);
  bad = SimulationOptions{};
  bad.output_rate_hz = 300.0;  // does not divide 1 kHz
  EXPECT_THROW(simulate(iiwa(), "iiwa14", bad), Error);
}

TEST(Simulator, OutputAtOneHundredHertzAndThePanda) {
  SimulationOptions o = idealSensors("mixed", 20.0, 2);
  o.output_rate_hz = 100.0;
  const RobotModel panda = RobotModel::load("panda");
  const Recording rec = simulate(panda, "panda", o);
  EXPECT_EQ(rec.samples.size(), 2000u);
  EXPECT_NEAR(rec.samples[1].t - rec.samples[0].t, 0.01, 1e-12);
  EXPECT_GT(eventCount(rec), 1);
}

}  // namespace
}  // namespace proprio
