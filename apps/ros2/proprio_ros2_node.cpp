// proprio_ros2: the ROS 2 adapter over proprio's core, on Cyclone DDS without rclcpp. In:
// sensor_msgs/msg/JointState (position, velocity, effort = measured joint torque; best effort,
// which matches reliable and best-effort publishers), optionally the robot's own external-torque
// estimate (a JointState's effort, franka_ros2's FrankaRobotState or lbr_fri_ros2_stack's
// LBRState), and the robot's URDF from a robot_description
// topic (transient local). Out (reliable): ~/state per accepted sample, ~/events (start,
// updates, end), ~/wrench, ~/contact_point, ~/marker and ~/markers at each contact estimate,
// ~/reaction. Parameters: a ROS 2 parameter file (--ros-args --params-file), -p, -r remaps;
// docs/guide/ros2.md. Everything that decides anything lives in the library (LiveInput,
// CollisionPipeline); this file copies message fields in and out.
#include <dds/dds.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "dds_node.h"
#include "dds_util.h"
#include "proprio/core/error.h"
#include "proprio/core/live_input.h"
#include "proprio/pipeline/pipeline.h"
#include "proprio_ros2_types.h"
#include "ros_args.h"
#include "ros_common/node_runner.h"
#include "ros_common/node_settings.h"

namespace {

using Clock = std::chrono::steady_clock;
namespace r2 = proprio::ros2;
namespace rc = proprio::ros_common;

std::atomic<bool> g_stop{false};
void onSignal(int /*sig*/) { g_stop = true; }

void info(const std::string& s) { std::fprintf(stderr, "[INFO] proprio: %s\n", s.c_str()); }
void warn(const std::string& s) { std::fprintf(stderr, "[WARN] proprio: %s\n", s.c_str()); }

double stampSeconds(const builtin_interfaces_msg_dds__Time_& t) {
  return static_cast<double>(t.sec) + 1e-9 * static_cast<double>(t.nanosec);
}

builtin_interfaces_msg_dds__Time_ stampNow() {
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  return {static_cast<int32_t>(ns / 1000000000), static_cast<uint32_t>(ns % 1000000000)};
}

bool isZero(const builtin_interfaces_msg_dds__Time_& t) { return t.sec == 0 && t.nanosec == 0; }

// What carries the robot's own external-torque estimate (`external_torque_type`).
enum class ExternalKind : std::uint8_t { kJointState, kFranka, kLbr };

ExternalKind externalKind(const std::string& type) {
  if (type == "sensor_msgs/msg/JointState") return ExternalKind::kJointState;
  if (type == "franka_msgs/msg/FrankaRobotState") return ExternalKind::kFranka;
  if (type == "lbr_fri_idl/msg/LBRState") return ExternalKind::kLbr;
  throw proprio::Error("parameter external_torque_type: '" + type +
                       "' is not sensor_msgs/msg/JointState, franka_msgs/msg/FrankaRobotState or "
                       "lbr_fri_idl/msg/LBRState");
}

// A JointState's names and arrays as the library takes them (copied into buffers kept between
// messages: no allocation once their sizes are reached).
struct JointStateView {
  std::vector<std::string> names;
  std::vector<double> position, velocity, effort;
  void from(const sensor_msgs_msg_dds__JointState_& m) {
    names.resize(m.name._length);
    for (uint32_t i = 0; i < m.name._length; ++i) names[i].assign(m.name._buffer[i]);
    position.assign(m.position._buffer, m.position._buffer + m.position._length);
    velocity.assign(m.velocity._buffer, m.velocity._buffer + m.velocity._length);
    effort.assign(m.effort._buffer, m.effort._buffer + m.effort._length);
  }
};

// The robot: `robot_description_topic` names a topic carrying a URDF's text (std_msgs/String,
// transient local, as robot_state_publisher publishes it), which wins over `robot` (a built-in
// name or a model file).
proprio::RobotModel loadRobot(const r2::ParamStore& params, r2::DdsNode& node) {
  const std::string topic = params.value<std::string>("robot_description_topic", "");
  if (topic.empty()) return proprio::RobotModel::load(params.value<std::string>("robot", "iiwa14"));
  const double timeout = params.positive("robot_description_timeout", 10.0);
  const dds_entity_t rd = node.reader(&std_msgs_msg_dds__String__desc, topic, r2::kQosLatched);
  const std::string full = node.lastTopic();
  info("waiting up to " + std::to_string(timeout) + " s for the robot description on " + full);
  const dds_entity_t ws = dds_create_waitset(node.participant());
  const dds_entity_t cond = dds_create_readcondition(rd, DDS_ANY_STATE);
  dds_waitset_attach(ws, cond, 0);
  const Clock::time_point end = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                                   std::chrono::duration<double>(timeout));
  std::string text;
  while (text.empty() && !g_stop && Clock::now() < end) {
    dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
    void* samples[1] = {nullptr};
    dds_sample_info_t si[1];
    if (dds_take(rd, samples, si, 1, 1) > 0) {
      if (si[0].valid_data) text = static_cast<const std_msgs_msg_dds__String_*>(samples[0])->data;
      dds_return_loan(rd, samples, 1);
    }
  }
  dds_delete(ws);
  dds_delete(cond);
  dds_delete(rd);
  if (text.empty())
    throw proprio::Error("no robot description on " + full + " within " + std::to_string(timeout) +
                         " s (parameter robot_description_topic)");
  return rc::robotFromUrdfText(text, full);
}

