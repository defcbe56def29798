// proprio_node: the ROS 1 adapter over proprio's core. JointState in (position, velocity,
// effort = measured joint torque; optionally a second JointState whose effort is the robot's own
// external-torque estimate); out: ~state per accepted sample, ~events (start, updates, end),
// ~wrench, ~contact_point and ~marker at each contact estimate. Parameters: config/*.yaml.
// Everything that decides anything lives in the library (LiveInput, CollisionPipeline); this
// file reads parameters and copies message fields in and out.
#include <geometry_msgs/PointStamped.h>
#include <geometry_msgs/WrenchStamped.h>
#include <proprio_msgs/CollisionEvent.h>
#include <proprio_msgs/CollisionState.h>
#include <proprio_msgs/ReactionCommand.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <visualization_msgs/Marker.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

#include "proprio/core/error.h"
#include "proprio/core/live_input.h"
#include "proprio/pipeline/pipeline.h"
#include "ros_common/node_runner.h"
#include "ros_common/node_settings.h"

namespace {

using Clock = std::chrono::steady_clock;

template <typename T>
T param(const ros::NodeHandle& nh, const std::string& name, const T& fallback) {
  T v;
  return nh.getParam(name, v) ? v : fallback;
}

// The node's private parameters, for the settings every node shares.
class RosParams : public proprio::ros_common::Params {
 public:
  explicit RosParams(const ros::NodeHandle& pnh) : pnh_(pnh) {}
  bool get(const std::string& name, std::string& v) const override {
    return pnh_.getParam(name, v);
  }
  bool get(const std::string& name, double& v) const override { return pnh_.getParam(name, v); }
  bool get(const std::string& name, int& v) const override { return pnh_.getParam(name, v); }
  bool get(const std::string& name, std::vector<double>& v) const override {
    return pnh_.getParam(name, v);
  }
  bool get(const std::string& name, std::vector<std::string>& v) const override {
    return pnh_.getParam(name, v);
  }
  std::string display(const std::string& name) const override { return "~" + name; }

 private:
  const ros::NodeHandle& pnh_;
};

// The robot: ~robot_description_param names a parameter holding a URDF's text (ROS's
// robot_description; resolved in the node's namespace), which wins over ~robot (a built-in
// name or a model file). The text is loaded as a file of that name would be; its package://
// meshes are found through ROS_PACKAGE_PATH (docs/guide/models.md).
proprio::RobotModel loadRobot(const ros::NodeHandle& nh, const ros::NodeHandle& pnh) {
  const std::string from = param<std::string>(pnh, "robot_description_param", "");
  if (from.empty()) return proprio::RobotModel::load(param<std::string>(pnh, "robot", "iiwa14"));
  std::string text;
  if (!nh.getParam(from, text) || text.empty())
    throw proprio::Error("parameter ~robot_description_param: '" + from +
                         "' names no parameter holding a URDF's text");
  return proprio::ros_common::robotFromUrdfText(text, from);
}

class CollisionNode {
 public:
  explicit CollisionNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : model_(loadRobot(nh, pnh)) {
    for (const auto& note : model_.notes())  // geometry proprio put in the URDF's place
      ROS_WARN("%s: %s", model_.path().c_str(), note.c_str());
    const proprio::ros_common::NodeSettings ns =
        proprio::ros_common::readNodeSettings(RosParams(pnh), model_);
    estimator_name_ = ns.estimator;
    const proprio::PipelineOptions& po = ns.pipeline;
    const std::string& ext_topic = ns.external_torque_topic;
    runner_ = std::make_unique<proprio::ros_common::NodeRunner>(
        model_, ns, [](const std::string& w) { ROS_WARN("proprio: %s", w.c_str()); });
    pipeline_ = &runner_->pipeline();
    if (pipeline_->learned())
      ROS_INFO("proprio: learned models: %s", pipeline_->learned()->describe().c_str());
    if (pipeline_->reaction()) {
      const int n = model_.dof();
      for (auto* v : {&reaction_msg_.position, &reaction_msg_.velocity, &reaction_msg_.effort,
                      &reaction_msg_.damping})
        v->resize(static_cast<size_t>(n));
      ROS_INFO("proprio: reaction %s published on ~reaction",
               proprio::toString(po.reaction.strategy));
    }
    frame_id_ = ns.frame_id;
    marker_scale_ = ns.marker_scale;

    const int queue = ns.queue_size;
    state_pub_ = pnh.advertise<proprio_msgs::CollisionState>("state", queue);
    event_pub_ = pnh.advertise<proprio_msgs::CollisionEvent>("events", 100);
    wrench_pub_ = pnh.advertise<geometry_msgs::WrenchStamped>("wrench", 100);
    point_pub_ = pnh.advertise<geometry_msgs::PointStamped>("contact_point", 100);
    marker_pub_ = pnh.advertise<visualization_msgs::Marker>("marker", 100);
    if (pipeline_->reaction())
      reaction_pub_ = pnh.advertise<proprio_msgs::ReactionCommand>("reaction", queue);
    js_sub_ = nh.subscribe(ns.joint_states_topic, queue, &CollisionNode::onJointState, this,
                           ros::TransportHints().tcpNoDelay());
    if (!ext_topic.empty())
      ext_sub_ = nh.subscribe(ext_topic, queue, &CollisionNode::onExternalTorque, this,
                              ros::TransportHints().tcpNoDelay());
    state_.tau_ext.resize(static_cast<size_t>(model_.dof()));
    ROS_INFO("proprio: robot %s (%d joints), estimator %s, method %s; joint states on %s%s%s",
             model_.name().c_str(), model_.dof(), estimator_name_.c_str(),
             pipeline_->method().c_str(), js_sub_.getTopic().c_str(),
             ext_topic.empty() ? "" : ", external torque on ", ext_topic.c_str());
  }

