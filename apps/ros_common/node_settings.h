// What the ROS 1 and ROS 2 nodes read from their parameters, and how: one mapping from
// parameter names to the pipeline's options, over whichever parameter store the node has.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "proprio/core/error.h"
#include "proprio/core/live_input.h"
#include "proprio/core/robot_model.h"
#include "proprio/pipeline/pipeline.h"

namespace proprio::ros_common {

/// A node's parameters. Each get() returns false when the parameter is not set and throws
/// proprio::Error (naming the parameter) when it is set to a value of another type.
class Params {
 public:
  virtual ~Params() = default;
  virtual bool get(const std::string& name, std::string& value) const = 0;
  virtual bool get(const std::string& name, double& value) const = 0;
  virtual bool get(const std::string& name, int& value) const = 0;
  virtual bool get(const std::string& name, std::vector<double>& value) const = 0;
  virtual bool get(const std::string& name, std::vector<std::string>& value) const = 0;
  /// The parameter's name as the user writes it in the node's world ("~x" in ROS 1, "x" in
  /// ROS 2), for messages.
  virtual std::string display(const std::string& name) const = 0;

  /// The parameter's value, or `fallback` when it is not set.
  template <typename T>
  T value(const std::string& name, const T& fallback) const {
    T v;
    return get(name, v) ? v : fallback;
  }
  /// A number that must be finite and above zero (at or above, with `zero_ok`): for the node's
  /// own settings (a library option is checked by the library: checked()).
  /// @throws proprio::Error naming the parameter and its value otherwise
  double positive(const std::string& name, double fallback, bool zero_ok = false) const;
  /// A library option's value, checked at once by the library's rule (`check` throws
  /// proprio::Error for a value its checkOptions refuses), so that the refusal names the
  /// parameter as well as the field.
  /// @throws proprio::Error "parameter <name>: <the library's message>"
  template <typename Check>
  double checked(const std::string& name, double fallback, Check check) const {
    const double v = value(name, fallback);
    try {
      check(v);
    } catch (const Error& e) {
      throw Error("parameter " + display(name) + ": " + e.what());
    }
    return v;
  }
};

/// Everything a node reads besides the robot itself.
struct NodeSettings {
  PipelineOptions pipeline;
  LiveInputOptions input;
  std::string estimator = "momentum";
  std::string frame_id = "world";  ///< frame of point, wrench and marker
  double marker_scale = 0.005;     ///< m of arrow per N
  double model_fit_window_s = 10.0;
  std::string joint_states_topic = "joint_states";
  std::string external_torque_topic;  ///< empty: none
  int queue_size = 1000;
};

/// Reads the parameters every node shares (the list in apps/ros/config/iiwa14.yaml).
/// @param params the node's parameters
/// @param model the robot (its default thresholds, learned model set and calibration)
/// @throws proprio::Error naming the parameter for a bad value
NodeSettings readNodeSettings(const Params& params, const RobotModel& model);

}  // namespace proprio::ros_common

namespace proprio::ros_common {

/// A robot model from a URDF's text (ROS's robot_description), loaded as a file of that name
/// would be; its package:// meshes are found through ROS_PACKAGE_PATH (docs/guide/models.md).
/// @param text the URDF
/// @param name where it came from (a parameter or topic), for the file's name and messages
/// @throws proprio::Error if it is not a model proprio can load
RobotModel robotFromUrdfText(const std::string& text, const std::string& name);

/// One collision event's message fields, as both nodes publish them (apps/ros/msg/
/// CollisionEvent.msg): names as the message's; strings empty where the message says "".
struct EventFields {
  std::uint8_t phase = 0;  ///< 0 started, 1 updated, 2 ended
  std::uint32_t id = 0;
  double t_start = 0, t_detect = 0, t_end = 0;
  bool has_t_end = false;
  std::uint8_t link = 0;
  bool located = false;  ///< has_point, has_force and has_s
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), force = Eigen::Vector3d::Zero();
  double s = 0;
  std::string hardness, hardness_from, motion, intent, duration, method;
  double peak_ratio = 0;
  std::vector<double> peak_tau_ext;
  bool ambiguous = false;
  double residual = 0, t_peak = 0;
  std::vector<double> link_probabilities;
  std::vector<std::uint8_t> link_set;  ///< the estimate's link set (linkSet)
  bool has_point_sd = false, has_rise = false;
  double point_sd = 0, rise = 0;
  std::string json;
};

/// The fields of `c` as `pipeline` reported it.
EventFields eventFields(const CollisionEvent& c, const CollisionPipeline& pipeline);

}  // namespace proprio::ros_common