// Receive-to-publish latencies, the last 100 000, and their summary.
struct Latencies {
  std::vector<float> v = std::vector<float>(100000);
  size_t n = 0;
  void add(float us) { v[n++ % v.size()] = us; }
  std::string summary() const {
    if (n == 0) return "none";
    std::vector<float> s(v.begin(), v.begin() + static_cast<long>(std::min(n, v.size())));
    std::sort(s.begin(), s.end());
    char buf[160];
    std::snprintf(buf, sizeof buf, "median %.1f us, p99 %.1f us, max %.1f us (last %zu)",
                  static_cast<double>(s[s.size() / 2]),
                  static_cast<double>(s[std::min(s.size() - 1, s.size() * 99 / 100)]),
                  static_cast<double>(s.back()), s.size());
    return buf;
  }
};

class CollisionNode {
 public:
  CollisionNode(r2::DdsNode& node, const r2::ParamStore& params)
      : node_(node), model_(loadRobot(params, node)) {
    for (const auto& note : model_.notes()) warn(model_.path() + ": " + note);
    const rc::NodeSettings ns = rc::readNodeSettings(params, model_);
    settings_ = ns;
    runner_ = std::make_unique<rc::NodeRunner>(model_, ns, warn);
    pipeline_ = &runner_->pipeline();
    if (pipeline_->learned()) info("learned models: " + pipeline_->learned()->describe());
    const int n = model_.dof();
    tau_ext_.resize(static_cast<size_t>(n));
    for (auto* v : {&q_ref_, &dq_ref_, &tau_, &damping_}) v->resize(static_cast<size_t>(n));
    frame_ = ns.frame_id;

    const r2::QosProfile out{true, ns.queue_size, false};
    state_w_ = node_.writer(&proprio_msgs_msg_dds__CollisionState__desc, "~/state", out);
    event_w_ =
        node_.writer(&proprio_msgs_msg_dds__CollisionEvent__desc, "~/events", r2::kQosDefault);
    wrench_w_ =
        node_.writer(&geometry_msgs_msg_dds__WrenchStamped__desc, "~/wrench", r2::kQosDefault);
    point_w_ = node_.writer(&geometry_msgs_msg_dds__PointStamped__desc, "~/contact_point",
                            r2::kQosDefault);
    marker_w_ =
        node_.writer(&visualization_msgs_msg_dds__Marker__desc, "~/marker", r2::kQosDefault);
    markers_w_ =
        node_.writer(&visualization_msgs_msg_dds__MarkerArray__desc, "~/markers", r2::kQosDefault);
    if (pipeline_->reaction()) {
      reaction_w_ = node_.writer(&proprio_msgs_msg_dds__ReactionCommand__desc, "~/reaction", out);
      info(std::string("reaction ") + proprio::toString(ns.pipeline.reaction.strategy) +
           " published on " + node_.lastTopic());
    }
    // Subscribed best effort: a best-effort reader matches reliable and best-effort writers.
    const r2::QosProfile in{false, ns.queue_size, false};
    js_r_ = node_.reader(&sensor_msgs_msg_dds__JointState__desc, ns.joint_states_topic, in);
    const std::string js_full = node_.lastTopic();
    std::string ext_full;
    if (!ns.external_torque_topic.empty()) {
      // franka_ros2's FrankaRobotState (tau_ext_hat_filtered, a JointState), lbr_fri_ros2_stack's
      // LBRState (external_torque, 7 joints in model order) or a JointState (effort).
      const std::string type =
          params.value<std::string>("external_torque_type", "sensor_msgs/msg/JointState");
      ext_kind_ = externalKind(type);
      if (ext_kind_ == ExternalKind::kLbr && n != 7)
        throw proprio::Error("parameter external_torque_type: LBRState carries 7 joints, robot " +
                             model_.name() + " has " + std::to_string(n));
      const dds_topic_descriptor_t* desc =
          ext_kind_ == ExternalKind::kFranka ? &franka_msgs_msg_dds__FrankaRobotState__desc
          : ext_kind_ == ExternalKind::kLbr  ? &lbr_fri_idl_msg_dds__LBRState__desc
                                             : &sensor_msgs_msg_dds__JointState__desc;
      ext_r_ = node_.reader(desc, ns.external_torque_topic, in);
      ext_full = node_.lastTopic() + " (" + type + ")";
    }
    node_.announce();
    info("robot " + model_.name() + " (" + std::to_string(n) + " joints), estimator " +
         ns.estimator + ", method " + pipeline_->method() + "; joint states on " + js_full +
         (ext_full.empty() ? "" : ", external torque on " + ext_full) + "; node " +
         node_.names().ns() + (node_.names().ns() == "/" ? "" : "/") + node_.names().node() +
         ", ROS 2 " + r2::toString(node_.distro()));
  }