  ~CollisionNode() {
    runner_->judgeModelFit();
    if (latencies_n_ == 0) return;
    std::vector<float> v(latencies_.begin(),
                         latencies_.begin() + std::min(latencies_n_, latencies_.size()));
    std::sort(v.begin(), v.end());
    ROS_INFO(
        "proprio: %llu samples accepted; latency receive-to-publish median %.1f us, "
        "p99 %.1f us, max %.1f us (last %zu)",
        static_cast<unsigned long long>(runner_->input().accepted()), v[v.size() / 2],
        v[std::min(v.size() - 1, v.size() * 99 / 100)], v.back(), v.size());
  }

 private:
  void publishReaction(const proprio::ReactionCommand& c, const proprio::MonitorOutput& out,
                       const ros::Time& stamp, Clock::time_point received) {
    auto& m = reaction_msg_;
    m.header.stamp = stamp;
    m.header.frame_id = frame_id_;
    m.strategy = proprio::toString(pipeline_->reaction()->strategy());
    m.state = proprio::toString(c.state);
    m.mode = proprio::toString(c.mode);
    m.blend = c.blend;
    for (int j = 0; j < model_.dof(); ++j) {
      const auto k = static_cast<size_t>(j);
      m.position[k] = c.q_ref[j];
      m.velocity[k] = c.dq_ref[j];
      m.effort[k] = c.tau[j];
      m.damping[k] = c.damping[j];
    }
    m.t_start = c.t_start;
    m.event_id = out.event && out.event->ongoing() ? static_cast<uint32_t>(out.event->id) : 0;
    m.latency_us = std::chrono::duration<float, std::micro>(Clock::now() - received).count();
    reaction_pub_.publish(m);
  }

  static double stampOf(const std_msgs::Header& h) {
    return h.stamp.isZero() ? ros::Time::now().toSec() : h.stamp.toSec();
  }

  void onExternalTorque(const sensor_msgs::JointState::ConstPtr& m) {
    runner_->externalTorque(stampOf(m->header), m->name, m->effort);
  }

  void onJointState(const sensor_msgs::JointState::ConstPtr& m) {
    const Clock::time_point received = Clock::now();
    const proprio::PipelineOutput* pp =
        runner_->jointState(stampOf(m->header), m->name, m->position, m->velocity, m->effort);
    if (pp == nullptr) return;
    const proprio::PipelineOutput& p = *pp;
    const proprio::MonitorOutput& out = *p.monitor;
    const ros::Time stamp = m->header.stamp.isZero() ? ros::Time::now() : m->header.stamp;
    if (p.collision) publishEvent(*p.collision, stamp);
    if (p.reaction) publishReaction(*p.reaction, out, stamp, received);
    state_.header.stamp = stamp;
    state_.header.frame_id = frame_id_;
    state_.in_collision = out.detection.in_collision;
    state_.over_threshold = out.detection.over_threshold;
    state_.link = static_cast<uint8_t>(out.detection.link);
    state_.event_id = out.event && out.event->ongoing() ? static_cast<uint32_t>(out.event->id) : 0;
    for (int j = 0; j < model_.dof(); ++j) state_.tau_ext[static_cast<size_t>(j)] = out.tau_ext[j];
    state_.status = out.status == proprio::Status::kOk ? "ok" : "warming_up";
    const float us = std::chrono::duration<float, std::micro>(Clock::now() - received).count();
    state_.latency_us = us;
    state_pub_.publish(state_);
    latencies_[latencies_n_++ % latencies_.size()] = us;
  }

