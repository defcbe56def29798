// Latency of proprio_node in a real ROS 1 system: a private roscore, the node from
// iiwa14.launch, 30 s of a simulated 1 kHz recording with collisions published at real time.
// Prints, as the results object of docs/guide/formats.md, the node's own receive-to-publish time of
// each ~state message and the publish-to-receive time seen by a client on the same machine.
//   build/bin/proprio_bench_ros [seconds] [learned_models: default | none]
#include <cstdio>

#include "proprio/sim/simulator.h"
#include "ros_harness.h"

int main(int argc, char** argv) {
  using namespace proprio;
  const double seconds = argc > 1 ? std::atof(argv[1]) : 30.0;
  const std::string learned = argc > 2 ? argv[2] : "default";
  const std::string work = (std::filesystem::temp_directory_path() / "proprio_bench_ros").string();
  std::filesystem::remove_all(work);
  rostest::RosMaster master(work);
  auto node = rostest::launchNode(
      "iiwa14.launch", {"joint_states:=/bench/joint_states", "learned_models:=" + learned},
      work + "/node.log");
  rostest::NodeClient client("/proprio", "/bench/joint_states");
  if (!client.waitConnected(60.0)) {
    std::fprintf(stderr, "bench_ros: the node did not connect:\n%s\n", node->log().c_str());
    return 1;
  }
  const RobotModel model = RobotModel::load("iiwa14");
  SimulationOptions so;
  so.scenario = "mixed";
  so.duration_s = seconds;
  so.seed = 3;
  std::fprintf(stderr, "bench_ros: simulating %.0f s ...\n", seconds);
  const Recording rec = simulate(model, "iiwa14", so);
  const std::vector<rostest::Message> msgs = rostest::messagesOf(model, rec);
  std::fprintf(stderr, "bench_ros: publishing %zu messages at 1 kHz ...\n", msgs.size());
  client.play(msgs, 1.0);
  client.waitStates(msgs.size(), 30.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto states = client.states();
  std::vector<double> in_node, round_trip = client.roundTripUs();
  for (const auto& s : states) in_node.push_back(s.latency_us);
  auto q = [](std::vector<double> v, double p) -> double {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))];
  };
  size_t events = 0;
  for (const auto& e : client.events()) events += e.phase == e.ENDED;
  std::printf("{\"rows\": [\n");
  const char* fmt =
      "  {\"task\": \"timing\", \"method\": \"ros_node\", \"metric\": \"%s\", \"value\": %.1f, "
      "\"paper\": null, \"n\": %zu, \"scenario\": \"learned_models=%s\"}%s\n";
  const char* l = learned.c_str();
  std::printf(fmt, "in_node_us_median", q(in_node, 0.5), in_node.size(), l, ",");
  std::printf(fmt, "in_node_us_p99", q(in_node, 0.99), in_node.size(), l, ",");
  std::printf(fmt, "in_node_us_max", q(in_node, 1.0), in_node.size(), l, ",");
  std::printf(fmt, "publish_to_receive_us_median", q(round_trip, 0.5), round_trip.size(), l, ",");
  std::printf(fmt, "publish_to_receive_us_p99", q(round_trip, 0.99), round_trip.size(), l, ",");
  std::printf(fmt, "publish_to_receive_us_max", q(round_trip, 1.0), round_trip.size(), l, "");
  std::printf("]}\n");
  std::fprintf(stderr, "bench_ros: %zu of %zu states received, %zu events\n", states.size(),
               msgs.size(), events);
  return states.size() == msgs.size() ? 0 : 1;
}