  ~CollisionNode() {
    runner_->judgeModelFit();
    if (all_.n == 0) return;
    info(std::to_string(runner_->input().accepted()) +
         " samples accepted; latency receive-to-publish " + all_.summary() + "; during contacts " +
         contact_.summary());
  }

  // Until SIGINT/SIGTERM: every sample that arrives, in order.
  void spin() {
    const dds_entity_t ws = dds_create_waitset(node_.participant());
    const dds_entity_t js_cond = dds_create_readcondition(js_r_, DDS_ANY_STATE);
    dds_waitset_attach(ws, js_cond, 0);
    dds_entity_t ext_cond = 0;
    if (ext_r_ != 0) {
      ext_cond = dds_create_readcondition(ext_r_, DDS_ANY_STATE);
      dds_waitset_attach(ws, ext_cond, 1);
    }
    while (!g_stop) {
      dds_waitset_wait(ws, nullptr, 0, DDS_MSECS(100));
      drain();
    }
    dds_delete(ws);
  }

 private:
  static constexpr int kBatch = 64;

  // Every sample taken, the joint states and external torques merged in the order they were
  // written (their source time stamps): after the node was held up, a burst of both is seen as
  // it was sent, not all the estimates first.
  void drain() {
    for (;;) {
      void* js[kBatch] = {nullptr};
      void* ext[kBatch] = {nullptr};
      dds_sample_info_t js_info[kBatch];
      dds_sample_info_t ext_info[kBatch];
      const int n_js = std::max(0, static_cast<int>(dds_take(js_r_, js, js_info, kBatch, kBatch)));
      const int n_ext =
          ext_r_ != 0
              ? std::max(0, static_cast<int>(dds_take(ext_r_, ext, ext_info, kBatch, kBatch)))
              : 0;
      if (n_js == 0 && n_ext == 0) return;
      for (int a = 0, b = 0; a < n_js || b < n_ext;) {
        if (b < n_ext &&
            (a >= n_js || ext_info[b].source_timestamp <= js_info[a].source_timestamp)) {
          if (ext_info[b].valid_data) onExternalTorque(ext[b]);
          ++b;
        } else {
          if (js_info[a].valid_data)
            onJointState(*static_cast<const sensor_msgs_msg_dds__JointState_*>(js[a]));
          ++a;
        }
      }
      if (n_js > 0) dds_return_loan(js_r_, js, n_js);
      if (n_ext > 0) dds_return_loan(ext_r_, ext, n_ext);
    }
  }

