// Bags <-> recordings (../shared/DATASET.md), whatever the bag's format: JointState messages carry
// q (position), dq (velocity) and tau (effort); an optional second JointState topic carries the
// robot's own external-torque estimate (effort) as tau_ext_robot. Export also writes the
// recording's meta.json, its trajectory ids and the topic names on a std_msgs/String topic
// (kMetaTopic), so that import restores them. Not carried: q_cmd and the ground-truth labels.
// A format (ROS 1 bags in apps/ros/bag, ROS 2 bags in apps/ros2/bag2) supplies a MessageSource
// and a MessageSink; the mapping between messages and samples is written once, here.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "proprio/core/recording.h"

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

struct ExportOptions {
  std::string joint_states_topic = "/joint_states";
  std::string external_torque_topic = "/external_torque";  ///< written when the recording has it
  std::vector<std::string> joint_names;  ///< names in the messages; default: the model's
  double stamp_offset_s = 1.0;           ///< stamp = offset + t (ROS time 0 is invalid)
};

/// A sensor_msgs/JointState as a bag holds it.
struct JointStateMessage {
  std::int64_t ns = 0;  ///< its header stamp (the bag's receive time when that is 0), ns
  std::vector<std::string> name;
  std::vector<double> position, velocity, effort;
};

/// The messages of one bag, as an import reads them.
class MessageSource {
 public:
  virtual ~MessageSource() = default;
  /// The data of the first std_msgs/String on `topic`; false when there is none.
  virtual bool firstString(const std::string& topic, std::string& data) = 0;
  /// The number of messages on `topic`.
  virtual size_t count(const std::string& topic) = 0;
  /// Calls `visit` with each JointState on `topic` in the bag's order and its number (1, 2, ...).
  /// @throws proprio::Error naming the topic if it carries another type
  virtual void forEachJointState(
      const std::string& topic,
      const std::function<void(const JointStateMessage&, size_t number)>& visit) = 0;
  /// What the bag has, "topic (type), ...", for an error that finds nothing.
  virtual std::string topics() = 0;
};

/// Where an export writes its messages, in order.
class MessageSink {
 public:
  virtual ~MessageSink() = default;
  virtual void writeString(const std::string& topic, std::int64_t ns, const std::string& data) = 0;
  virtual void writeJointState(const std::string& topic, const JointStateMessage& m) = 0;
};

/// Reads a bag's messages into a recording.
/// @param source the bag's messages
/// @param bag_path the bag, for messages
/// @param options topics, robot and joint names
/// @param progress called with the fraction done, when given
/// @throws proprio::Error naming the bag, topic, message number and value on a message that
///   cannot be used (unmappable joints, NaN, time not increasing)
Recording recordingFromMessages(MessageSource& source, const std::string& bag_path,
                                const ImportOptions& options,
                                const std::function<void(double)>& progress = {});

/// Writes a recording's messages: the proprio metadata, then per sample the external torque
/// (when carried) and the joint state.
/// @param rec the recording
/// @param model_joint_names the model's joint names (the messages' unless options name others)
/// @param options topics, names and stamp offset
/// @param sink where they go
/// @throws proprio::Error on a topic name ROS 1 or ROS 2 would refuse (empty, relative, with
///   spaces or other characters, a token starting with a digit), the two topics the same, a
///   wrong number of joint names, an empty or repeated one, or a non-positive first stamp
void messagesFromRecording(const Recording& rec, const std::vector<std::string>& model_joint_names,
                           const ExportOptions& options, MessageSink& sink);

}  // namespace proprio::bag
