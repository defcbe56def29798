// A private ROS 1 system for tests and benchmarks: roscore on a free port, proprio's node from
// its launch file, and a client that plays JointState messages into it and collects what the
// node publishes. Real processes and real topics, no mocks.
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <proprio_msgs/CollisionEvent.h>
#include <proprio_msgs/CollisionState.h>
#include <proprio_msgs/ReactionCommand.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"
#include "support/live_stream.h"

namespace proprio::rostest {

inline int freePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0)
    throw std::runtime_error("cannot find a free port");
  ::close(fd);
  return ntohs(a.sin_port);
}

/// roscore on a free port; this process's ROS client is initialised against it.
class RosMaster {
 public:
  explicit RosMaster(const std::string& work_dir) {
    namespace fs = std::filesystem;
    fs::create_directories(work_dir);
    const int port = freePort();
    const std::string uri = "http://127.0.0.1:" + std::to_string(port);
    ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
    ::setenv("ROS_IP", "127.0.0.1", 1);
    ::unsetenv("ROS_HOSTNAME");
    ::setenv("ROS_HOME", work_dir.c_str(), 1);
    ::setenv("ROS_LOG_DIR", (work_dir + "/log").c_str(), 1);
    // roslaunch and roscore are Debian's Python programs: keep a user's Python out of them.
    ::unsetenv("PYTHONHOME");
    const std::string path =
        std::string("/usr/bin:") + (std::getenv("PATH") ? std::getenv("PATH") : "");
    ::setenv("PATH", path.c_str(), 1);
    const std::string pkg = PROPRIO_ROS_DEVEL;
    ::setenv("ROS_PACKAGE_PATH", pkg.c_str(), 1);
    ::setenv("PYTHONPATH", (pkg + "/python").c_str(), 1);
    core_ = std::make_unique<Process>(
        std::vector<std::string>{"roscore", "-p", std::to_string(port)}, work_dir + "/roscore.log");
    int argc = 0;
    ros::init(argc, nullptr, "proprio_test",
              ros::init_options::AnonymousName | ros::init_options::NoSigintHandler);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (!ros::master::check()) {
      if (std::chrono::steady_clock::now() > deadline || !core_->running())
        throw std::runtime_error("roscore did not come up on " + uri + ":\n" + core_->log());
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    spinner_ = std::make_unique<ros::AsyncSpinner>(1);
    spinner_->start();
  }
  ~RosMaster() {
    spinner_->stop();
    ros::shutdown();
    core_->stop();
  }

 private:
  std::unique_ptr<Process> core_;
  std::unique_ptr<ros::AsyncSpinner> spinner_;
};

/// One message to play: a JointState in whatever shape a test wants.
/// Collects the node's ~state and ~events; plays messages into its input topic.
class NodeClient {
 public:
  NodeClient(const std::string& node, const std::string& input_topic) {
    ros::NodeHandle nh;
    pub_ = nh.advertise<sensor_msgs::JointState>(input_topic, 100000);
    state_sub_ = nh.subscribe(node + "/state", 100000, &NodeClient::onState, this,
                              ros::TransportHints().tcpNoDelay());
    event_sub_ = nh.subscribe(node + "/events", 10000, &NodeClient::onEvent, this,
                              ros::TransportHints().tcpNoDelay());
    reaction_sub_ = nh.subscribe(node + "/reaction", 100000, &NodeClient::onReaction, this,
                                 ros::TransportHints().tcpNoDelay());
    input_topic_ = input_topic;
  }

  /// Waits until the node and this client are connected both ways.
  bool waitConnected(double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(static_cast<int>(1000 * timeout_s));
    while (std::chrono::steady_clock::now() < deadline) {
      if (pub_.getNumSubscribers() > 0 && state_sub_.getNumPublishers() > 0 &&
          event_sub_.getNumPublishers() > 0)
        return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  /// A new publisher on the same topic, as when the robot driver restarts.
  bool restartPublisher(double timeout_s) {
    pub_.shutdown();
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    pub_ = ros::NodeHandle().advertise<sensor_msgs::JointState>(input_topic_, 100000);
    return waitConnected(timeout_s);
  }

  /// Publishes at `speed` × the messages' own rate (stamps = offset + t).
  void play(const std::vector<Message>& msgs, double speed, double stamp_offset = 1000.0) {
    const auto start = std::chrono::steady_clock::now();
    const double t0 = msgs.empty() ? 0.0 : msgs.front().t;
    for (const Message& m : msgs) {
      const auto due = start + std::chrono::microseconds(
                                   static_cast<long>(1e6 * std::max(0.0, m.t - t0) / speed));
      std::this_thread::sleep_until(due);
      sensor_msgs::JointState js;
      js.header.stamp.fromNSec(static_cast<uint64_t>(std::llround((stamp_offset + m.t) * 1e9)));
      js.name = m.names;
      js.position = m.position;
      js.velocity = m.velocity;
      js.effort = m.effort;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        sent_[js.header.stamp.toNSec()] = std::chrono::steady_clock::now();
      }
      pub_.publish(js);
    }
  }

  /// Waits until `n` states have arrived (or the timeout).
  bool waitStates(size_t n, double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(static_cast<int>(1000 * timeout_s));
    while (std::chrono::steady_clock::now() < deadline) {
      if (stateCount() >= n) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return stateCount() >= n;
  }
  size_t stateCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return states_.size();
  }
  std::vector<proprio_msgs::CollisionState> states() {
    std::lock_guard<std::mutex> lock(mutex_);
    return states_;
  }
  std::vector<proprio_msgs::CollisionEvent> events() {
    std::lock_guard<std::mutex> lock(mutex_);
    return events_;
  }
  std::vector<proprio_msgs::ReactionCommand> reactions() {
    std::lock_guard<std::mutex> lock(mutex_);
    return reactions_;
  }
  /// Publish-to-receive time of each state whose input this client sent, µs.
  std::vector<double> roundTripUs() {
    std::lock_guard<std::mutex> lock(mutex_);
    return round_trip_us_;
  }
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    states_.clear();
    events_.clear();
    reactions_.clear();
    round_trip_us_.clear();
    sent_.clear();
  }

 private:
  void onState(const proprio_msgs::CollisionState::ConstPtr& m) {
    const auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    states_.push_back(*m);
    const auto it = sent_.find(m->header.stamp.toNSec());
    if (it != sent_.end())
      round_trip_us_.push_back(std::chrono::duration<double, std::micro>(now - it->second).count());
  }
  void onEvent(const proprio_msgs::CollisionEvent::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    events_.push_back(*m);
  }

  void onReaction(const proprio_msgs::ReactionCommand::ConstPtr& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    reactions_.push_back(*m);
  }

  ros::Publisher pub_;
  ros::Subscriber state_sub_, event_sub_, reaction_sub_;
  std::vector<proprio_msgs::ReactionCommand> reactions_;
  std::string input_topic_;
  std::mutex mutex_;
  std::vector<proprio_msgs::CollisionState> states_;
  std::vector<proprio_msgs::CollisionEvent> events_;
  std::map<uint64_t, std::chrono::steady_clock::time_point> sent_;
  std::vector<double> round_trip_us_;
};

/// roslaunch proprio_ros <launch> with arguments; the node's output goes to `log`.
inline std::unique_ptr<Process> launchNode(const std::string& launch_file,
                                           const std::vector<std::string>& args,
                                           const std::string& log) {
  std::vector<std::string> argv{"roslaunch", "proprio_ros", launch_file};
  argv.insert(argv.end(), args.begin(), args.end());
  return std::make_unique<Process>(argv, log);
}

}  // namespace proprio::rostest
