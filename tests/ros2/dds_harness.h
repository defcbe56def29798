// A private ROS 2 network for tests and benchmarks: loopback with unicast discovery (CI may
// have no multicast), a domain of its own per process, proprio_ros2 as a child process, and a
// second participant with its own hand-written types (test_types.idl) that plays JointState
// messages into the node and collects what it publishes on a thread of its own.
#pragma once

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "support/live_stream.h"
#include "test_types.h"

namespace proprio::ros2test {

using Clock = std::chrono::steady_clock;

// Loopback only, unicast discovery.
inline const char* kLoopback =
    "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto"
    "</ParticipantIndex><Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain>"
    "</CycloneDDS>";

/// Sets CYCLONEDDS_URI to loopback and ROS_DOMAIN_ID to one of this process's; returns it.
inline uint32_t privateNetwork() {
  ::setenv("CYCLONEDDS_URI", kLoopback, 1);
  const uint32_t domain = 1 + static_cast<uint32_t>(::getpid()) % 200;
  ::setenv("ROS_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  ::unsetenv("ROS_LOCALHOST_ONLY");
  ::unsetenv("ROS_AUTOMATIC_DISCOVERY_RANGE");
  ::unsetenv("ROS_DISTRO");
  return domain;
}

/// QoS for the test's endpoints: keep last `depth`, the rest as given.
inline dds_qos_t* testQos(bool reliable, int depth, bool transient_local = false) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_INFINITY);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, depth);
  dds_qset_durability(q,
                      transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  return q;
}

/// An event as the client received it.
struct ReceivedEvent {
  int phase = 0, id = 0, link = 0;
  double t_start = 0, t_end = 0;
  bool has_point = false, has_rise = false, has_point_sd = false;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double rise = 0, point_sd = 0;
  std::string json, method, frame;
};

/// The test's participant: a JointState writer (reliable), readers of the node's state and
/// events, and a thread that takes them as they arrive.
class Client {
 public:
  Client(uint32_t domain, const std::string& input_topic, const std::string& node) {
    pp_ = dds_create_participant(domain, nullptr, nullptr);
    if (pp_ < 0) throw std::runtime_error("cannot create the test's participant");
    const dds_entity_t js = dds_create_topic(pp_, &sensor_msgs_msg_dds__JointState__desc,
                                             ("rt" + input_topic).c_str(), nullptr, nullptr);
    dds_qos_t* wq = testQos(true, 100000);
    js_w_ = dds_create_writer(pp_, js, wq, nullptr);
    dds_delete_qos(wq);
    const dds_entity_t st = dds_create_topic(pp_, &proprio_msgs_msg_dds__CollisionState__desc,
                                             ("rt" + node + "/state").c_str(), nullptr, nullptr);
    const dds_entity_t ev = dds_create_topic(pp_, &proprio_msgs_msg_dds__CollisionEvent__desc,
                                             ("rt" + node + "/events").c_str(), nullptr, nullptr);
    dds_qos_t* rq = testQos(true, 100000);
    state_r_ = dds_create_reader(pp_, st, rq, nullptr);
    event_r_ = dds_create_reader(pp_, ev, rq, nullptr);
    // The same topics again, taken as the serialized bytes that came over the wire.
    state_raw_r_ = dds_create_reader(pp_, st, rq, nullptr);
    event_raw_r_ = dds_create_reader(pp_, ev, rq, nullptr);
    dds_delete_qos(rq);
    receiver_ = std::thread([this] { receive(); });
  }
  ~Client() {
    stop_ = true;
    receiver_.join();
    dds_delete(pp_);
  }
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  dds_entity_t participant() const { return pp_; }

