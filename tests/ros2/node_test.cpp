// proprio_ros2 on a real DDS network: the node in its own process, this test a second
// participant with its own types (test_types.idl, written by hand from the ROS 2 definitions),
// both on loopback with unicast discovery (CI may have no multicast). A simulated recording's
// JointState goes in over DDS; the node's events must be the ones the core library finds on the
// same messages, and the node must show itself to the ROS 2 graph as rmw_cyclonedds does.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds_harness.h"
#include "proprio/sim/simulator.h"
#include "support/helpers.h"
#include "test_franka_types.h"
#include "tools.h"

namespace proprio {
namespace {

namespace fs = std::filesystem;
using ros2test::Client;
using ros2test::Clock;
using ros2test::quantile;
using rostest::Expected;
using rostest::Message;
using rostest::Process;

const std::string kWork =
    (fs::temp_directory_path() / ("proprio_ros2_node_test_" + std::to_string(::getpid()))).string();

// The values of a message the node published, decoded from its bytes with the test's own types,
// as check.mjs reads them.
nlohmann::json header(const std_msgs_msg_dds__Header_& h) {
  return {{"stamp", {{"sec", h.stamp.sec}, {"nanosec", h.stamp.nanosec}}},
          {"frame_id", h.frame_id}};
}
std::vector<double> seq(const dds_sequence_double& s) {
  return std::vector<double>(s._buffer, s._buffer + s._length);
}
nlohmann::json valuesOf(const proprio_msgs_msg_dds__CollisionState_& m) {
  return {{"header", header(m.header)},
          {"in_collision", m.in_collision},
          {"over_threshold", m.over_threshold},
          {"link", m.link},
          {"event_id", m.event_id},
          {"tau_ext", seq(m.tau_ext)},
          {"status", m.status},
          {"latency_us", static_cast<double>(m.latency_us)}};
}
nlohmann::json valuesOf(const proprio_msgs_msg_dds__CollisionEvent_& m) {
  auto xyz = [](double x, double y, double z) {
    return nlohmann::json{{"x", x}, {"y", y}, {"z", z}};
  };
  return {
      {"header", header(m.header)},
      {"phase", m.phase},
      {"id", m.id},
      {"t_start", m.t_start},
      {"t_detect", m.t_detect},
      {"has_t_end", m.has_t_end},
      {"t_end", m.t_end},
      {"link", m.link},
      {"has_point", m.has_point},
      {"point", xyz(m.point.x, m.point.y, m.point.z)},
      {"has_force", m.has_force},
      {"force", xyz(m.force.x, m.force.y, m.force.z)},
      {"has_s", m.has_s},
      {"s", m.s},
      {"hardness", m.hardness},
      {"hardness_from", m.hardness_from},
      {"motion", m.motion},
      {"intent", m.intent},
      {"duration", m.duration},
      {"method", m.method},
      {"peak_ratio", m.peak_ratio},
      {"peak_tau_ext", seq(m.peak_tau_ext)},
      {"ambiguous", m.ambiguous},
      {"residual", m.residual},
      {"t_peak", m.t_peak},
      {"link_probabilities", seq(m.link_probabilities)},
      {"link_set", std::vector<int>(m.link_set._buffer, m.link_set._buffer + m.link_set._length)},
      {"has_point_sd", m.has_point_sd},
      {"point_sd", m.point_sd},
      {"has_rise", m.has_rise},
      {"rise", m.rise},
      {"json", m.json}};
}

// Bytes as received (XCDR1 header + payload) decoded with `type`, as the case check.mjs reads.
template <typename Msg>
nlohmann::json caseOf(const std::vector<unsigned char>& wire, const dds_topic_descriptor_t& type,
                      const char* ros_type) {
  EXPECT_GE(wire.size(), 4u);
  EXPECT_EQ(wire[0], 0x00);  // CDR_LE: XCDR1, little endian
  EXPECT_EQ(wire[1], 0x01);
  std::vector<unsigned char> payload(wire.begin() + 4, wire.end());
  uint32_t off = 0;
  EXPECT_NE(dds_stream_normalize_data(reinterpret_cast<char*>(payload.data()), &off,
                                      static_cast<uint32_t>(payload.size()), false,
                                      CDR_ENC_VERSION_1, type.m_ops),
            nullptr);
  Msg m{};
  dds_istream_t is;
  dds_istream_init(&is, static_cast<uint32_t>(payload.size()), payload.data(), CDR_ENC_VERSION_1);
  dds_stream_read(&is, reinterpret_cast<char*>(&m), type.m_ops);
  const std::string hex = ros2test::toHex(wire);
  nlohmann::json out = {{"type", ros_type}, {"hex", hex}, {"values", valuesOf(m)}};
  dds_stream_free_sample(&m, type.m_ops);
  return out;
}

class Ros2Node : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    fs::remove_all(kWork);
    fs::create_directories(kWork);
    domain_ = ros2test::privateNetwork();
  }
  static void TearDownTestSuite() { fs::remove_all(kWork); }
  static std::unique_ptr<Process> node(const std::vector<std::string>& args,
                                       const std::string& log) {
    return ros2test::launchNode(PROPRIO_ROS2_NODE,
                                std::string(PROPRIO_ROS2_CONFIG) + "/iiwa14.yaml", args,
                                kWork + "/" + log);
  }
  static uint32_t domain_;
  static const RobotModel model_;
};
uint32_t Ros2Node::domain_ = 0;
const RobotModel Ros2Node::model_ = RobotModel::load("iiwa14");

