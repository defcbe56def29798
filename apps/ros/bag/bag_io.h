// ROS 1 bags <-> recordings (../shared/DATASET.md): JointState messages carry q (position),
// dq (velocity) and tau (effort); an optional second JointState topic carries the robot's own
// external-torque estimate (effort) as tau_ext_robot. Export also writes the recording's
// meta.json, its trajectory ids and the topic names on a std_msgs/String topic (kMetaTopic),
// so that import restores them. Not carried: q_cmd and the ground-truth labels.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "proprio/recording.h"

namespace proprio::bag {

/// Where export writes the recording's meta.json, trajectory ids and topic names (JSON).
inline constexpr const char* kMetaTopic = "/proprio/recording";

struct ImportOptions {
  /// "" = the topics the bag's proprio metadata names, else /joint_states and no external torque.
  std::string joint_states_topic;
  std::string external_torque_topic;
  std::string robot;                     ///< model for meta.robot; "" = the bag's meta, else iiwa14
  std::vector<std::string> joint_names;  ///< message name of each model joint (LiveInput)
  /// Without the bag's meta: a gap longer than this starts a new trajectory id, s.
  double new_traj_gap_s = 1.0;
};

/// Reads a bag into a recording. Throws proprio::Error naming the bag, topic, message number
/// and value on a message that cannot be used (unmappable joints, NaN, time not increasing).
Recording importBag(const std::string& bag_path, const ImportOptions& options,
                    const std::function<void(double)>& progress = {});

struct ExportOptions {
  std::string joint_states_topic = "/joint_states";
  std::string external_torque_topic = "/external_torque";  ///< written when the recording has it
  std::vector<std::string> joint_names;  ///< names in the messages; default: the model's
  double stamp_offset_s = 1.0;           ///< stamp = offset + t (ROS time 0 is invalid)
};

/// Writes the recording as a bag through a temporary file renamed at the end.
void exportBag(const Recording& rec, const std::vector<std::string>& model_joint_names,
               const std::string& bag_path, const ExportOptions& options);

}  // namespace proprio::bag