  /// The node's reader of our JointState and its writers of state and events are matched.
  bool waitMatched(double timeout_s) {
    const auto end = Clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1e3));
    while (Clock::now() < end) {
      dds_publication_matched_status_t pm;
      dds_subscription_matched_status_t s1, s2, s3, s4;
      dds_get_publication_matched_status(js_w_, &pm);
      dds_get_subscription_matched_status(state_r_, &s1);
      dds_get_subscription_matched_status(event_r_, &s2);
      dds_get_subscription_matched_status(state_raw_r_, &s3);
      dds_get_subscription_matched_status(event_raw_r_, &s4);
      if (pm.current_count > 0 && s1.current_count > 0 && s2.current_count > 0 &&
          s3.current_count > 0 && s4.current_count > 0)
        return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  /// Plays the messages at `speed` times their own pace, stamps offset by `stamp_offset`.
  void play(const std::vector<rostest::Message>& msgs, double stamp_offset, double speed = 1.0) {
    const Clock::time_point t0 = Clock::now();
    std::vector<char*> names;
    char frame[] = "";
    for (const rostest::Message& m : msgs) {
      std::this_thread::sleep_until(
          t0 + std::chrono::microseconds(static_cast<long>((m.t - msgs.front().t) * 1e6 / speed)));
      sensor_msgs_msg_dds__JointState_ js{};
      const long long ns = std::llround((stamp_offset + m.t) * 1e9);
      js.header.stamp = {static_cast<int32_t>(ns / 1000000000),
                         static_cast<uint32_t>(ns % 1000000000)};
      js.header.frame_id = frame;
      names.clear();
      for (const auto& n : m.names) names.push_back(const_cast<char*>(n.c_str()));
      js.name = {static_cast<uint32_t>(names.size()), static_cast<uint32_t>(names.size()),
                 names.data(), false};
      auto seq = [](const std::vector<double>& v) {
        return dds_sequence_double{static_cast<uint32_t>(v.size()), static_cast<uint32_t>(v.size()),
                                   const_cast<double*>(v.data()), false};
      };
      js.position = seq(m.position);
      js.velocity = seq(m.velocity);
      js.effort = seq(m.effort);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        sent_[ns] = Clock::now();
      }
      dds_write(js_w_, &js);
    }
  }

  /// Waits until `states` states came (or the time is up).
  bool waitStates(size_t states, double timeout_s) {
    const auto end = Clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1e3));
    while (Clock::now() < end) {
      if (stateCount() >= states) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }

  size_t stateCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return states_;
  }
  std::vector<ReceivedEvent> events() {
    std::lock_guard<std::mutex> lock(mutex_);
    return events_;
  }
  /// Each state's tau_ext, in order of arrival.
  std::vector<std::vector<double>> tauExt() {
    std::lock_guard<std::mutex> lock(mutex_);
    return tau_ext_;
  }
  /// The node's own receive-to-publish time of each state, us.
  std::vector<double> inNodeUs() {
    std::lock_guard<std::mutex> lock(mutex_);
    return in_node_us_;
  }
  /// From our write of a JointState to our receipt of its state, us.
  std::vector<double> clientToClientUs() {
    std::lock_guard<std::mutex> lock(mutex_);
    return client_us_;
  }
  /// The first 1000 states' and every event's bytes as they came (encapsulation header first).
  std::vector<std::vector<unsigned char>> rawStates() {
    std::lock_guard<std::mutex> lock(mutex_);
    return raw_states_;
  }
  std::vector<std::vector<unsigned char>> rawEvents() {
    std::lock_guard<std::mutex> lock(mutex_);
    return raw_events_;
  }
  /// The same, for the states of samples over a threshold or inside an event.
  std::vector<double> clientToClientContactUs() {
    std::lock_guard<std::mutex> lock(mutex_);
    return client_contact_us_;
  }

 private:
  void receive() {
    const dds_entity_t ws = dds_create_waitset(pp_);
    const dds_entity_t c1 = dds_create_readcondition(state_r_, DDS_ANY_STATE);
    const dds_entity_t c2 = dds_create_readcondition(event_r_, DDS_ANY_STATE);
    dds_waitset_attach(ws, c1, 0);
    dds_waitset_attach(ws, c2, 1);
    const dds_entity_t c3 = dds_create_readcondition(state_raw_r_, DDS_ANY_STATE);
    const dds_entity_t c4 = dds_create_readcondition(event_raw_r_, DDS_ANY_STATE);
    dds_waitset_attach(ws, c3, 2);
    dds_waitset_attach(ws, c4, 3);
    void* s[256] = {nullptr};
    dds_sample_info_t si[256];
    while (!stop_) {
      dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(50));
      dds_return_t n;
      while ((n = dds_take(state_r_, s, si, 256, 256)) > 0) {
        const Clock::time_point now = Clock::now();
        std::lock_guard<std::mutex> lock(mutex_);
        for (int i = 0; i < n; ++i) {
          if (!si[i].valid_data) continue;
          const auto* m = static_cast<const proprio_msgs_msg_dds__CollisionState_*>(s[i]);
          ++states_;
          in_node_us_.push_back(m->latency_us);
          tau_ext_.emplace_back(m->tau_ext._buffer, m->tau_ext._buffer + m->tau_ext._length);
          const long long ns = m->header.stamp.sec * 1000000000LL + m->header.stamp.nanosec;
          const auto it = sent_.find(ns);
          if (it == sent_.end()) continue;
          const double us = std::chrono::duration<double, std::micro>(now - it->second).count();
          client_us_.push_back(us);
          if (m->over_threshold || m->event_id != 0) client_contact_us_.push_back(us);
        }
        dds_return_loan(state_r_, s, n);
      }
      while ((n = dds_take(event_r_, s, si, 256, 256)) > 0) {
        std::lock_guard<std::mutex> lock(mutex_);
        for (int i = 0; i < n; ++i) {
          if (!si[i].valid_data) continue;
          const auto* m = static_cast<const proprio_msgs_msg_dds__CollisionEvent_*>(s[i]);
          ReceivedEvent e;
          e.phase = m->phase;
          e.id = static_cast<int>(m->id);
          e.link = m->link;
          e.t_start = m->t_start;
          e.t_end = m->t_end;
          e.has_point = m->has_point;
          e.point = Eigen::Vector3d(m->point.x, m->point.y, m->point.z);
          e.has_rise = m->has_rise;
          e.rise = m->rise;
          e.has_point_sd = m->has_point_sd;
          e.point_sd = m->point_sd;
          e.json = m->json;
          e.method = m->method;
          e.frame = m->header.frame_id;
          events_.push_back(e);
        }
        dds_return_loan(event_r_, s, n);
      }
      takeRaw(state_raw_r_, raw_states_, 1000);
      takeRaw(event_raw_r_, raw_events_, 1000000);
    }
    dds_delete(ws);
  }

  void takeRaw(dds_entity_t reader, std::vector<std::vector<unsigned char>>& out, size_t keep) {
    ddsi_serdata* sd[64];
    dds_sample_info_t si[64];
    dds_return_t n;
    while ((n = dds_takecdr(reader, sd, 64, si, DDS_ANY_STATE)) > 0) {
      std::lock_guard<std::mutex> lock(mutex_);
      for (int i = 0; i < n; ++i) {
        if (si[i].valid_data && out.size() < keep) {
          std::vector<unsigned char> b(ddsi_serdata_size(sd[i]));
          ddsi_serdata_to_ser(sd[i], 0, b.size(), b.data());
          out.push_back(std::move(b));
        }
        ddsi_serdata_unref(sd[i]);
      }
    }
  }

  dds_entity_t pp_ = 0, js_w_ = 0, state_r_ = 0, event_r_ = 0, state_raw_r_ = 0, event_raw_r_ = 0;
  std::thread receiver_;
  volatile bool stop_ = false;
  std::mutex mutex_;
  std::map<long long, Clock::time_point> sent_;
  size_t states_ = 0;
  std::vector<ReceivedEvent> events_;
  std::vector<double> in_node_us_, client_us_, client_contact_us_;
  std::vector<std::vector<unsigned char>> raw_states_, raw_events_;
  std::vector<std::vector<double>> tau_ext_;
};

/// proprio_ros2 with `params_file` and then `args` after --ros-args, its output to `log`.
inline std::unique_ptr<rostest::Process> launchNode(const std::string& node_binary,
                                                    const std::string& params_file,
                                                    const std::vector<std::string>& args,
                                                    const std::string& log) {
  std::vector<std::string> argv = {node_binary, "--ros-args", "--params-file", params_file};
  argv.insert(argv.end(), args.begin(), args.end());
  return std::make_unique<rostest::Process>(argv, log);
}

/// The q-quantile of v (NaN when empty).
inline double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

}  // namespace proprio::ros2test