TEST_F(Ros2Node, EventsMatchTheLibraryOverDds) {
  auto proc = node({"-p", "joint_states_topic:=/test/joint_states"}, "clean.log");
  Client client(domain_, "/test/joint_states", "/proprio");
  ASSERT_TRUE(client.waitMatched(60.0)) << proc->log();

  SimulationOptions so;
  so.scenario = "mixed";
  so.duration_s = 12.0;
  so.seed = 3;  // two collisions the threshold detector finds (as in the ROS 1 node's test)
  const Recording rec = simulate(model_, "iiwa14", so);
  const std::vector<Message> msgs = rostest::messagesOf(model_, rec, "lbr_A");
  const Expected x = rostest::runOffline(model_, msgs);
  ASSERT_GE(x.ended.size(), 2u);
  client.play(msgs, 1000.0);
  ASSERT_TRUE(client.waitStates(x.states, 30.0)) << client.stateCount() << " of " << x.states;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(client.stateCount(), x.states);

  const std::vector<ros2test::ReceivedEvent> events = client.events();
  std::vector<ros2test::ReceivedEvent> ended;
  for (const auto& e : events)
    if (e.phase == 2) ended.push_back(e);
  ASSERT_EQ(ended.size(), x.ended.size());
  for (size_t i = 0; i < ended.size(); ++i) {
    EXPECT_EQ(ended[i].id, x.ended[i].id) << i;
    EXPECT_EQ(ended[i].link, x.ended[i].link) << i;
    EXPECT_NEAR(ended[i].t_start, x.ended[i].t_start, 1e-9) << i;
    EXPECT_NEAR(ended[i].t_end, x.ended[i].t_end, 1e-9) << i;
    ASSERT_EQ(ended[i].has_rise, std::isfinite(x.ended[i].rise)) << i;
    if (ended[i].has_rise) EXPECT_NEAR(ended[i].rise, x.ended[i].rise, 1e-9) << i;
    ASSERT_EQ(ended[i].has_point, std::isfinite(x.ended[i].point.x())) << i;
    if (ended[i].has_point) EXPECT_LT((ended[i].point - x.ended[i].point).norm(), 1e-9) << i;
    ASSERT_EQ(ended[i].has_point_sd, std::isfinite(x.ended[i].point_sd)) << i;
    if (ended[i].has_point_sd) EXPECT_NEAR(ended[i].point_sd, x.ended[i].point_sd, 1e-12) << i;
    EXPECT_EQ(ended[i].method, "threshold+surface");
    EXPECT_EQ(ended[i].frame, "lbr_link_0");  // the parameter file's frame_id
    EXPECT_NE(ended[i].json.find("\"id\":" + std::to_string(ended[i].id)), std::string::npos)
        << ended[i].json;
  }
  // Every event starts once, first.
  std::map<int, std::vector<int>> phases;
  for (const auto& e : events) phases[e.id].push_back(e.phase);
  for (const auto& [id, p] : phases) {
    EXPECT_EQ(p.front(), 0) << id;
    EXPECT_EQ(std::count(p.begin(), p.end(), 0), 1) << id;
  }
  // The bytes that came over the wire are ROS 2's CDR: an independent implementation
  // (@foxglove/rosmsg2-serialization) reads them to the values our own types read, and writes
  // the same bytes for those values.
  nlohmann::json cases = nlohmann::json::array();
  const auto raw_states = client.rawStates();
  const auto raw_events = client.rawEvents();
  ASSERT_EQ(raw_events.size(), events.size());
  for (size_t i = 0; i < raw_states.size(); i += 50)
    cases.push_back(caseOf<proprio_msgs_msg_dds__CollisionState_>(
        raw_states[i], proprio_msgs_msg_dds__CollisionState__desc, "proprio_msgs/CollisionState"));
  for (const auto& w : raw_events)
    cases.push_back(caseOf<proprio_msgs_msg_dds__CollisionEvent_>(
        w, proprio_msgs_msg_dds__CollisionEvent__desc, "proprio_msgs/CollisionEvent"));
  const std::string file = kWork + "/wire.json";
  std::ofstream(file) << cases.dump();
  std::string check;
  EXPECT_EQ(ros2test::runNode("check.mjs",
                              "read " + file + " " + PROPRIO_SOURCE_DIR + "/apps/ros2/interfaces " +
                                  "proprio_msgs=" + PROPRIO_SOURCE_DIR + "/apps/ros/msg",
                              check),
            0)
      << check;
  EXPECT_NE(check.find(" messages agree with foxglove"), std::string::npos) << check;

  // Every state is timed by the node and by the client (figures: bench/bench_ros2.cpp).
  EXPECT_EQ(client.inNodeUs().size(), x.states);
  EXPECT_EQ(client.clientToClientUs().size(), x.states);
  proc->stop();
  EXPECT_NE(proc->log().find("samples accepted; latency receive-to-publish"), std::string::npos)
      << proc->log();
}