  double timeOf(const builtin_interfaces_msg_dds__Time_& t) const {
    return isZero(t) ? stampSeconds(stampNow()) : stampSeconds(t);
  }

  void onExternalTorque(const void* sample) {
    double t = 0.0;
    if (ext_kind_ == ExternalKind::kLbr) {
      // FRI's time stamps are the robot controller's clock, not the joint states': the estimate
      // is taken as of the latest joint state (before the first, as of the first).
      const auto& m = *static_cast<const lbr_fri_idl_msg_dds__LBRState_*>(sample);
      ext_.names.clear();
      ext_.effort.assign(std::begin(m.external_torque), std::end(m.external_torque));
      if (!have_js_) {
        lbr_pending_ = true;
        return;
      }
      t = last_js_t_;
    } else {
      const sensor_msgs_msg_dds__JointState_& m =
          ext_kind_ == ExternalKind::kFranka
              ? static_cast<const franka_msgs_msg_dds__FrankaRobotState_*>(sample)
                    ->tau_ext_hat_filtered
              : *static_cast<const sensor_msgs_msg_dds__JointState_*>(sample);
      ext_.from(m);
      t = timeOf(m.header.stamp);
    }
    runner_->externalTorque(t, ext_.names, ext_.effort);
  }

  void onJointState(const sensor_msgs_msg_dds__JointState_& m) {
    const Clock::time_point received = Clock::now();
    js_.from(m);
    last_js_t_ = timeOf(m.header.stamp);
    have_js_ = true;
    if (lbr_pending_) {
      lbr_pending_ = false;
      runner_->externalTorque(last_js_t_, ext_.names, ext_.effort);
    }
    const proprio::PipelineOutput* pp =
        runner_->jointState(last_js_t_, js_.names, js_.position, js_.velocity, js_.effort);
    if (pp == nullptr) return;
    const proprio::PipelineOutput& p = *pp;
    const proprio::MonitorOutput& out = *p.monitor;
    const builtin_interfaces_msg_dds__Time_ stamp =
        isZero(m.header.stamp) ? stampNow() : m.header.stamp;
    if (p.collision) publishEvent(*p.collision, stamp);
    if (p.reaction) publishReaction(*p.reaction, out, stamp, received);
    proprio_msgs_msg_dds__CollisionState_ st{};
    st.header.stamp = stamp;
    st.header.frame_id = r2::view(frame_);
    st.in_collision = out.detection.in_collision;
    st.over_threshold = out.detection.over_threshold;
    st.link = static_cast<uint8_t>(out.detection.link);
    st.event_id = out.event && out.event->ongoing() ? static_cast<uint32_t>(out.event->id) : 0;
    for (int j = 0; j < model_.dof(); ++j) tau_ext_[static_cast<size_t>(j)] = out.tau_ext[j];
    r2::view(st.tau_ext, tau_ext_.data(), tau_ext_.size());
    static char ok[] = "ok", warming[] = "warming_up";
    st.status = out.status == proprio::Status::kOk ? ok : warming;
    const float us = std::chrono::duration<float, std::micro>(Clock::now() - received).count();
    st.latency_us = us;
    dds_write(state_w_, &st);
    all_.add(us);
    if (out.detection.over_threshold || st.event_id != 0) contact_.add(us);
  }

