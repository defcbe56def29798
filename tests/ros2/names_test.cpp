// ROS 2's conventions as proprio_ros2 follows them, case by case against what rcl and rmw
// define (ros2/rmw validate_*.c, ros2/rcl expand_topic_name.c, remap.c, arguments.c,
// domain_id.c, discovery_options.c; ros2/rmw_cyclonedds rmw_node.cpp).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "dds_node.h"
#include "proprio/core/error.h"
#include "ros_args.h"
#include "ros_names.h"

namespace proprio::ros2 {
namespace {

TEST(Ros2Names, FullTopicNamesFollowRmwRules) {
  EXPECT_EQ(topicNameProblem("/joint_states"), "");
  EXPECT_EQ(topicNameProblem("/a/b_c/D9"), "");
  EXPECT_NE(topicNameProblem(""), "");
  EXPECT_NE(topicNameProblem("joint_states"), "");  // not absolute
  EXPECT_NE(topicNameProblem("/a/"), "");           // trailing slash
  EXPECT_NE(topicNameProblem("/"), "");
  EXPECT_NE(topicNameProblem("/a b"), "");  // space
  EXPECT_NE(topicNameProblem("/a//b"), "");
  EXPECT_NE(topicNameProblem("/a/9b"), "");  // token starting with a digit
  EXPECT_NE(topicNameProblem("/a-b"), "");
  EXPECT_EQ(topicNameProblem("/" + std::string(246, 'a')), "");  // 247 = 255 - 8
  EXPECT_NE(topicNameProblem("/" + std::string(247, 'a')), "");
  EXPECT_EQ(nodeNameProblem("proprio_2"), "");
  EXPECT_NE(nodeNameProblem("2proprio"), "");
  EXPECT_NE(nodeNameProblem("pro/prio"), "");
  EXPECT_NE(nodeNameProblem(""), "");
  EXPECT_EQ(namespaceProblem("/"), "");
  EXPECT_EQ(namespaceProblem("/arm/left"), "");
  EXPECT_NE(namespaceProblem("/arm/"), "");
}

TEST(Ros2Names, ExpandsPrivateAndRelativeNamesThenRemaps) {
  const NameResolver root("proprio", "/");
  EXPECT_EQ(root.resolve("~/state"), "/proprio/state");
  EXPECT_EQ(root.resolve("~"), "/proprio");
  EXPECT_EQ(root.resolve("joint_states"), "/joint_states");
  EXPECT_EQ(root.resolve("/lbr/joint_states"), "/lbr/joint_states");
  const NameResolver ns("collisions", "arm",  // a relative namespace is made absolute
                        {{"", "joint_states", "/lbr/joint_states"},
                         {"other_node", "~/state", "/nope"},
                         {"collisions", "~/events", "events_out"}});
  EXPECT_EQ(ns.ns(), "/arm");
  EXPECT_EQ(ns.resolve("~/state"), "/arm/collisions/state");        // the rule is for another node
  EXPECT_EQ(ns.resolve("joint_states"), "/lbr/joint_states");       // remapped
  EXPECT_EQ(ns.resolve("/arm/joint_states"), "/lbr/joint_states");  // the same name, full
  EXPECT_EQ(ns.resolve("~/events"), "/arm/events_out");
  EXPECT_EQ(ddsTopicName(ns.resolve("~/state")), "rt/arm/collisions/state");
  EXPECT_THROW(root.resolve(""), Error);
  EXPECT_THROW(root.resolve("has space"), Error);
  EXPECT_THROW(root.resolve("{node}/x"), Error);
  EXPECT_THROW(NameResolver("9", "/"), Error);
  EXPECT_THROW(NameResolver("n", "/a//b"), Error);
}

TEST(Ros2Args, ReadsTheRosArgumentsOfTheCommandLine) {
  const RosArgs a = parseRosArgs({"extra",
                                  "--ros-args",
                                  "-r",
                                  "__node:=n",
                                  "-r",
                                  "__ns:=/x",
                                  "-r",
                                  "joint_states:=/js",
                                  "--remap",
                                  "n:a:=b",
                                  "-p",
                                  "robot:=panda",
                                  "--param",
                                  "thresholds:=[1, 2.5]",
                                  "--params-file",
                                  "f.yaml",
                                  "-e",
                                  "/enc",
                                  "--log-level",
                                  "info",
                                  "--",
                                  "after"});
  EXPECT_EQ(a.node_name, "n");
  EXPECT_EQ(a.ns, "/x");
  EXPECT_EQ(a.enclave, "/enc");
  ASSERT_EQ(a.remaps.size(), 2u);
  EXPECT_EQ(a.remaps[0].from, "joint_states");
  EXPECT_EQ(a.remaps[0].to, "/js");
  EXPECT_EQ(a.remaps[1].node, "n");
  EXPECT_EQ(a.remaps[1].from, "a");
  ASSERT_EQ(a.params.size(), 2u);
  EXPECT_EQ(a.params_files, std::vector<std::string>{"f.yaml"});
  EXPECT_EQ(a.other, (std::vector<std::string>{"extra", "after"}));
  EXPECT_THROW(parseRosArgs({"--ros-args", "-r", "nocolon"}), Error);
  EXPECT_THROW(parseRosArgs({"--ros-args", "-p"}), Error);
  EXPECT_THROW(parseRosArgs({"--ros-args", "--bogus"}), Error);
}

class Ros2Params : public ::testing::Test {
 protected:
  std::string write(const std::string& text) {
    const std::string path =
        (std::filesystem::temp_directory_path() /
         ("proprio_params_" + std::to_string(::getpid()) + "_" + std::to_string(n_++) + ".yaml"))
            .string();
    std::ofstream(path) << text;
    files_.push_back(path);
    return path;
  }
  ~Ros2Params() override {
    for (const auto& f : files_) std::filesystem::remove(f);
  }
  std::vector<std::string> files_;
  int n_ = 0;
};

TEST_F(Ros2Params, ReadsTheNodesEntriesMoreSpecificLaterAndDashPLast) {
  RosArgs a;
  a.params_files = {
      write("/**:\n  ros__parameters:\n    robot: iiwa14\n    queue_size: 10\n"
            "    thresholds: [1, 2.5, 3]\n    nested:\n      depth: 4\n"
            "/arm/proprio:\n  ros__parameters:\n    queue_size: 20\n"
            "other:\n  ros__parameters:\n    robot: never\n")};
  a.params = {{"robot", "panda"}};
  const ParamStore p(a, "proprio", "/arm");
  EXPECT_EQ(p.value<std::string>("robot", ""), "panda");
  EXPECT_EQ(p.value<int>("queue_size", 0), 20);
  EXPECT_EQ(p.value<int>("nested.depth", 0), 4);
  EXPECT_EQ(p.value<std::vector<double>>("thresholds", {}), (std::vector<double>{1, 2.5, 3}));
  EXPECT_EQ(p.value<double>("missing", 7.0), 7.0);
  EXPECT_EQ(p.value<double>("queue_size", 0.0), 20.0);  // an integer is a number
}

TEST_F(Ros2Params, WrongTypesAndBadFilesNameTheFileLineAndColumn) {
  RosArgs a;
  a.params_files = {
      write("proprio:\n  ros__parameters:\n    queue_size: 1.5\n"
            "    robot: [a]\n    release_ratio: true\n")};
  const ParamStore p(a, "proprio", "/");
  try {
    p.value<int>("queue_size", 0);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(":3:17: parameter queue_size must be an integer"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(p.value<std::string>("robot", ""), Error);
  EXPECT_THROW(p.value<double>("release_ratio", 0.0), Error);
  RosArgs broken;
  broken.params_files = {write("proprio:\n  ros__parameters: [\n")};
  try {
    ParamStore q(broken, "proprio", "/");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(broken.params_files[0] + ":"), std::string::npos)
        << e.what();
  }
  RosArgs missing;
  missing.params_files = {"/nonexistent/params.yaml"};
  EXPECT_THROW(ParamStore(missing, "proprio", "/"), Error);
  RosArgs flat;
  flat.params_files = {write("proprio:\n  robot: iiwa14\n")};  // no ros__parameters
  EXPECT_THROW(ParamStore(flat, "proprio", "/"), Error);
}

class Ros2Environment : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* v : kVars) ::unsetenv(v);
  }
  void TearDown() override {
    for (const char* v : kVars) ::unsetenv(v);
  }
  static constexpr const char* kVars[] = {"ROS_DOMAIN_ID", "ROS_LOCALHOST_ONLY",
                                          "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_STATIC_PEERS",
                                          "CYCLONEDDS_URI"};
};

