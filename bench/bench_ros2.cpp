// Latency of proprio_ros2 on a private DDS network (loopback, unicast discovery): the node with
// apps/ros2/config/iiwa14.yaml, 30 s of a simulated 1 kHz recording with collisions written at
// real time by a second participant, which takes the node's ~/state on a thread of its own.
// Prints, as the results object of docs/guide/formats.md, the node's own receive-to-publish
// time of each state (all, and during contacts) and the time from the client's write of a
// JointState to its receipt of that sample's state.
//   build/bin/proprio_bench_ros2 [seconds] [learned_models: default | none]
#include <cstdio>
#include <filesystem>

#include "dds_harness.h"
#include "proprio/sim/simulator.h"

int main(int argc, char** argv) {
  using namespace proprio;
  const double seconds = argc > 1 ? std::atof(argv[1]) : 30.0;
  const std::string learned = argc > 2 ? argv[2] : "default";
  const std::string work = (std::filesystem::temp_directory_path() / "proprio_bench_ros2").string();
  std::filesystem::remove_all(work);
  std::filesystem::create_directories(work);
  const uint32_t domain = ros2test::privateNetwork();
  auto node = ros2test::launchNode(
      PROPRIO_ROS2_NODE, std::string(PROPRIO_ROS2_CONFIG) + "/iiwa14.yaml",
      {"-p", "joint_states_topic:=/bench/joint_states", "-p", "learned_models:=" + learned},
      work + "/node.log");
  ros2test::Client client(domain, "/bench/joint_states", "/proprio");
  if (!client.waitMatched(60.0)) {
    std::fprintf(stderr, "bench_ros2: the node did not match:\n%s\n", node->log().c_str());
    return 1;
  }
  const RobotModel model = RobotModel::load("iiwa14");
  SimulationOptions so;
  so.scenario = "mixed";
  so.duration_s = seconds;
  so.seed = 3;
  std::fprintf(stderr, "bench_ros2: simulating %.0f s ...\n", seconds);
  const Recording rec = simulate(model, "iiwa14", so);
  const std::vector<rostest::Message> msgs = rostest::messagesOf(model, rec, "lbr_A");
  std::fprintf(stderr, "bench_ros2: writing %zu messages at 1 kHz ...\n", msgs.size());
  client.play(msgs, 1.0);
  client.waitStates(msgs.size(), 30.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  node->stop();
  const std::vector<double> in_node = client.inNodeUs(), c2c = client.clientToClientUs(),
                            c2c_contact = client.clientToClientContactUs();
  size_t events = 0;
  for (const auto& e : client.events()) events += e.phase == 2;
  // The node's own summary, with its latency during contacts.
  const std::string log = node->log();
  const size_t k = log.find("during contacts ");
  const std::string during =
      k == std::string::npos ? "" : log.substr(k + 16, log.find('\n', k) - k - 16);
  auto q = ros2test::quantile;
  std::printf("{\"rows\": [\n");
  const char* fmt =
      "  {\"task\": \"timing\", \"method\": \"ros2_node\", \"metric\": \"%s\", \"value\": %.1f, "
      "\"paper\": null, \"n\": %zu, \"scenario\": \"learned_models=%s\"}%s\n";
  const char* l = learned.c_str();
  std::printf(fmt, "in_node_us_median", q(in_node, 0.5), in_node.size(), l, ",");
  std::printf(fmt, "in_node_us_p99", q(in_node, 0.99), in_node.size(), l, ",");
  std::printf(fmt, "in_node_us_max", q(in_node, 1.0), in_node.size(), l, ",");
  std::printf(fmt, "client_to_client_us_median", q(c2c, 0.5), c2c.size(), l, ",");
  std::printf(fmt, "client_to_client_us_p99", q(c2c, 0.99), c2c.size(), l, ",");
  std::printf(fmt, "client_to_client_us_max", q(c2c, 1.0), c2c.size(), l, ",");
  std::printf(fmt, "client_to_client_contact_us_median", q(c2c_contact, 0.5), c2c_contact.size(), l,
              ",");
  std::printf(fmt, "client_to_client_contact_us_max", q(c2c_contact, 1.0), c2c_contact.size(), l,
              "");
  std::printf("]}\n");
  std::fprintf(stderr,
               "bench_ros2: %zu of %zu states received, %zu events; node during contacts: %s\n",
               in_node.size(), msgs.size(), events, during.c_str());
  return in_node.size() == msgs.size() ? 0 : 1;
}