  void publishReaction(const proprio::ReactionCommand& c, const proprio::MonitorOutput& out,
                       const builtin_interfaces_msg_dds__Time_& stamp, Clock::time_point received) {
    proprio_msgs_msg_dds__ReactionCommand_ m{};
    m.header.stamp = stamp;
    m.header.frame_id = r2::view(frame_);
    std::string strategy = proprio::toString(pipeline_->reaction()->strategy());
    std::string state = proprio::toString(c.state), mode = proprio::toString(c.mode);
    m.strategy = r2::view(strategy);
    m.state = r2::view(state);
    m.mode = r2::view(mode);
    m.blend = c.blend;
    for (int j = 0; j < model_.dof(); ++j) {
      const auto k = static_cast<size_t>(j);
      q_ref_[k] = c.q_ref[j];
      dq_ref_[k] = c.dq_ref[j];
      tau_[k] = c.tau[j];
      damping_[k] = c.damping[j];
    }
    r2::view(m.position, q_ref_.data(), q_ref_.size());
    r2::view(m.velocity, dq_ref_.data(), dq_ref_.size());
    r2::view(m.effort, tau_.data(), tau_.size());
    r2::view(m.damping, damping_.data(), damping_.size());
    m.t_start = c.t_start;
    m.event_id = out.event && out.event->ongoing() ? static_cast<uint32_t>(out.event->id) : 0;
    m.latency_us = std::chrono::duration<float, std::micro>(Clock::now() - received).count();
    dds_write(reaction_w_, &m);
  }

  void publishEvent(const proprio::CollisionEvent& c,
                    const builtin_interfaces_msg_dds__Time_& stamp) {
    rc::EventFields f = rc::eventFields(c, *pipeline_);
    proprio_msgs_msg_dds__CollisionEvent_ m{};
    m.header.stamp = stamp;
    m.header.frame_id = r2::view(frame_);
    m.phase = f.phase;
    m.id = f.id;
    m.t_start = f.t_start;
    m.t_detect = f.t_detect;
    m.has_t_end = f.has_t_end;
    m.t_end = f.t_end;
    m.link = f.link;
    m.has_point = m.has_force = m.has_s = f.located;
    m.point = {f.point.x(), f.point.y(), f.point.z()};
    m.force = {f.force.x(), f.force.y(), f.force.z()};
    m.has_s = f.located;
    m.s = f.s;
    m.hardness = r2::view(f.hardness);
    m.hardness_from = r2::view(f.hardness_from);
    m.motion = r2::view(f.motion);
    m.intent = r2::view(f.intent);
    m.duration = r2::view(f.duration);
    m.method = r2::view(f.method);
    m.peak_ratio = f.peak_ratio;
    r2::view(m.peak_tau_ext, f.peak_tau_ext.data(), f.peak_tau_ext.size());
    m.ambiguous = f.ambiguous;
    m.residual = f.residual;
    m.t_peak = f.t_peak;
    r2::view(m.link_probabilities, f.link_probabilities.data(), f.link_probabilities.size());
    r2::view(m.link_set, f.link_set.data(), f.link_set.size());
    m.has_point_sd = f.has_point_sd;
    m.point_sd = f.point_sd;
    m.has_rise = f.has_rise;
    m.rise = f.rise;
    m.json = r2::view(f.json);
    dds_write(event_w_, &m);
    if (!f.located) return;

    geometry_msgs_msg_dds__WrenchStamped_ w{};
    w.header = m.header;
    w.wrench.force = m.force;
    dds_write(wrench_w_, &w);
    geometry_msgs_msg_dds__PointStamped_ pt{};
    pt.header = m.header;
    pt.point = m.point;
    dds_write(point_w_, &pt);
    // The arrow ends at the contact point and points along the force on the robot; beside it,
    // the link and the force in words.
    const double k = settings_.marker_scale;
    std::array<geometry_msgs_msg_dds__Point_, 2> pts = {
        geometry_msgs_msg_dds__Point_{m.point.x - k * m.force.x, m.point.y - k * m.force.y,
                                      m.point.z - k * m.force.z},
        m.point};
    const bool ended = c.phase == proprio::Transition::kEnded;
    static char ns_arrow[] = "proprio_contact", ns_text[] = "proprio_contact_text", empty[] = "";
    std::array<visualization_msgs_msg_dds__Marker_, 2> mk{};
    for (auto& x : mk) {
      x.header = m.header;
      x.action = ended ? 2 : 0;  // DELETE : ADD
      x.pose.orientation.w = 1.0;
      x.color = {1.0f, 0.0f, 0.0f, 1.0f};
      x.texture_resource = empty;
      x.texture.header = m.header;
      x.texture.format = empty;
      x.text = empty;
      x.mesh_resource = empty;
      x.mesh_file.filename = empty;
    }
    mk[0].ns = ns_arrow;
    mk[0].type = 0;  // ARROW
    r2::view(mk[0].points, pts.data(), pts.size());
    mk[0].scale = {0.01, 0.02, 0.03};
    char text[96];
    std::snprintf(text, sizeof text, "link %u, %.0f N", static_cast<unsigned>(f.link),
                  f.force.norm());
    mk[1].ns = ns_text;
    mk[1].type = 9;  // TEXT_VIEW_FACING
    mk[1].pose.position = m.point;
    mk[1].pose.position.z += 0.05;
    mk[1].scale = {0.0, 0.0, 0.04};
    mk[1].text = text;
    dds_write(marker_w_, mk.data());
    visualization_msgs_msg_dds__MarkerArray_ arr{};
    r2::view(arr.markers, mk.data(), mk.size());
    dds_write(markers_w_, &arr);
  }

