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
#include <unistd.h>
#include <visualization_msgs/Marker.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <sstream>
#include <vector>

#include "proprio/error.h"
#include "proprio/live_input.h"
#include "proprio/model_fit.h"
#include "proprio/pipeline.h"

namespace {

using Clock = std::chrono::steady_clock;

template <typename T>
T param(const ros::NodeHandle& nh, const std::string& name, const T& fallback) {
  T v;
  return nh.getParam(name, v) ? v : fallback;
}

// A number parameter that must be finite and above zero (at or above, with `zero_ok`): a bad
// value is refused by the parameter's name.
double positiveParam(const ros::NodeHandle& nh, const std::string& name, double fallback,
                     bool zero_ok = false) {
  const double v = param(nh, name, fallback);
  if (!std::isfinite(v) || v < 0.0 || (!zero_ok && v == 0.0)) {
    std::ostringstream msg;
    msg << "parameter ~" << name << " must be a finite number " << (zero_ok ? ">= 0" : "> 0")
        << ", not " << v;
    throw proprio::Error(msg.str());
  }
  return v;
}

proprio::EstimatorKind estimatorKind(const std::string& s) {
  if (s == "momentum") return proprio::EstimatorKind::kMomentum;
  if (s == "direct") return proprio::EstimatorKind::kDirect;
  if (s == "robot") return proprio::EstimatorKind::kRobot;
  throw proprio::Error("parameter ~estimator: '" + s + "' is not momentum, direct or robot");
}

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
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("proprio_node_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / (fs::path(from).filename().string() + ".urdf");
  std::ofstream(file) << text;
  try {
    proprio::RobotModel model = proprio::RobotModel::load(file.string());
    fs::remove_all(dir);
    return model;
  } catch (...) {
    fs::remove_all(dir);
    throw;
  }
}

class CollisionNode {
 public:
  explicit CollisionNode(ros::NodeHandle& nh, ros::NodeHandle& pnh) : model_(loadRobot(nh, pnh)) {
    for (const auto& note : model_.notes())  // geometry proprio put in the URDF's place
      ROS_WARN("%s: %s", model_.path().c_str(), note.c_str());
    estimator_name_ = param<std::string>(pnh, "estimator", "momentum");
    proprio::PipelineOptions po;
    po.monitor = monitorOptions(pnh);
    proprio::LiveInputOptions lo;
    lo.joint_names = param<std::vector<std::string>>(pnh, "joint_names", {});
    lo.gap_reset_s = param(pnh, "gap_reset", lo.gap_reset_s);
    lo.external_max_age_s = param(pnh, "external_max_age", lo.external_max_age_s);
    const std::string ext_topic = param<std::string>(pnh, "external_torque_topic", "");
    lo.expect_external_torque = !ext_topic.empty();
    input_ = std::make_unique<proprio::LiveInput>(model_, lo);
    setUpLocalizer(pnh, po);
    // Learned classes of each event (hard/soft, static/dynamic, accidental/intended), from the
    // robot's shipped models unless ~learned_models names another set ("none": off); a set
    // trained on another estimator is left out (said below).
    std::string learned_dir = param<std::string>(pnh, "learned_models", "default");
    if (learned_dir == "default") learned_dir = proprio::LearnedModels::defaultDirectory(model_);
    if (learned_dir != "none") po.learned_models = learned_dir;
    po.learned.class_horizon_s = param(pnh, "class_horizon", po.learned.class_horizon_s);
    po.learned_must_match = false;
    setUpReaction(pnh, po);
    pipeline_ = std::make_unique<proprio::CollisionPipeline>(model_, po);
    fit_ = std::make_unique<proprio::ModelFitCheck>(model_, po.monitor);
    fit_window_s_ = positiveParam(pnh, "model_fit_window", fit_window_s_);
    for (const auto& note : pipeline_->notes()) ROS_WARN("proprio: %s", note.c_str());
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
    frame_id_ = param<std::string>(pnh, "frame_id", "world");
    marker_scale_ = param(pnh, "marker_scale", 0.005);

    const int queue = param(pnh, "queue_size", 1000);
    state_pub_ = pnh.advertise<proprio_msgs::CollisionState>("state", queue);
    event_pub_ = pnh.advertise<proprio_msgs::CollisionEvent>("events", 100);
    wrench_pub_ = pnh.advertise<geometry_msgs::WrenchStamped>("wrench", 100);
    point_pub_ = pnh.advertise<geometry_msgs::PointStamped>("contact_point", 100);
    marker_pub_ = pnh.advertise<visualization_msgs::Marker>("marker", 100);
    if (pipeline_->reaction())
      reaction_pub_ = pnh.advertise<proprio_msgs::ReactionCommand>("reaction", queue);
    const std::string js_topic = param<std::string>(pnh, "joint_states_topic", "joint_states");
    js_sub_ = nh.subscribe(js_topic, queue, &CollisionNode::onJointState, this,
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
    judgeModelFit();
    if (latencies_n_ == 0) return;
    std::vector<float> v(latencies_.begin(),
                         latencies_.begin() + std::min(latencies_n_, latencies_.size()));
    std::sort(v.begin(), v.end());
    ROS_INFO(
        "proprio: %llu samples accepted; latency receive-to-publish median %.1f us, "
        "p99 %.1f us, max %.1f us (last %zu)",
        static_cast<unsigned long long>(input_->accepted()), v[v.size() / 2],
        v[std::min(v.size() - 1, v.size() * 99 / 100)], v.back(), v.size());
  }

 private:
  // Whether the model fits the robot (ModelFitCheck over the first ~model_fit_window seconds of
  // samples, or as many as came before the node stops): said once.
  void judgeModelFit() {
    if (!fit_) return;
    const proprio::ModelFit fit = fit_->result();
    if (!fit.fits) ROS_WARN("proprio: %s", fit.warning.c_str());
    if (fit.judged) fit_.reset();
  }

  // The estimator, the thresholds and the calibration.
  proprio::MonitorOptions monitorOptions(const ros::NodeHandle& pnh) const {
    proprio::MonitorOptions mo;
    mo.estimator = estimatorKind(estimator_name_);
    const std::vector<double> th = param<std::vector<double>>(pnh, "thresholds", {});
    if (!th.empty()) {
      mo.detector.thresholds.resize(static_cast<int>(th.size()));
      for (size_t i = 0; i < th.size(); ++i) mo.detector.thresholds[static_cast<int>(i)] = th[i];
    }
    const std::vector<double> cth = param<std::vector<double>>(pnh, "collision_thresholds", {});
    mo.detector.collision_thresholds.resize(static_cast<int>(cth.size()));
    for (size_t i = 0; i < cth.size(); ++i)
      mo.detector.collision_thresholds[static_cast<int>(i)] = cth[i];
    mo.detector.collision_ratio = param(pnh, "collision_ratio", mo.detector.collision_ratio);
    mo.detector.release_ratio = param(pnh, "release_ratio", mo.detector.release_ratio);
    mo.detector.min_duration_s = param(pnh, "min_duration", mo.detector.min_duration_s);
    mo.detector.announce_evidence_s =
        param(pnh, "announce_evidence", mo.detector.announce_evidence_s);
    mo.detector.release_hold_s = param(pnh, "release_hold", mo.detector.release_hold_s);
    mo.detector.continuous_after_s = param(pnh, "continuous_after", mo.detector.continuous_after_s);
    const std::string adaptive = param<std::string>(pnh, "adaptive_thresholds", "auto");
    if (adaptive != "auto" && adaptive != "on" && adaptive != "off")
      throw proprio::Error("parameter ~adaptive_thresholds: '" + adaptive +
                           "' is not auto, on or off");
    if (adaptive != "auto") mo.detector.adaptive.enabled = adaptive == "on";
    mo.detector.adaptive.multiple =
        positiveParam(pnh, "adaptive_multiple", mo.detector.adaptive.multiple);
    mo.detector.adaptive.warmup_s =
        positiveParam(pnh, "adaptive_warmup", mo.detector.adaptive.warmup_s, true);
    const std::string calibration = param<std::string>(pnh, "calibration", "");
    if (!calibration.empty()) mo.calibration = proprio::Calibration::load(calibration, model_);
    return mo;
  }

  // ~localizer (surface, paper or none) and its settings.
  static void setUpLocalizer(const ros::NodeHandle& pnh, proprio::PipelineOptions& po) {
    const std::string loc = param<std::string>(pnh, "localizer", "surface");
    if (loc == "none") {
      po.localization = proprio::PipelineLocalization::kOff;
      return;
    }
    if (loc != "surface" && loc != "paper")
      throw proprio::Error("parameter ~localizer: '" + loc + "' is not surface, paper or none");
    proprio::EventLocalizerOptions& eo = po.localizer;
    eo.method = loc == "paper" ? proprio::LocalizationMethod::kPaper
                               : proprio::LocalizationMethod::kSurface;
    eo.period_s = param(pnh, "localize_period", eo.period_s);
    eo.rise.window_s = positiveParam(pnh, "rise_window", eo.rise.window_s);
    eo.average_s = positiveParam(pnh, "localize_average", eo.average_s, true);
    eo.baseline.window_s = positiveParam(pnh, "localize_baseline", eo.baseline.window_s, true);
    eo.localizer.min_joint_noise_nm =
        positiveParam(pnh, "min_joint_noise", eo.localizer.min_joint_noise_nm, true);
    eo.localizer.force_scale_n =
        positiveParam(pnh, "force_scale", eo.localizer.force_scale_n, true);
  }

  // ~reaction (a strategy, "none": off) and ~reaction_policy (rules on the learned classes).
  static void setUpReaction(const ros::NodeHandle& pnh, proprio::PipelineOptions& po) {
    const std::string strategy = param<std::string>(pnh, "reaction", "none");
    proprio::ReactionOptions& ro = po.reaction;
    try {
      ro.strategy = proprio::parseReactionStrategy(strategy);
      const auto rules = param<std::vector<std::string>>(pnh, "reaction_policy", {});
      if (!rules.empty()) ro.policy.clear();
      for (const std::string& r : rules) ro.policy.push_back(proprio::parseReactionRule(r));
    } catch (const proprio::Error& e) {
      throw proprio::Error(std::string("parameter ~reaction / ~reaction_policy: ") + e.what());
    }
    po.react = ro.strategy != proprio::ReactionStrategy::kNone;
  }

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

  void logIssue(const proprio::LiveVerdict& v, const char* topic) {
    if (v.has_issue && v.first)
      ROS_WARN("proprio: %s: %s (logged once; counted)", topic, proprio::describe(v.issue));
  }

  static double stampOf(const std_msgs::Header& h) {
    return h.stamp.isZero() ? ros::Time::now().toSec() : h.stamp.toSec();
  }

  void onExternalTorque(const sensor_msgs::JointState::ConstPtr& m) {
    logIssue(input_->externalTorque(stampOf(m->header), m->name, m->effort), "external torque");
  }

  void onJointState(const sensor_msgs::JointState::ConstPtr& m) {
    const Clock::time_point received = Clock::now();
    const proprio::LiveVerdict v =
        input_->jointState(stampOf(m->header), m->name, m->position, m->velocity, m->effort);
    logIssue(v, "joint states");
    if (!v.accept) return;
    if (v.reset) pipeline_->reset();
    const proprio::Sample& s = input_->sample();
    if (fit_) {
      fit_->add(s);
      if (fit_->samples() == 1) fit_start_ = s.t;
      if (s.t - fit_start_ >= fit_window_s_) judgeModelFit();
    }
    const proprio::PipelineOutput& p = pipeline_->update(s);
    const proprio::MonitorOutput& out = *p.monitor;
    if (out.status != proprio::Status::kOk && out.status != proprio::Status::kWarmingUp) {
      if (!status_logged_[static_cast<size_t>(out.status)]) {
        status_logged_[static_cast<size_t>(out.status)] = true;
        ROS_WARN("proprio: sample rejected: %s (logged once)", proprio::toString(out.status));
      }
      return;
    }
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
    const proprio::Event& e = c.event;
    const proprio::Transition tr = c.phase;
    const proprio::ContactEstimate* est = &c.estimate;
    const bool located = c.located;
    proprio_msgs::CollisionEvent msg;
    msg.header.stamp = stamp;
    msg.header.frame_id = frame_id_;
    msg.phase = tr == proprio::Transition::kStarted ? msg.STARTED
                : tr == proprio::Transition::kEnded ? msg.ENDED
                                                    : msg.UPDATED;
    msg.id = static_cast<uint32_t>(e.id);
    msg.t_start = e.t_start;
    msg.t_detect = e.t_detect;
    msg.has_t_end = !e.ongoing();
    msg.t_end = e.ongoing() ? 0.0 : e.t_end;
    msg.link = static_cast<uint8_t>(located ? est->link : e.link);
    msg.has_point = msg.has_force = msg.has_s = located;
    if (located) {
      msg.point.x = est->point.x();
      msg.point.y = est->point.y();
      msg.point.z = est->point.z();
      msg.force.x = est->force.x();
      msg.force.y = est->force.y();
      msg.force.z = est->force.z();
      msg.s = est->s;
      msg.ambiguous = est->ambiguous;
      msg.residual = est->residual;
      msg.t_peak = est->t;
      msg.has_rise = std::isfinite(est->rise_s);
      msg.rise = msg.has_rise ? est->rise_s : 0.0;
      msg.has_point_sd = std::isfinite(est->point_sd_m);
      msg.point_sd = msg.has_point_sd ? est->point_sd_m : 0.0;
      double total = 0.0;
      for (int k = 0; k < model_.dof(); ++k) total += est->link_probability[static_cast<size_t>(k)];
      if (total > 0.0)
        msg.link_probabilities.assign(est->link_probability.begin(),
                                      est->link_probability.begin() + model_.dof());
    }
    const double continuous_after = pipeline_->monitor().options().detector.continuous_after_s;
    // As the JSON: "continuous" once longer than continuous_after, "single" once ended shorter,
    // "" (unknown) before.
    msg.duration = e.duration(c.t) > continuous_after ? "continuous" : e.ongoing() ? "" : "single";
    const proprio::EventClasses& classes = c.classes;
    msg.hardness = classes.hardness ? classes.hardness : "";
    msg.hardness_from = classes.hardness && classes.hardness_from ? classes.hardness_from : "";
    msg.motion = classes.motion ? classes.motion : "";
    msg.intent = classes.intent ? classes.intent : "";
    msg.method = pipeline_->method();
    msg.peak_ratio = e.peak_ratio;
    msg.peak_tau_ext.assign(e.peak_tau_ext.data(), e.peak_tau_ext.data() + model_.dof());
    msg.json = pipeline_->toJson(c);
    event_pub_.publish(msg);
    if (!located) return;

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
  std::unique_ptr<proprio::LiveInput> input_;
  std::unique_ptr<proprio::CollisionPipeline> pipeline_;
  double fit_window_s_ = 10.0;
  std::unique_ptr<proprio::ModelFitCheck> fit_;  // null once judged
  double fit_start_ = 0.0;
  proprio_msgs::ReactionCommand reaction_msg_;
  std::string estimator_name_, frame_id_;
  double marker_scale_ = 0.005;
  ros::Publisher state_pub_, event_pub_, wrench_pub_, point_pub_, marker_pub_, reaction_pub_;
  ros::Subscriber js_sub_, ext_sub_;
  proprio_msgs::CollisionState state_;
  std::array<bool, 8> status_logged_{};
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
