// proprio_node in a real ROS system: a private roscore, the node from its launch file, a
// simulated recording with collisions played into it through topics. Its events must be the
// ones the core library finds offline on the same messages, at the right links and times, and
// it must keep running through what real systems do to a stream, logging each case once.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>
#include <random>

#include "proprio/core/calibration.h"
#include "proprio/core/dynamics.h"
#include "proprio/core/live_input.h"
#include "proprio/core/monitor.h"
#include "proprio/core/reaction.h"
#include "proprio/localization/event_localizer.h"
#include "proprio/sim/simulator.h"
#include "ros_harness.h"
#include "support/helpers.h"

namespace proprio {
namespace {

namespace fs = std::filesystem;
using rostest::Message;

// One directory per test process: CTest runs the tests of this file in parallel processes,
// each with its own roscore.
const std::string kWork =
    (fs::temp_directory_path() / ("proprio_ros_node_test_" + std::to_string(::getpid()))).string();

using rostest::Expected;
using rostest::messagesOf;
using rostest::restingStates;
using rostest::runOffline;

std::vector<proprio_msgs::CollisionEvent> endedOf(
    const std::vector<proprio_msgs::CollisionEvent>& v) {
  std::vector<proprio_msgs::CollisionEvent> out;
  for (const auto& e : v)
    if (e.phase == e.ENDED) out.push_back(e);
  return out;
}

void expectSameEvents(const Expected& x, const std::vector<proprio_msgs::CollisionEvent>& got) {
  const auto ended = endedOf(got);
  ASSERT_EQ(ended.size(), x.ended.size());
  for (size_t i = 0; i < ended.size(); ++i) {
    EXPECT_EQ(static_cast<int>(ended[i].id), x.ended[i].id) << i;
    EXPECT_EQ(static_cast<int>(ended[i].link), x.ended[i].link) << i;
    EXPECT_NEAR(ended[i].t_start, x.ended[i].t_start, 1e-9) << i;
    EXPECT_NEAR(ended[i].t_end, x.ended[i].t_end, 1e-9) << i;
    // Its rise, as the library measures it on the same stream.
    ASSERT_EQ(static_cast<bool>(ended[i].has_rise), std::isfinite(x.ended[i].rise)) << i;
    if (ended[i].has_rise) EXPECT_NEAR(ended[i].rise, x.ended[i].rise, 1e-9) << i;
    // Its point, as the library localizes it on the same stream.
    ASSERT_EQ(static_cast<bool>(ended[i].has_point), std::isfinite(x.ended[i].point.x())) << i;
    if (ended[i].has_point) {
      const Eigen::Vector3d p(ended[i].point.x, ended[i].point.y, ended[i].point.z);
      EXPECT_LT((p - x.ended[i].point).norm(), 1e-9) << i;
    }
    // And its spread.
    ASSERT_EQ(static_cast<bool>(ended[i].has_point_sd), std::isfinite(x.ended[i].point_sd)) << i;
    if (ended[i].has_point_sd) EXPECT_NEAR(ended[i].point_sd, x.ended[i].point_sd, 1e-12) << i;
  }
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

size_t countOf(const std::string& text, const std::string& needle) {
  size_t n = 0;
  for (size_t p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1)) ++n;
  return n;
}

class RosNode : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(kWork);
    master_ = new rostest::RosMaster(kWork);
  }
  static void TearDownTestSuite() {
    delete master_;
    master_ = nullptr;
  }
  static Recording recording() {
    SimulationOptions so;
    so.scenario = "mixed";
    so.duration_s = 12.0;
    so.seed = 3;  // two collisions the threshold detector finds
    return simulate(model_, "iiwa14", so);
  }
  static rostest::RosMaster* master_;
  static const RobotModel model_;
};
rostest::RosMaster* RosNode::master_ = nullptr;
const RobotModel RosNode::model_ = RobotModel::load("iiwa14");