  r2::DdsNode& node_;
  proprio::RobotModel model_;
  rc::NodeSettings settings_;
  std::unique_ptr<rc::NodeRunner> runner_;
  proprio::CollisionPipeline* pipeline_ = nullptr;  // the runner's
  std::string frame_;
  JointStateView js_, ext_;
  ExternalKind ext_kind_ = ExternalKind::kJointState;
  double last_js_t_ = 0.0;  // the latest joint state's time, s
  bool have_js_ = false, lbr_pending_ = false;
  std::vector<double> tau_ext_, q_ref_, dq_ref_, tau_, damping_;
  dds_entity_t state_w_ = 0, event_w_ = 0, wrench_w_ = 0, point_w_ = 0, marker_w_ = 0,
               markers_w_ = 0, reaction_w_ = 0, js_r_ = 0, ext_r_ = 0;
  Latencies all_, contact_;
};

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  try {
    const r2::RosArgs args = r2::parseRosArgs(std::vector<std::string>(argv + 1, argv + argc));
    if (!args.other.empty())
      throw proprio::Error("'" + args.other[0] +
                           "': proprio_ros2 takes only ROS arguments (--ros-args -r, -p, "
                           "--params-file); see docs/guide/ros2.md");
    const std::string node_name = args.node_name.empty() ? "proprio" : args.node_name;
    const std::string ns = args.ns.empty() ? "/" : args.ns;
    r2::NameResolver names(node_name, ns, args.remaps);
    const r2::ParamStore params(args, names.node(), names.ns());
    const char* env_distro = std::getenv("ROS_DISTRO");
    const r2::Distro distro = r2::parseDistro(
        params.value<std::string>("ros_distro", env_distro && *env_distro ? env_distro : "humble"));
    r2::DdsNode node(names, r2::Discovery::fromEnvironment(distro), args.enclave);
    CollisionNode collision(node, params);
    collision.spin();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "[FATAL] proprio: %s\n", e.what());
    return 1;
  }
  return 0;
}
