// rosbag2's SQLite storage (.db3, Humble's default): the tables rosbag2_storage_sqlite3 creates,
// schema version 3 as Humble writes them (schema, metadata, topics, messages) or 4 as Jazzy does
// (with type description hashes and the message_definitions table). Read into the same contents
// as an MCAP file, so one importer serves both. SQLite checks its own structure; it has no
// checksum over the data, so a changed byte inside a message's value cannot be detected.
#pragma once

#include <string>
#include <vector>

#include "dds_node.h"
#include "mcap.h"

namespace proprio::db3 {

/// Reads a .db3 file: its topics as channels (one schema per type, named by it), its messages
/// in time order.
/// @throws proprio::Error naming the file and what SQLite or the tables say is wrong
mcap::Contents read(const std::string& path);

/// Writes a new .db3 file at `path` (which must not exist) as `distro`'s rosbag2 does, with
/// `metadata` (metadata.yaml's text) in its metadata table.
/// @throws proprio::Error naming the file on any SQLite failure
void write(const std::string& path, const std::vector<mcap::Schema>& schemas,
           const std::vector<mcap::Channel>& channels, const std::vector<mcap::Message>& messages,
           const std::vector<std::string>& offered_qos, ros2::Distro distro,
           const std::string& metadata);

}  // namespace proprio::db3