TEST_F(RosNode, EventsMatchTheLibraryAndTheTruth) {
  const std::string log = kWork + "/node_clean.log";
  auto node = rostest::launchNode("iiwa14.launch", {"joint_states:=/test/joint_states"}, log);
  rostest::NodeClient client("/proprio", "/test/joint_states");
  ASSERT_TRUE(client.waitConnected(60.0)) << node->log();

  const Recording rec = recording();
  const std::vector<Message> msgs = messagesOf(model_, rec);
  const Expected x = runOffline(model_, msgs);
  ASSERT_GE(x.ended.size(), 2u) << "the recording should have collisions";
  client.play(msgs, 2.0);
  ASSERT_TRUE(client.waitStates(x.states, 30.0)) << client.stateCount() << " of " << x.states;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(client.stateCount(), x.states);
  const auto events = client.events();
  expectSameEvents(x, events);

  // Against the ground truth: each event is a labelled contact, found within 100 ms of its
  // onset, and carries a point and a force.
  for (const auto& e : endedOf(events)) {
    const double t0 = e.t_start - 1000.0;
    bool touching = false, prompt = false;
    for (size_t i = 0; i < rec.samples.size(); ++i) {
      if (!rec.truth[i].contact) continue;
      if (rec.samples[i].t >= t0 - 0.1 && rec.samples[i].t <= e.t_end - 1000.0) touching = true;
      if (rec.samples[i].t <= t0 && rec.samples[i].t >= t0 - 0.1) prompt = true;
    }
    EXPECT_TRUE(touching && prompt) << "event " << e.id << " at " << t0 << " s";
    EXPECT_TRUE(e.has_point && e.has_force) << e.json;
    EXPECT_NE(e.json.find("\"method\":\"threshold+surface\""), std::string::npos) << e.json;
    // The typed link set is the JSON's: the links holding 0.9 of the probabilities.
    EXPECT_FALSE(e.link_set.empty()) << e.json;
    std::string set = "\"link_set\":[";
    for (size_t k = 0; k < e.link_set.size(); ++k)
      set += (k ? "," : "") + std::to_string(e.link_set[k]);
    EXPECT_NE(e.json.find(set + "]"), std::string::npos) << e.json;
    // The shipped set's hardness, said to be the model's.
    if (!e.hardness.empty()) {
      EXPECT_NE(e.json.find("\"hardness_from\":\"model\""), std::string::npos) << e.json;
      EXPECT_EQ(e.hardness_from, "model") << e.json;
    } else {
      EXPECT_EQ(e.hardness_from, "") << e.json;
    }
  }
  // With the shipped set's hardness model the rise never stands in for it, not even before the
  // model's class comes (the reaction would switch when it did).
  for (const auto& e : events)
    EXPECT_EQ(e.json.find("\"hardness_from\":\"rise\""), std::string::npos) << e.json;
  // Every event starts, updates while it lasts, and ends, in that order.
  std::map<uint32_t, std::vector<uint8_t>> phases;
  for (const auto& e : events) phases[e.id].push_back(e.phase);
  for (const auto& [id, p] : phases) {
    EXPECT_EQ(p.front(), proprio_msgs::CollisionEvent::STARTED) << id;
    EXPECT_EQ(std::count(p.begin(), p.end(), proprio_msgs::CollisionEvent::STARTED), 1) << id;
  }

  const auto states = client.states();
  std::vector<double> in_node;
  for (const auto& s : states) in_node.push_back(s.latency_us);
  std::printf(
      "latency (%zu messages at 2x real time): in node median %.1f us, p99 %.1f us; "
      "publish to receive median %.1f us, p99 %.1f us\n",
      states.size(), quantile(in_node, 0.5), quantile(in_node, 0.99),
      quantile(client.roundTripUs(), 0.5), quantile(client.roundTripUs(), 0.99));
  EXPECT_TRUE(node->running());
}

