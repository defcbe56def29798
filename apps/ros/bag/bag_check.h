// A bounds-checked walk over a ROS 1 bag (format 2.0) before rosbag reads it: rosbag trusts
// the sizes and counts in the file, so one corrupted byte can make it allocate gigabytes or
// loop without end. Plain C++, no ROS.
#pragma once

#include <string>

namespace proprio::bag {

/// Checks the record structure of the bag file at `path`: the magic line, every record's
/// header and data lengths within the file, every header field within its header, the fields
/// each kind of record needs and their sizes, the counts of index and chunk-info records
/// against their data, positions within the file, connection ids below the bag header's count,
/// and the records inside uncompressed chunks. Throws proprio::Error naming the path, the
/// byte offset and the value that is wrong.
void checkBagStructure(const std::string& path);

/// The same over the bytes of a bag held in memory (`name` is used in messages).
void checkBagBytes(const std::string& bytes, const std::string& name);

/// Checks a serialized sensor_msgs/JointState (header, name, position, velocity, effort): every
/// length and count must fit in the bytes that remain. ROS's deserializer sizes its vectors from
/// these counts before it reads them, so a corrupted count asks for gigabytes. Throws
/// proprio::Error naming `where` and the field.
void checkJointStateBytes(const unsigned char* data, size_t size, const std::string& where);

/// The same for a serialized std_msgs/String.
void checkStringBytes(const unsigned char* data, size_t size, const std::string& where);

}  // namespace proprio::bag
