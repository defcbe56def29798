// ROS 1 bags <-> recordings: rosbag under the mapping of apps/bag_common/bag_recording.h
// (JointState messages, the external torque, proprio's metadata on kMetaTopic).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "bag_recording.h"
#include "proprio/core/recording.h"

namespace proprio::bag {

/// Reads a bag into a recording. Throws proprio::Error naming the bag, topic, message number
/// and value on a message that cannot be used (unmappable joints, NaN, time not increasing).
Recording importBag(const std::string& bag_path, const ImportOptions& options,
                    const std::function<void(double)>& progress = {});

/// Writes the recording as a bag through a temporary file renamed at the end.
void exportBag(const Recording& rec, const std::vector<std::string>& model_joint_names,
               const std::string& bag_path, const ExportOptions& options);

}  // namespace proprio::bag