// Without learned models the hardness is the event's rise's (hard under 40 ms), as the library
// measures it on the same stream, and the node says so.
TEST_F(RosNode, HardnessFromTheRiseWithoutLearnedModels) {
  const std::string log = kWork + "/node_rise.log";
  auto node = rostest::launchNode(
      "iiwa14.launch",
      {"joint_states:=/test/joint_states", "node_name:=proprio_rise", "learned_models:=none"}, log);
  rostest::NodeClient client("/proprio_rise", "/test/joint_states");
  ASSERT_TRUE(client.waitConnected(60.0)) << node->log();
  const std::vector<Message> msgs = messagesOf(model_, recording());
  const Expected x = runOffline(model_, msgs);
  client.play(msgs, 2.0);
  ASSERT_TRUE(client.waitStates(x.states, 30.0)) << client.stateCount() << " of " << x.states;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto ended = endedOf(client.events());
  ASSERT_EQ(ended.size(), x.ended.size());
  int with_rise = 0;
  for (size_t i = 0; i < ended.size(); ++i) {
    if (!std::isfinite(x.ended[i].rise)) {
      EXPECT_EQ(ended[i].hardness, "") << ended[i].json;
      EXPECT_EQ(ended[i].hardness_from, "") << ended[i].json;
      continue;
    }
    ++with_rise;
    EXPECT_EQ(ended[i].hardness, x.ended[i].rise < 0.04 ? "hard" : "soft") << ended[i].json;
    EXPECT_NE(ended[i].json.find("\"hardness_from\":\"rise\""), std::string::npos) << ended[i].json;
    EXPECT_EQ(ended[i].hardness_from, "rise") << ended[i].json;
  }
  EXPECT_GT(with_rise, 0);
}

// ~reaction: one command per accepted sample, the library's (a stop from each event's detection,
// holding the pose it had then), with its in-node latency.
TEST_F(RosNode, PublishesTheReactionCommandOfTheLibrary) {
  const std::string log = kWork + "/node_reaction.log";
  auto node = rostest::launchNode("iiwa14.launch",
                                  {"node_name:=proprio_react", "joint_states:=/test/react_states",
                                   "reaction:=stop", "localizer:=none", "learned_models:=none"},
                                  log);
  rostest::NodeClient client("/proprio_react", "/test/react_states");
  ASSERT_TRUE(client.waitConnected(60.0)) << node->log();
  const Recording rec = recording();
  const std::vector<Message> msgs = messagesOf(model_, rec);
  // The expectation: the library over the same messages.
  LiveInput input(model_);
  CollisionMonitor monitor(model_);
  ReactionOptions ro;
  ro.strategy = ReactionStrategy::kStop;
  Reaction reaction(model_, ro);
  std::vector<std::pair<std::string, double>> expected;  // state and q_ref[0] per sample
  for (const Message& m : msgs) {
    const double t = static_cast<double>(std::llround((1000.0 + m.t) * 1e9)) / 1e9;
    if (!input.jointState(t, m.names, m.position, m.velocity, m.effort).accept) continue;
    const MonitorOutput& out = monitor.update(input.sample());
    if (out.status != Status::kOk && out.status != Status::kWarmingUp) continue;
    const ReactionCommand& c = reaction.update(input.sample(), out);
    expected.emplace_back(toString(c.state), c.q_ref[0]);
  }
  client.play(msgs, 2.0);
  ASSERT_TRUE(client.waitStates(expected.size(), 30.0)) << client.stateCount();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto got = client.reactions();
  ASSERT_EQ(got.size(), expected.size());
  size_t reacting = 0;
  std::vector<double> latency;
  for (size_t i = 0; i < got.size(); ++i) {
    ASSERT_EQ(got[i].state, expected[i].first) << i;
    ASSERT_EQ(got[i].position.size(), 7u);
    EXPECT_NEAR(got[i].position[0], expected[i].second, 1e-12) << i;
    reacting += got[i].state == "reacting";
    if (got[i].state != "idle") EXPECT_EQ(got[i].mode, "hold") << i;
    latency.push_back(got[i].latency_us);
  }
  EXPECT_GT(reacting, 0u);
  std::printf("reaction in node (%zu messages): latency median %.1f us, p99 %.1f us\n", got.size(),
              quantile(latency, 0.5), quantile(latency, 0.99));
  node->stop();
}