TEST_F(Ros2Environment, DomainIdAsRclReadsIt) {
  EXPECT_EQ(Discovery::fromEnvironment(Distro::kHumble).domain_id, 0u);
  ::setenv("ROS_DOMAIN_ID", "42", 1);
  EXPECT_EQ(Discovery::fromEnvironment(Distro::kHumble).domain_id, 42u);
  ::setenv("ROS_DOMAIN_ID", "0x10", 1);  // strtoul with base 0
  EXPECT_EQ(Discovery::fromEnvironment(Distro::kHumble).domain_id, 16u);
  ::setenv("ROS_DOMAIN_ID", "232", 1);
  EXPECT_EQ(Discovery::fromEnvironment(Distro::kHumble).domain_id, 232u);
  for (const char* bad : {"233", "-1", "abc", "12x"}) {
    ::setenv("ROS_DOMAIN_ID", bad, 1);
    EXPECT_THROW(Discovery::fromEnvironment(Distro::kHumble), Error) << bad;
  }
}

TEST_F(Ros2Environment, DiscoveryConfigurationAsRmwCycloneddsWritesIt) {
  ::setenv("CYCLONEDDS_URI", "file:///etc/cyclone.xml", 1);
  EXPECT_EQ(Discovery::fromEnvironment(Distro::kHumble).cycloneConfig(), "file:///etc/cyclone.xml");
  ::setenv("ROS_LOCALHOST_ONLY", "1", 1);
  EXPECT_EQ(Discovery::fromEnvironment(Distro::kHumble).cycloneConfig(),
            "<CycloneDDS><Domain><General><Interfaces><NetworkInterface address=\"127.0.0.1\"/>"
            "</Interfaces></General></Domain></CycloneDDS>,file:///etc/cyclone.xml");
  ::unsetenv("ROS_LOCALHOST_ONLY");
  ::unsetenv("CYCLONEDDS_URI");
  // Jazzy: SUBNET by default.
  EXPECT_EQ(Discovery::fromEnvironment(Distro::kJazzy).cycloneConfig(),
            "<CycloneDDS><Domain><Discovery><ParticipantIndex>auto</ParticipantIndex>"
            "<MaxAutoParticipantIndex>32</MaxAutoParticipantIndex></Discovery></Domain>"
            "</CycloneDDS>,");
  ::setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST", 1);
  ::setenv("ROS_STATIC_PEERS", "10.0.0.2;robot.local", 1);
  EXPECT_EQ(Discovery::fromEnvironment(Distro::kJazzy).cycloneConfig(),
            "<CycloneDDS><Domain><General><AllowMulticast>false</AllowMulticast></General>"
            "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>32"
            "</MaxAutoParticipantIndex><Peers><Peer address=\"localhost\"/><Peer "
            "address=\"10.0.0.2\"/><Peer address=\"robot.local\"/></Peers></Discovery></Domain>"
            "</CycloneDDS>,");
  ::setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "SYSTEM_DEFAULT", 1);
  EXPECT_EQ(Discovery::fromEnvironment(Distro::kJazzy).cycloneConfig(), "");
  ::setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "EVERYWHERE", 1);
  EXPECT_THROW(Discovery::fromEnvironment(Distro::kJazzy), Error);
  EXPECT_THROW(parseDistro("noetic"), Error);
  EXPECT_EQ(parseDistro("iron"), Distro::kJazzy);  // the 16-byte Gid since Iron
}

