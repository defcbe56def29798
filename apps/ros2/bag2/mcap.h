// MCAP files (https://mcap.dev/spec, format version 0), as ROS 2's rosbag2 storage plugin
// `mcap` writes them (the default storage since Iron): a reader and a writer of the records
// proprio uses. The writer puts schemas, channels and messages in chunks (uncompressed, zstd or
// lz4 frames, each with its CRC-32), then per chunk its message indexes, then a summary
// (schemas, channels, statistics, chunk indexes) with summary offsets and a footer, so that
// indexed readers (ros2 bag, Foxglove, @mcap/core) read it without scanning. The reader walks the
// data section record by record, checks every length, the chunks' and the data section's CRCs
// and each decompressed size against the file, and names the file and byte offset of what is
// wrong; it needs no summary (which it does not read).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace proprio::mcap {

struct Schema {
  std::uint16_t id = 0;
  std::string name, encoding;  ///< "sensor_msgs/msg/JointState", "ros2msg"
  std::string data;            ///< the message definition
};

struct Channel {
  std::uint16_t id = 0, schema_id = 0;
  std::string topic, message_encoding;  ///< "/joint_states", "cdr"
  std::map<std::string, std::string> metadata;
};

struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time = 0, publish_time = 0;  ///< ns
  std::string data;
};

enum class Compression : std::uint8_t { kNone, kZstd, kLz4 };
/// "none" (or ""), "zstd", "lz4". @throws proprio::Error otherwise
Compression parseCompression(const std::string& s);

/// Everything a file holds that proprio reads.
struct Contents {
  std::string profile, library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Message> messages;  ///< in file order
};

/// Reads the MCAP bytes `bytes` (`name` in messages).
/// @throws proprio::Error naming `name`, the byte offset and the value on anything malformed
Contents read(const std::string& bytes, const std::string& name);

/// Writes schemas, channels and messages (in log-time order as given) as an MCAP file's bytes.
/// @param profile "ros2"
/// @param chunk_bytes a chunk is closed once its records pass this size
std::string write(const std::vector<Schema>& schemas, const std::vector<Channel>& channels,
                  const std::vector<Message>& messages, Compression compression,
                  const std::string& profile = "ros2", size_t chunk_bytes = 1 << 20);

/// CRC-32 (IEEE 802.3, zlib's), as MCAP uses.
std::uint32_t crc32(const void* data, size_t size, std::uint32_t crc = 0);

}  // namespace proprio::mcap
