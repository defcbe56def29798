// What the ROS 1 and ROS 2 node tests share: a child process, a recording as joint-state
// messages, and the core library over the same messages as a node runs it (the expectation).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "proprio/core/dynamics.h"
#include "proprio/core/live_input.h"
#include "proprio/core/monitor.h"
#include "proprio/core/recording.h"
#include "proprio/core/rise.h"
#include "proprio/core/robot_model.h"
#include "proprio/localization/event_localizer.h"

extern char** environ;

namespace proprio::rostest {

/// A child process with stdout and stderr to a log file; killed (SIGINT, then SIGKILL) on stop.
class Process {
 public:
  Process(const std::vector<std::string>& argv, const std::string& log) : log_(log) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);  // own group: stop kills children
    posix_spawnattr_setpgroup(&attr, 0);
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawnp(&pid_, args[0], &fa, &attr, args.data(), environ) != 0)
      throw std::runtime_error("cannot start " + argv[0]);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
  }
  ~Process() { stop(); }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  /// Still running?
  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      status_ = status;
      return false;
    }
    return true;
  }
  /// The exit code once it ended by itself; -1 while it runs or after a signal.
  int exitCode() const { return status_ >= 0 && WIFEXITED(status_) ? WEXITSTATUS(status_) : -1; }
  void stop() {
    if (!running()) return;
    ::kill(-pid_, SIGINT);
    for (int i = 0; i < 100 && running(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (running()) ::kill(-pid_, SIGKILL);
    int status = 0;
    if (pid_ > 0) ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }
  std::string log() const {
    std::ifstream in(log_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  pid_t pid_ = -1;
  int status_ = -1;
  std::string log_;
};

struct Message {
  double t = 0.0;
  std::vector<std::string> names;
  std::vector<double> position, velocity, effort;
};

/// A recording's samples as JointState messages named `prefix`1..n (iiwa_stack's names).
inline std::vector<Message> messagesOf(const RobotModel& model, const Recording& rec,
                                       const std::string& prefix = "iiwa_joint_") {
  std::vector<Message> msgs;
  for (const Sample& s : rec.samples) {
    Message m;
    m.t = s.t;
    for (int j = 0; j < model.dof(); ++j) {
      m.names.push_back(prefix + std::to_string(j + 1));
      m.position.push_back(s.q[j]);
      m.velocity.push_back(s.dq[j]);
      m.effort.push_back(s.tau[j]);
    }
    msgs.push_back(std::move(m));
  }
  return msgs;
}

// The core library over the same messages, as the node runs it (the expectation).
struct Expected {
  size_t states = 0;
  struct Ev {
    int id, link;
    double t_start, t_end;
    double rise;            // NaN: none
    Eigen::Vector3d point;  // NaN: none
    double point_sd;        // NaN: none
  };
  std::vector<Ev> ended;
};

inline Expected runOffline(const RobotModel& model, const std::vector<Message>& msgs,
                           double stamp_offset = 1000.0) {
  LiveInput input(model);
  CollisionMonitor monitor(model);
  EventLocalizerOptions eo;
  eo.rise.observer_gain = observerLagGain(monitor.options());
  EventLocalizer loc(model, monitor.options().detector.thresholds, eo);
  Expected x;
  for (const Message& m : msgs) {
    // The node sees the stamps, which have nanoseconds.
    const double t = static_cast<double>(std::llround((stamp_offset + m.t) * 1e9)) / 1e9;
    const LiveVerdict v = input.jointState(t, m.names, m.position, m.velocity, m.effort);
    if (!v.accept) continue;
    if (v.reset) {
      monitor.reset();
      loc.reset();
    }
    const MonitorOutput& out = monitor.update(input.sample());
    if (out.status != Status::kOk && out.status != Status::kWarmingUp) continue;
    ++x.states;
    // Every sample, quiet ones too: the localizer measures the noise and each event's
    // baseline on them.
    const bool est = loc.update(input.sample(), out);
    if (out.status != Status::kOk || out.event == nullptr) continue;
    if (out.detection.transition == Transition::kEnded) {
      const bool located = est && loc.estimate().valid;
      x.ended.push_back({out.event->id, located ? loc.estimate().link : out.event->link,
                         out.event->t_start, out.event->t_end,
                         located ? loc.estimate().rise_s : NAN,
                         located ? loc.estimate().point : Eigen::Vector3d::Constant(NAN),
                         located ? loc.estimate().point_sd_m : NAN});
    }
  }
  return x;
}

/// `count` samples at 1 kHz of the iiwa 14 at rest in one pose, effort = its gravity torque.
inline std::vector<Message> restingStates(const RobotModel& model, int count,
                                          const std::string& prefix = "iiwa_joint_") {
  Dynamics dyn(model);
  JointVector q(7), g;
  q << 0.2, 0.5, -0.3, -1.2, 0.4, 0.7, 0.1;
  dyn.updateKinematics(q);
  dyn.gravity(g);
  std::vector<Message> msgs;
  for (int i = 0; i < count; ++i) {
    Message m;
    m.t = 0.001 * i;
    for (int j = 0; j < 7; ++j) {
      m.names.push_back(prefix + std::to_string(j + 1));
      m.position.push_back(q[j]);
      m.velocity.push_back(0.0);
      m.effort.push_back(g[j]);
    }
    msgs.push_back(m);
  }
  return msgs;
}

/// The iiwa 14's URDF (at `path`) with link 7's collision a mesh that no package holds (proprio
/// makes it a capsule and says so), as a robot description a node is given.
inline std::string iiwaUrdfWithMissingMesh(const std::string& path) {
  std::ifstream in(path);
  std::string urdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t link7 = urdf.find("<link name=\"link7\">");
  if (link7 == std::string::npos) throw std::runtime_error("no link7 in the iiwa 14's URDF");
  const size_t from = urdf.find("<collision>", link7), to = urdf.find("</link>", link7);
  urdf.replace(from, to - from,
               "<collision><geometry><mesh filename=\"package://no_such_description/l7.stl\"/>"
               "</geometry></collision>");
  return urdf;
}

}  // namespace proprio::rostest