TEST(Ros2Qos, EveryPolicyRmwSetsIsSetExplicitly) {
  for (const QosProfile& p : {kQosDefault, kQosSensorData, kQosLatched}) {
    dds_qos_t* q = makeQos(p);
    dds_history_kind_t hk;
    int32_t depth;
    ASSERT_TRUE(dds_qget_history(q, &hk, &depth));
    EXPECT_EQ(hk, DDS_HISTORY_KEEP_LAST);
    EXPECT_EQ(depth, p.depth);
    dds_reliability_kind_t rk;
    dds_duration_t blocking;
    ASSERT_TRUE(dds_qget_reliability(q, &rk, &blocking));
    EXPECT_EQ(rk, p.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT);
    dds_durability_kind_t dk;
    ASSERT_TRUE(dds_qget_durability(q, &dk));
    EXPECT_EQ(dk, p.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
    dds_duration_t d;
    ASSERT_TRUE(dds_qget_deadline(q, &d));
    EXPECT_EQ(d, DDS_INFINITY);
    ASSERT_TRUE(dds_qget_lifespan(q, &d));
    EXPECT_EQ(d, DDS_INFINITY);
    dds_liveliness_kind_t lk;
    ASSERT_TRUE(dds_qget_liveliness(q, &lk, &d));
    EXPECT_EQ(lk, DDS_LIVELINESS_AUTOMATIC);
    bool autodispose = true;
    ASSERT_TRUE(dds_qget_writer_data_lifecycle(q, &autodispose));
    EXPECT_FALSE(autodispose);
    dds_delete_qos(q);
  }
  EXPECT_EQ(kQosDefault.depth, 10);    // rmw_qos_profile_default
  EXPECT_EQ(kQosSensorData.depth, 5);  // rmw_qos_profile_sensor_data
  EXPECT_FALSE(kQosSensorData.reliable);
}

}  // namespace
}  // namespace proprio::ros2