  void publishEvent(const proprio::CollisionEvent& c, const ros::Time& stamp) {
    const proprio::ros_common::EventFields f = proprio::ros_common::eventFields(c, *pipeline_);
    const proprio::Transition tr = c.phase;
    proprio_msgs::CollisionEvent msg;
    msg.header.stamp = stamp;
    msg.header.frame_id = frame_id_;
    msg.phase = f.phase;
    msg.id = f.id;
    msg.t_start = f.t_start;
    msg.t_detect = f.t_detect;
    msg.has_t_end = f.has_t_end;
    msg.t_end = f.t_end;
    msg.link = f.link;
    msg.has_point = msg.has_force = msg.has_s = f.located;
    msg.point.x = f.point.x();
    msg.point.y = f.point.y();
    msg.point.z = f.point.z();
    msg.force.x = f.force.x();
    msg.force.y = f.force.y();
    msg.force.z = f.force.z();
    msg.s = f.s;
    msg.ambiguous = f.ambiguous;
    msg.residual = f.residual;
    msg.t_peak = f.t_peak;
    msg.has_rise = f.has_rise;
    msg.rise = f.rise;
    msg.has_point_sd = f.has_point_sd;
    msg.point_sd = f.point_sd;
    msg.link_probabilities = f.link_probabilities;
    msg.link_set = f.link_set;
    msg.duration = f.duration;
    msg.hardness = f.hardness;
    msg.hardness_from = f.hardness_from;
    msg.motion = f.motion;
    msg.intent = f.intent;
    msg.method = f.method;
    msg.peak_ratio = f.peak_ratio;
    msg.peak_tau_ext = f.peak_tau_ext;
    msg.json = f.json;
    event_pub_.publish(msg);
    if (!f.located) return;

    geometry_msgs::WrenchStamped w;
    w.header = msg.header;
    w.wrench.force = msg.force;
    wrench_pub_.publish(w);
    geometry_msgs::PointStamped pt;
    pt.header = msg.header;
    pt.point = msg.point;
    point_pub_.publish(pt);
    visualization_msgs::Marker mk;
    mk.header = msg.header;
    mk.ns = "proprio_contact";
    mk.id = 0;
    mk.type = visualization_msgs::Marker::ARROW;
    mk.action = tr == proprio::Transition::kEnded ? visualization_msgs::Marker::DELETE
                                                  : visualization_msgs::Marker::ADD;
    // The arrow ends at the contact point and points along the force on the robot.
    geometry_msgs::Point tail = msg.point;
    tail.x -= marker_scale_ * msg.force.x;
    tail.y -= marker_scale_ * msg.force.y;
    tail.z -= marker_scale_ * msg.force.z;
    mk.points = {tail, msg.point};
    mk.scale.x = 0.01;
    mk.scale.y = 0.02;
    mk.scale.z = 0.03;
    mk.color.r = 1.0f;
    mk.color.a = 1.0f;
    mk.pose.orientation.w = 1.0;
    marker_pub_.publish(mk);
  }

  proprio::RobotModel model_;
  std::unique_ptr<proprio::ros_common::NodeRunner> runner_;
  proprio::CollisionPipeline* pipeline_ = nullptr;  // the runner's
  proprio_msgs::ReactionCommand reaction_msg_;
  std::string estimator_name_, frame_id_;
  double marker_scale_ = 0.005;
  ros::Publisher state_pub_, event_pub_, wrench_pub_, point_pub_, marker_pub_, reaction_pub_;
  ros::Subscriber js_sub_, ext_sub_;
  proprio_msgs::CollisionState state_;
  std::vector<float> latencies_ = std::vector<float>(100000);  // the last 100 000
  size_t latencies_n_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "proprio");
  ros::NodeHandle nh, pnh("~");
  try {
    CollisionNode node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("proprio: %s", e.what());
    return 1;
  }
  return 0;
}