TEST_F(RosNode, SurvivesWhatRealSystemsDoToAStream) {
  const std::string log = kWork + "/node_bad.log";
  auto node = rostest::launchNode("iiwa14.launch", {"joint_states:=/test/bad_joint_states"}, log);
  rostest::NodeClient client("/proprio", "/test/bad_joint_states");
  ASSERT_TRUE(client.waitConnected(60.0)) << node->log();

  const Recording rec = recording();
  const std::vector<Message> clean = messagesOf(model_, rec);
  std::mt19937 rng(3);
  std::vector<Message> part1, part2;
  const size_t n = clean.size();
  bool swapped = false;
  for (size_t i = 0; i < n; ++i) {
    Message m = clean[i];
    if (i < n / 3) {
      // Shuffled order, a gripper joint among the arm's.
      std::vector<size_t> perm(7);
      for (size_t k = 0; k < 7; ++k) perm[k] = k;
      std::shuffle(perm.begin(), perm.end(), rng);
      Message s;
      s.t = m.t;
      s.names = {"gripper_finger"};
      s.position = {0.01};
      s.velocity = {0.0};
      s.effort = {0.0};
      for (size_t k : perm) {
        s.names.push_back(m.names[k]);
        s.position.push_back(m.position[k]);
        s.velocity.push_back(m.velocity[k]);
        s.effort.push_back(m.effort[k]);
      }
      m = s;
    } else if (i < 2 * n / 3) {
      m.velocity.clear();  // a driver without velocities
    }
    if (rng() % 20 == 0) continue;  // 5 % dropped
    if (i == n / 2) {
      Message bad = m;
      bad.effort[2] = NAN;
      part1.push_back(bad);
      Message short_msg = m;
      short_msg.effort.resize(3);
      part1.push_back(short_msg);
      part1.push_back(m);  // and the same stamp twice
    }
    if (i >= n / 2 + 100 && !swapped) {  // a message overtaken by the next one
      std::swap(m, part1.back());
      swapped = true;
    }
    // The publisher restarts at 2/3, after 0.5 s of silence.
    if (i >= 2 * n / 3 && i < 2 * n / 3 + 500) continue;
    (i < 2 * n / 3 ? part1 : part2).push_back(m);
  }
  client.play(part1, 2.0);
  Expected x1 = runOffline(model_, part1);
  ASSERT_TRUE(client.waitStates(x1.states, 30.0)) << client.stateCount() << " of " << x1.states;
  ASSERT_TRUE(client.restartPublisher(30.0));
  client.play(part2, 2.0);
  // Then the bag loops: time goes back to the start.
  client.play(clean, 2.0);

  std::vector<Message> all = part1;
  all.insert(all.end(), part2.begin(), part2.end());
  all.insert(all.end(), clean.begin(), clean.end());
  const Expected x = runOffline(model_, all);
  ASSERT_GE(x.ended.size(), 4u) << "the stream should have collisions";
  ASSERT_TRUE(client.waitStates(x.states, 30.0)) << client.stateCount() << " of " << x.states;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(client.stateCount(), x.states);
  expectSameEvents(x, client.events());
  // The loop replays the clean stream: its events are the clean stream's, ids going on (their
  // links are the library's over the whole stream, above: the noise the localizer measured
  // before the loop stays, as for the same robot it should).
  const Expected clean_x = runOffline(model_, clean);
  const auto ended = endedOf(client.events());
  ASSERT_GE(ended.size(), clean_x.ended.size());
  for (size_t i = 0; i < clean_x.ended.size(); ++i) {
    const auto& e = ended[ended.size() - clean_x.ended.size() + i];
    EXPECT_NEAR(e.t_start, clean_x.ended[i].t_start, 1e-9);
  }

  ASSERT_TRUE(node->running()) << node->log();
  node->stop();
  const std::string text = node->log();
  for (InputIssue issue :
       {InputIssue::kJointOrder, InputIssue::kMissingVelocity, InputIssue::kNonFinite,
        InputIssue::kWrongSize, InputIssue::kDuplicateTime, InputIssue::kGap,
        InputIssue::kTimeBackwards}) {
    EXPECT_EQ(countOf(text, describe(issue)), 1u) << toString(issue) << "\n" << text;
  }
}