// The node as `ros2 node list` and `ros2 topic list` see it: its participant's enclave, its
// entry in ros_discovery_info with the GUIDs of its readers and writers, and its topics with
// ROS 2's names, types and QoS.
TEST_F(Ros2Node, ShowsItselfToTheRos2GraphAsRmwCycloneddsDoes) {
  auto proc = node(
      {"-r", "__node:=collisions", "-r", "__ns:=/arm", "-r", "joint_states:=/lbr/joint_states"},
      "graph.log");
  const dds_entity_t pp = dds_create_participant(domain_, nullptr, nullptr);
  ASSERT_GT(pp, 0);
  const dds_entity_t info_t =
      dds_create_topic(pp, &rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc,
                       "ros_discovery_info", nullptr, nullptr);
  dds_qos_t* q = ros2test::testQos(true, 1, true);
  const dds_entity_t info_r = dds_create_reader(pp, info_t, q, nullptr);
  dds_delete_qos(q);
  const dds_entity_t pubs =
      dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  const dds_entity_t subs =
      dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
  const dds_entity_t parts =
      dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr);

  // The node's entry (transient local: it arrives even though it was written before we came).
  std::string ns, name;
  std::set<std::string> reader_gids, writer_gids;
  std::string participant_gid;
  auto hex = [](const uint8_t* p, size_t n) { return ros2test::toHex(p, n); };
  const auto end = Clock::now() + std::chrono::seconds(60);
  while (name.empty() && Clock::now() < end) {
    void* s[8] = {nullptr};
    dds_sample_info_t si[8];
    const dds_return_t n = dds_take(info_r, s, si, 8, 8);
    for (int i = 0; i < n; ++i) {
      if (!si[i].valid_data) continue;
      const auto* m = static_cast<const rmw_dds_common_msg_dds__ParticipantEntitiesInfo_*>(s[i]);
      if (m->node_entities_info_seq._length != 1) continue;
      const auto& e = m->node_entities_info_seq._buffer[0];
      ns = e.node_namespace;
      name = e.node_name;
      participant_gid = hex(m->gid.data, 16);
      // Humble's 24-byte Gid: the 16-byte GUID, then zeros.
      for (int k = 16; k < 24; ++k) EXPECT_EQ(m->gid.data[k], 0);
      for (uint32_t k = 0; k < e.reader_gid_seq._length; ++k)
        reader_gids.insert(hex(e.reader_gid_seq._buffer[k].data, 16));
      for (uint32_t k = 0; k < e.writer_gid_seq._length; ++k)
        writer_gids.insert(hex(e.writer_gid_seq._buffer[k].data, 16));
    }
    if (n > 0) dds_return_loan(info_r, s, n);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(name, "collisions") << proc->log();
  EXPECT_EQ(ns, "/arm");
  EXPECT_EQ(reader_gids.size(), 1u);  // joint states
  EXPECT_EQ(writer_gids.size(), 6u);  // state, events, wrench, contact_point, marker, markers

  // Its endpoints, as discovery announces them.
  std::map<std::string, std::string> types;  // DDS topic -> type
  std::map<std::string, dds_reliability_kind_t> reliability;
  std::set<std::string> announced_writers, announced_readers;
  for (int round = 0; round < 100 && (types.size() < 7); ++round) {
    for (const dds_entity_t rd : {pubs, subs}) {
      void* s[64] = {nullptr};
      dds_sample_info_t si[64];
      const dds_return_t n = dds_read(rd, s, si, 64, 64);
      for (int i = 0; i < n; ++i) {
        if (!si[i].valid_data) continue;
        const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(s[i]);
        const std::string guid = hex(ep->key.v, 16);
        if (hex(ep->participant_key.v, 16) != participant_gid) continue;
        const std::string topic = ep->topic_name;
        if (topic == "ros_discovery_info") continue;
        types[topic] = ep->type_name;
        dds_reliability_kind_t rk;
        dds_duration_t blocking;
        if (dds_qget_reliability(ep->qos, &rk, &blocking)) reliability[topic] = rk;
        (rd == pubs ? announced_writers : announced_readers).insert(guid);
      }
      if (n > 0) dds_return_loan(rd, s, n);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_EQ(types["rt/arm/collisions/state"], "proprio_msgs::msg::dds_::CollisionState_");
  EXPECT_EQ(types["rt/arm/collisions/events"], "proprio_msgs::msg::dds_::CollisionEvent_");
  EXPECT_EQ(types["rt/arm/collisions/wrench"], "geometry_msgs::msg::dds_::WrenchStamped_");
  EXPECT_EQ(types["rt/arm/collisions/contact_point"], "geometry_msgs::msg::dds_::PointStamped_");
  EXPECT_EQ(types["rt/arm/collisions/marker"], "visualization_msgs::msg::dds_::Marker_");
  EXPECT_EQ(types["rt/arm/collisions/markers"], "visualization_msgs::msg::dds_::MarkerArray_");
  // The relative name in the namespace, then remapped.
  EXPECT_EQ(types["rt/lbr/joint_states"], "sensor_msgs::msg::dds_::JointState_");
  EXPECT_EQ(reliability["rt/arm/collisions/state"], DDS_RELIABILITY_RELIABLE);
  EXPECT_EQ(reliability["rt/lbr/joint_states"], DDS_RELIABILITY_BEST_EFFORT);
  // The GUIDs in ros_discovery_info are the ones discovery announces.
  EXPECT_EQ(writer_gids, announced_writers);
  EXPECT_EQ(reader_gids, announced_readers);

  // Its participant says its enclave, as rmw_cyclonedds' does.
  bool enclave = false;
  {
    void* s[32] = {nullptr};
    dds_sample_info_t si[32];
    const dds_return_t n = dds_read(parts, s, si, 32, 32);
    for (int i = 0; i < n; ++i) {
      const auto* p = static_cast<const dds_builtintopic_participant_t*>(s[i]);
      if (!si[i].valid_data || hex(p->key.v, 16) != participant_gid) continue;
      void* ud = nullptr;
      size_t sz = 0;
      if (dds_qget_userdata(p->qos, &ud, &sz)) {
        enclave = std::string(static_cast<char*>(ud), sz) == "enclave=/;";
        dds_free(ud);
      }
    }
    if (n > 0) dds_return_loan(parts, s, n);
  }
  EXPECT_TRUE(enclave);
  dds_delete(pp);
}

// A writer of `type` on the ROS topic `topic` (full name) with the given QoS.
dds_entity_t writerOn(dds_entity_t pp, const dds_topic_descriptor_t* type, const std::string& topic,
                      bool transient_local) {
  const dds_entity_t t = dds_create_topic(pp, type, ("rt" + topic).c_str(), nullptr, nullptr);
  dds_qos_t* q = ros2test::testQos(true, transient_local ? 1 : 1000, transient_local);
  const dds_entity_t w = dds_create_writer(pp, t, q, nullptr);
  dds_delete_qos(q);
  return w;
}

bool waitWriterMatched(dds_entity_t w, double timeout_s) {
  const auto end = Clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1e3));
  while (Clock::now() < end) {
    dds_publication_matched_status_t pm;
    dds_get_publication_matched_status(w, &pm);
    if (pm.current_count > 0) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

// The URDF from a robot_description topic (std_msgs/String, transient local: written before the
// node starts, as robot_state_publisher does), with a mesh proprio cannot find made a capsule.
TEST_F(Ros2Node, TakesTheRobotFromARobotDescriptionTopic) {
  std::string urdf = rostest::iiwaUrdfWithMissingMesh(test::modelFile("iiwa14", ".urdf"));
  const dds_entity_t pp = dds_create_participant(domain_, nullptr, nullptr);
  const dds_entity_t w =
      writerOn(pp, &std_msgs_msg_dds__String__desc, "/rd/robot_description", true);
  std_msgs_msg_dds__String_ text{urdf.data()};
  ASSERT_EQ(dds_write(w, &text), DDS_RETCODE_OK);
  auto proc = node({"-r", "__ns:=/rd", "-p", "robot_description_topic:=robot_description", "-p",
                    "model_fit_window:=0.7", "-p", "learned_models:=none"},
                   "rd.log");
  Client client(domain_, "/rd/joint_states", "/rd/proprio");
  ASSERT_TRUE(client.waitMatched(60.0)) << proc->log();
  client.play(rostest::restingStates(model_, 800), 1000.0);
  ASSERT_TRUE(client.waitStates(800, 20.0)) << client.stateCount() << "\n" << proc->log();
  proc->stop();
  EXPECT_NE(proc->log().find("robot robot_description (7 joints)"), std::string::npos)
      << proc->log();
  EXPECT_NE(proc->log().find("'package://no_such_description/l7.stl' not found"), std::string::npos)
      << proc->log();
  EXPECT_EQ(proc->log().find("does not fit"), std::string::npos) << proc->log();
  // None within the timeout: the node stops, naming the topic.
  auto bad = node({"-p", "robot_description_topic:=/nobody/robot_description", "-p",
                   "robot_description_timeout:=0.5"},
                  "rd_bad.log");
  for (int i = 0; i < 200 && bad->running(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(bad->running());
  EXPECT_NE(bad->log().find("no robot description on /nobody/robot_description within"),
            std::string::npos)
      << bad->log();
  dds_delete(pp);
}

// With `estimator: robot` the node's tau_ext is the robot's own estimate, from a JointState's
// effort, franka_ros2's FrankaRobotState (tau_ext_hat_filtered) or lbr_fri_ros2_stack's
// LBRState (external_torque, in model order).
TEST_F(Ros2Node, TakesTheRobotsOwnExternalTorqueFromEachStack) {
  // FrankaRobotState under its ROS type name (the test's copy lives in modules of its own).
  const dds_topic_descriptor_t& f = test_franka_msgs_msg_dds__FrankaRobotState__desc;
  const dds_topic_descriptor_t franka = {
      f.m_size,
      f.m_align,
      f.m_flagset & ~static_cast<uint32_t>(DDS_TOPIC_XTYPES_METADATA),
      f.m_nkeys,
      "franka_msgs::msg::dds_::FrankaRobotState_",
      f.m_keys,
      f.m_nops,
      f.m_ops,
      f.m_meta,
      {nullptr, 0},
      {nullptr, 0},
      f.restrict_data_representation};
  const std::vector<std::pair<std::string, const dds_topic_descriptor_t*>> kinds = {
      {"sensor_msgs/msg/JointState", &sensor_msgs_msg_dds__JointState__desc},
      {"franka_msgs/msg/FrankaRobotState", &franka},
      {"lbr_fri_idl/msg/LBRState", &lbr_fri_idl_msg_dds__LBRState__desc}};
  const std::vector<Message> msgs = rostest::restingStates(model_, 300);
  int k = 0;
  for (const auto& [type, desc] : kinds) {
    const std::string ns = "/ext" + std::to_string(k++);
    auto proc =
        node({"-r", "__ns:=" + ns, "-p", "estimator:=robot", "-p",
              "external_torque_topic:=external_torque", "-p", "external_torque_type:=" + type, "-p",
              "learned_models:=none", "-p", "localizer:=none"},
             "ext" + std::to_string(k) + ".log");
    Client client(domain_, ns + "/joint_states", ns + "/proprio");
    const dds_entity_t ext = writerOn(client.participant(), desc, ns + "/external_torque", false);
    ASSERT_TRUE(client.waitMatched(60.0)) << proc->log();
    ASSERT_TRUE(waitWriterMatched(ext, 30.0)) << proc->log();
    std::vector<std::vector<double>> sent;
    for (size_t i = 0; i < msgs.size(); ++i) {
      std::vector<double> tau(7);
      for (int j = 0; j < 7; ++j) tau[j] = 0.1 * (j + 1) + 0.001 * static_cast<double>(i);
      sent.push_back(tau);
      const long long ns_stamp = std::llround((1000.0 + msgs[i].t) * 1e9);
      const builtin_interfaces_msg_dds__Time_ stamp = {
          static_cast<int32_t>(ns_stamp / 1000000000),
          static_cast<uint32_t>(ns_stamp % 1000000000)};
      std::vector<char*> names;
      for (const auto& n : msgs[i].names) names.push_back(const_cast<char*>(n.c_str()));
      char empty[] = "";
      sensor_msgs_msg_dds__JointState_ js{};
      js.header = {stamp, empty};
      js.name = {7, 7, names.data(), false};
      js.effort = {7, 7, tau.data(), false};
      if (type == "lbr_fri_idl/msg/LBRState") {
        lbr_fri_idl_msg_dds__LBRState_ m{};
        std::copy(tau.begin(), tau.end(), m.external_torque);
        ASSERT_EQ(dds_write(ext, &m), DDS_RETCODE_OK);
      } else if (type == "franka_msgs/msg/FrankaRobotState") {
        test_franka_msgs_msg_dds__FrankaRobotState_ m{};
        auto blank = [&](auto& h) { h.frame_id = empty; };
        blank(m.header);
        for (auto* j : {&m.measured_joint_state, &m.desired_joint_state,
                        &m.measured_joint_motor_state, &m.tau_ext_hat_filtered})
          blank(j->header);
        for (auto* w : {&m.k_f_ext_hat_k, &m.o_f_ext_hat_k}) blank(w->header);
        for (auto* w : {&m.inertia_ee, &m.inertia_load, &m.inertia_total}) blank(w->header);
        for (auto* w : {&m.o_t_ee, &m.o_t_ee_d, &m.o_t_ee_c, &m.f_t_ee, &m.ee_t_k})
          blank(w->header);
        for (auto* w : {&m.o_dp_ee_d, &m.o_dp_ee_c}) blank(w->header);
        blank(m.o_ddp_ee_c.header);
        m.tau_ext_hat_filtered.header.stamp = {stamp.sec, stamp.nanosec};
        m.tau_ext_hat_filtered.name = {7, 7, names.data(), false};
        m.tau_ext_hat_filtered.effort = {7, 7, tau.data(), false};
        ASSERT_EQ(dds_write(ext, &m), DDS_RETCODE_OK);
      } else {
        ASSERT_EQ(dds_write(ext, &js), DDS_RETCODE_OK);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
      rostest::Message one = msgs[i];
      client.play({one}, 1000.0);
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    ASSERT_TRUE(client.waitStates(msgs.size(), 20.0)) << client.stateCount() << "\n" << proc->log();
    // Each state carries an estimate that was sent, whole and exact: the one sent just before
    // its joint state, or (when that one is still on its way) an earlier one, within the
    // 50 ms external_max_age, or (when the node is slower than the stream and the next ones
    // came before it took this joint state) one of the next few.
    const auto taus = client.tauExt();
    ASSERT_EQ(taus.size(), sent.size());
    size_t same = 0, earlier = 0;
    for (size_t i = 0; i < taus.size(); ++i) {
      auto equal = [&](size_t k) {
        bool eq = taus[i].size() == 7;
        for (int j = 0; eq && j < 7; ++j) eq = taus[i][j] == sent[k][j];
        return eq;
      };
      if (equal(i)) {
        ++same;
        continue;
      }
      bool found = false;
      for (size_t k = i >= 50 ? i - 50 : 0; k < std::min(sent.size(), i + 4) && !found; ++k)
        found = equal(k);
      earlier += found;
      EXPECT_TRUE(found || i < 3) << type << ": state " << i << " carries no estimate sent";
    }
    EXPECT_GE(same, sent.size() / 2)
        << type << ": " << same << " current, " << earlier << " earlier, of " << sent.size();
    proc->stop();
    EXPECT_EQ(proc->log().find("external torque:"), std::string::npos) << type << proc->log();
  }
}

// With `ros_distro: jazzy` the graph entry has Jazzy's 16-byte Gid: the participant's GUID.
TEST_F(Ros2Node, JazzyGraphEntryHasTheSixteenByteGid) {
  auto proc = node({"-r", "__node:=jazzy_node", "-p", "ros_distro:=jazzy"}, "jazzy.log");
  const dds_entity_t pp = dds_create_participant(domain_, nullptr, nullptr);
  const dds_topic_descriptor_t& d = jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo__desc;
  const dds_topic_descriptor_t info = {
      d.m_size,
      d.m_align,
      d.m_flagset & ~static_cast<uint32_t>(DDS_TOPIC_XTYPES_METADATA),
      d.m_nkeys,
      "rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_",
      d.m_keys,
      d.m_nops,
      d.m_ops,
      d.m_meta,
      {nullptr, 0},
      {nullptr, 0},
      d.restrict_data_representation};
  const dds_entity_t t = dds_create_topic(pp, &info, "ros_discovery_info", nullptr, nullptr);
  ASSERT_GT(t, 0);
  dds_qos_t* q = ros2test::testQos(true, 1, true);
  const dds_entity_t rd = dds_create_reader(pp, t, q, nullptr);
  dds_delete_qos(q);
  const dds_entity_t parts =
      dds_create_reader(pp, DDS_BUILTIN_TOPIC_DCPSPARTICIPANT, nullptr, nullptr);
  std::string name;
  std::vector<unsigned char> gid;
  const auto end = Clock::now() + std::chrono::seconds(60);
  while (name.empty() && Clock::now() < end) {
    void* s[8] = {nullptr};
    dds_sample_info_t si[8];
    const dds_return_t n = dds_take(rd, s, si, 8, 8);
    for (int i = 0; i < n; ++i) {
      const auto* m =
          static_cast<const jazzy_rmw_dds_common_msg_dds__ParticipantEntitiesInfo_*>(s[i]);
      if (!si[i].valid_data || m->node_entities_info_seq._length != 1) continue;
      name = m->node_entities_info_seq._buffer[0].node_name;
      gid.assign(m->gid.data, m->gid.data + 16);
    }
    if (n > 0) dds_return_loan(rd, s, n);
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_EQ(name, "jazzy_node") << proc->log();
  // The Gid is the GUID of a participant discovery knows.
  bool known = false;
  void* s[32] = {nullptr};
  dds_sample_info_t si[32];
  const dds_return_t n = dds_read(parts, s, si, 32, 32);
  for (int i = 0; i < n; ++i) {
    const auto* p = static_cast<const dds_builtintopic_participant_t*>(s[i]);
    known = known || (si[i].valid_data && std::equal(gid.begin(), gid.end(), p->key.v));
  }
  if (n > 0) dds_return_loan(parts, s, n);
  EXPECT_TRUE(known);
  EXPECT_NE(proc->log().find("ROS 2 jazzy"), std::string::npos) << proc->log();
  dds_delete(pp);
}

// Bad parameters, names and environment: exit 1 with a message naming what and where.
TEST_F(Ros2Node, RefusesBadInputNamingIt) {
  const std::string bad = kWork + "/bad.yaml";
  std::ofstream(bad) << "proprio:\n  ros__parameters:\n    thresholds: [1.0, abc]\n";
  struct Case {
    std::vector<std::string> args;
    std::string env, says;
  };
  const std::vector<Case> cases = {
      {{"--params-file", bad}, "", "bad.yaml:3:17: parameter thresholds must be a list of numbers"},
      {{"-p", "joint_states_topic:=/has space"}, "", "must hold only letters"},
      {{"-p", "joint_states_topic:=/1abc"}, "", "token starting with a digit"},
      {{"-r", "__node:=9lives"}, "", "node name '9lives' must not start with a digit"},
      {{"-p", "estimator:=magic"}, "", "parameter estimator (-p estimator:=magic): 'magic' is not"},
      {{"-p", "queue_size:=1.5"}, "", "parameter queue_size must be an integer"},
      {{"--frobnicate"}, "", "'--frobnicate' is not understood"},
      {{}, "ROS_DOMAIN_ID=233", "ROS_DOMAIN_ID 233 is out of range (0-232)"},
      {{}, "ROS_DOMAIN_ID=seven", "ROS_DOMAIN_ID 'seven' is not an integral number"},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string log = "bad_" + std::to_string(k++) + ".log";
    std::string saved = std::getenv("ROS_DOMAIN_ID");
    if (!c.env.empty()) ::putenv(const_cast<char*>(c.env.c_str()));
    auto p = node(c.args, log);
    const auto end = Clock::now() + std::chrono::seconds(30);
    while (p->running() && Clock::now() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    ::setenv("ROS_DOMAIN_ID", saved.c_str(), 1);
    EXPECT_FALSE(p->running()) << c.says;
    EXPECT_EQ(p->exitCode(), 1) << c.says;
    EXPECT_NE(p->log().find(c.says), std::string::npos) << p->log();
  }
}

}  // namespace
}  // namespace proprio
