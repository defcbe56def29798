// ROS 2 bags <-> recordings: rosbag2's bag directory (metadata.yaml beside the storage files)
// with MCAP storage (mcap.h) or SQLite storage (db3.h), or a bare .mcap or .db3 file, under the
// mapping of
// apps/bag_common/bag_recording.h (JointState messages, the external torque, proprio's metadata).
// Messages are CDR (XCDR1, little endian, padded to 4 bytes as rmw_cyclonedds writes them), with
// ROS 2's message definitions in the MCAP schemas (encoding ros2msg, as rosbag2 concatenates
// them). metadata.yaml is rosbag2's: version 5 for Humble, 9 for Jazzy (type description hashes
// left empty, offered QoS as YAML).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bag_recording.h"
#include "dds_node.h"
#include "mcap.h"
#include "proprio/core/recording.h"

namespace proprio::bag2 {

enum class Storage : std::uint8_t { kMcap, kSqlite3 };
/// "mcap" or "sqlite3". @throws proprio::Error otherwise
Storage parseStorage(const std::string& s);

struct WriteOptions {
  ros2::Distro distro = ros2::Distro::kJazzy;  ///< which metadata.yaml: Humble (5), Jazzy (9)
  mcap::Compression compression = mcap::Compression::kZstd;  ///< of the MCAP chunks
  Storage storage = Storage::kMcap;  ///< for a directory (a file's name says it)
};

/// Whether `path` is a ROS 2 bag: a directory holding metadata.yaml, or a file ending in .mcap
/// or .db3.
bool isRos2Bag(const std::string& path);

/// Reads a ROS 2 bag (a rosbag2 directory, a .mcap or a .db3 file) into a recording.
/// @throws proprio::Error naming the file and byte offset (or metadata.yaml's line and column)
///   of what is malformed, and the topic and message of a message that cannot be used
Recording importBag(const std::string& path, const bag::ImportOptions& options,
                    const std::function<void(double)>& progress = {});

/// Writes a recording as a ROS 2 bag: a rosbag2 directory (which must not exist yet; written
/// beside it and renamed into place when whole) or, for a path ending in .mcap or .db3, one
/// storage file.
void exportBag(const Recording& rec, const std::vector<std::string>& model_joint_names,
               const std::string& path, const bag::ExportOptions& options,
               const WriteOptions& write);

/// A sensor_msgs/msg/JointState as ROS 2 serializes it (encapsulation header first).
std::string serializeJointState(const bag::JointStateMessage& m);
/// The JointState in `cdr`. @throws proprio::Error naming `where` when it is malformed
bag::JointStateMessage deserializeJointState(const std::string& cdr, const std::string& where);

}  // namespace proprio::bag2