// The ~calibration parameter: a calibration of a 3 N·m offset on joint 1 shows in the node's
// estimate, and a missing file stops the node with a message naming it.
// `count` joint states at 1 kHz of the iiwa 14 held still in one pose, its torque sensors
// reading the model's gravity (τ_ext ≈ 0 for a node with the same model).
TEST_F(RosNode, CalibrationParameterCorrectsTheEstimate) {
  Calibration c;
  c.robot = model_.name();
  c.joints = model_.dof();
  c.estimator = "momentum";
  c.parameters = Eigen::VectorXd::Zero(Calibration::parameterCount(model_.dof()));
  c.parameters[Calibration::kPerLink * model_.dof()] = 3.0;  // joint 1's offset
  const std::string file = kWork + "/offset.calibration.json";
  c.save(file);
  // The arm held still, the torque sensors reading the model's gravity: uncorrected τ_ext ≈ 0.
  const std::vector<Message> msgs = restingStates(model_, 400);
  auto node = rostest::launchNode(
      "iiwa14.launch",
      {"node_name:=proprio_cal", "joint_states:=/cal/joint_states", "calibration:=" + file},
      kWork + "/node_cal.log");
  rostest::NodeClient client("/proprio_cal", "/cal/joint_states");
  ASSERT_TRUE(client.waitConnected(60.0)) << node->log();
  client.play(msgs, 1.0);
  ASSERT_TRUE(client.waitStates(400, 20.0)) << client.stateCount() << "\n" << node->log();
  const auto states = client.states();
  ASSERT_EQ(states.back().tau_ext.size(), 7u);
  EXPECT_NEAR(states.back().tau_ext[0], 3.0, 0.05);
  for (int j = 1; j < 7; ++j) EXPECT_NEAR(states.back().tau_ext[j], 0.0, 0.05) << "joint " << j + 1;
  node->stop();
}

// ROS's way to give a robot: its URDF's text in a parameter (robot_description). Here the
// iiwa 14's own URDF with link 7's collision geometry a mesh of a package that is not there:
// the node says so, and estimates with the URDF's dynamics (the arm at rest reading gravity).
TEST_F(RosNode, TakesTheRobotFromARobotDescriptionParameter) {
  std::string urdf = rostest::iiwaUrdfWithMissingMesh(test::modelFile("iiwa14", ".urdf"));
  ros::param::set("/test_description", urdf);
  ros::param::set("/proprio_rd/robot_description_param", std::string("/test_description"));
  ros::param::set("/proprio_rd/model_fit_window", 0.7);
  const std::vector<Message> msgs = restingStates(model_, 800);
  auto node = rostest::launchNode("iiwa14.launch",
                                  {"node_name:=proprio_rd", "joint_states:=/rd/joint_states"},
                                  kWork + "/node_rd.log");
  rostest::NodeClient client("/proprio_rd", "/rd/joint_states");
  ASSERT_TRUE(client.waitConnected(60.0)) << node->log();
  client.play(msgs, 1.0);
  ASSERT_TRUE(client.waitStates(800, 20.0)) << client.stateCount() << "\n" << node->log();
  const auto states = client.states();
  ASSERT_EQ(states.back().tau_ext.size(), 7u);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(states.back().tau_ext[j], 0.0, 0.05) << "joint " << j + 1;
  node->stop();
  // Samples the model explains: no model-fit warning (judged: 800 samples at rest).
  EXPECT_EQ(node->log().find("does not fit"), std::string::npos) << node->log();
  EXPECT_NE(node->log().find("robot test_description"), std::string::npos) << node->log();
  EXPECT_NE(node->log().find("'package://no_such_description/l7.stl' not found"), std::string::npos)
      << node->log();
  // A parameter that holds nothing stops the node, naming it.
  ros::param::set("/proprio_rd/robot_description_param", std::string("/no_such_description"));
  auto bad =
      rostest::launchNode("iiwa14.launch", {"node_name:=proprio_rd"}, kWork + "/node_rd_bad.log");
  for (int i = 0; i < 600 && bad->running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(bad->running());
  bad->stop();
  EXPECT_NE(bad->log().find("'/no_such_description' names no parameter"), std::string::npos)
      << bad->log();
  ros::param::del("/proprio_rd/robot_description_param");
  ros::param::del("/proprio_rd/model_fit_window");
  ros::param::del("/test_description");
}

TEST_F(RosNode, RefusesBadParametersNamingThem) {
  // Bad parameters: the node stops at once (required="true" takes the launch down) and its log
  // names what is wrong.
  auto refuses = [&](const std::string& arg, const std::string& expected) {
    auto bad = rostest::launchNode("iiwa14.launch", {"node_name:=proprio_bad", arg},
                                   kWork + "/node_bad.log");
    for (int i = 0; i < 600 && bad->running(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    EXPECT_FALSE(bad->running()) << arg;
    bad->stop();
    EXPECT_NE(bad->log().find(expected), std::string::npos) << arg << "\n" << bad->log();
  };
  const std::string missing = kWork + "/no_such.calibration.json";
  refuses("calibration:=" + missing, missing);
  refuses("localizer:=nowhere",
          "parameter ~localizer: 'nowhere' is not surface, paper, track or none");
  refuses("adaptive_thresholds:=sometimes",
          "parameter ~adaptive_thresholds: 'sometimes' is not auto, on or off");
  refuses("reaction:=dodge", "parameter ~reaction / ~reaction_policy: reaction strategy");
  const std::string no_models = kWork + "/no_such_models";
  refuses("learned_models:=" + no_models, no_models);
  // Parameters the launch files do not pass: set on the parameter server before the launch.
  ros::param::set("/proprio_bad/adaptive_warmup", -1.0);
  refuses("localizer:=surface",
          "parameter ~adaptive_warmup: adaptive thresholds option warmup_s must be finite and in "
          "[0, 1e+06], got -1");
  ros::param::del("/proprio_bad/adaptive_warmup");
  ros::param::set("/proprio_bad/adaptive_multiple", 0.0);
  refuses("localizer:=surface",
          "parameter ~adaptive_multiple: adaptive thresholds option multiple must be finite and in "
          "(0, 1e+06], got 0");
  ros::param::del("/proprio_bad/adaptive_multiple");
  ros::param::set("/proprio_bad/rise_window", 0.0);
  refuses("localizer:=surface",
          "parameter ~rise_window: event localizer option rise.window_s must be finite and in (0, "
          "1], got 0");
  ros::param::del("/proprio_bad/rise_window");
  ros::param::set("/proprio_bad/force_scale", -5.0);
  refuses("localizer:=surface",
          "parameter ~force_scale: localizer option surface.force_scale_n must be finite and in "
          "[0, 1e+06], got -5");
  ros::param::del("/proprio_bad/force_scale");
}

TEST_F(RosNode, PandaLaunchFileRunsThePandaModel) {
  const std::string log = kWork + "/node_panda.log";
  ros::param::set("/proprio_panda/model_fit_window", 0.8);
  auto node = rostest::launchNode("panda.launch", {"node_name:=proprio_panda"}, log);
  rostest::NodeClient client("/proprio_panda", "/franka_state_controller/joint_states");
  ASSERT_TRUE(client.waitConnected(60.0)) << node->log();
  std::vector<Message> msgs;
  // Zero effort at a pose where gravity loads the joints: the Panda's samples do not fit its
  // model (as a robot declared wrong would not), which the node says once it judged.
  for (int i = 0; i < 1000; ++i) {
    Message m;
    m.t = 0.001 * i;
    for (int j = 1; j <= 7; ++j) m.names.push_back("panda_joint" + std::to_string(j));
    m.position = {0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785};
    m.velocity.assign(7, 0.0);
    m.effort.assign(7, 0.0);
    msgs.push_back(m);
  }
  client.play(msgs, 1.0);
  ASSERT_TRUE(client.waitStates(1000, 20.0)) << client.stateCount() << "\n" << node->log();
  const auto states = client.states();
  EXPECT_EQ(states.back().tau_ext.size(), 7u);
  EXPECT_EQ(states.back().header.frame_id, "panda_link0");
  node->stop();  // flushes its output
  EXPECT_NE(node->log().find("robot panda"), std::string::npos) << node->log();
  EXPECT_NE(node->log().find("the panda model does not fit these samples: its tau_ext"),
            std::string::npos)
      << node->log();
  ros::param::del("/proprio_panda/model_fit_window");
}

}  // namespace
}  // namespace proprio
