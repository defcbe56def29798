#include "rosbag2.h"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "db3.h"
#include "dds_util.h"
#include "proprio/core/atomic_file.h"
#include "proprio/core/error.h"
#include "proprio_ros2_definitions.h"
#include "proprio_ros2_types.h"

namespace proprio::bag2 {

namespace fs = std::filesystem;
using bag::JointStateMessage;

namespace {

constexpr const char* kJointStateType = "sensor_msgs/msg/JointState";
constexpr const char* kStringType = "std_msgs/msg/String";
// XCDR1 little endian, no options: what rmw_cyclonedds writes.
constexpr char kCdrHeader[4] = {0x00, 0x01, 0x00, 0x00};

// `sample` of `type` as ROS 2 serializes it: the header, the payload, zeros to a multiple of 4.
std::string serialize(const dds_topic_descriptor_t& type, const void* sample) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, CDR_ENC_VERSION_1);
  dds_stream_write(&os, static_cast<const char*>(sample), type.m_ops);
  std::string out(kCdrHeader, 4);
  out.append(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
  dds_ostream_fini(&os);
  out.append((4 - out.size() % 4) % 4, '\0');
  return out;
}

// The payload of `cdr` checked against `type` (every length within the bytes), then read into
// `sample` (freed by the caller with dds_stream_free_sample).
void deserialize(const dds_topic_descriptor_t& type, const std::string& cdr, void* sample,
                 const std::string& where) {
  if (cdr.size() < 4 || cdr[0] != 0x00 || cdr[1] != 0x01)
    throw Error(where + ": not CDR little endian (XCDR1)");
  std::string payload = cdr.substr(4);
  if (payload.empty()) throw Error(where + ": no payload");
  uint32_t off = 0;
  if (dds_stream_normalize_data(payload.data(), &off, static_cast<uint32_t>(payload.size()), false,
                                CDR_ENC_VERSION_1, type.m_ops) == nullptr)
    throw Error(where + ": malformed " + std::string(type.m_typename) + " (a length past its " +
                std::to_string(payload.size()) + " bytes)");
  dds_istream_t is;
  dds_istream_init(&is, static_cast<uint32_t>(payload.size()), payload.data(), CDR_ENC_VERSION_1);
  dds_stream_read(&is, static_cast<char*>(sample), type.m_ops);
  dds_istream_fini(&is);
}

std::string serializeString(const std::string& data) {
  std::string copy = data;
  std_msgs_msg_dds__String_ m{copy.data()};
  return serialize(std_msgs_msg_dds__String__desc, &m);
}

std::string deserializeString(const std::string& cdr, const std::string& where) {
  std_msgs_msg_dds__String_ m{};
  deserialize(std_msgs_msg_dds__String__desc, cdr, &m, where);
  std::string out = m.data ? m.data : "";
  dds_stream_free_sample(&m, std_msgs_msg_dds__String__desc.m_ops);
  return out;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot read");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A ROS 2 bag's messages, from its MCAP files.
class Ros2Source : public bag::MessageSource {
 public:
  Ros2Source(std::vector<std::pair<std::string, mcap::Contents>> files)
      : files_(std::move(files)) {}
  bool firstString(const std::string& topic, std::string& data) override {
    for (const auto& [name, c] : files_)
      for (const mcap::Message& m : c.messages) {
        const mcap::Channel& ch = c.channels.at(m.channel_id);
        if (ch.topic != topic || schemaOf(c, ch) != kStringType) continue;
        data = deserializeString(m.data, name + ": topic " + topic);
        return true;
      }
    return false;
  }
  size_t count(const std::string& topic) override {
    size_t n = 0;
    for (const auto& [name, c] : files_)
      for (const mcap::Message& m : c.messages) n += c.channels.at(m.channel_id).topic == topic;
    return n;
  }
  void forEachJointState(
      const std::string& topic,
      const std::function<void(const JointStateMessage&, size_t)>& visit) override {
    size_t number = 0;
    for (const auto& [name, c] : files_)
      for (const mcap::Message& m : c.messages) {
        const mcap::Channel& ch = c.channels.at(m.channel_id);
        if (ch.topic != topic) continue;
        ++number;
        const std::string where = name + ": topic " + topic + ", message " + std::to_string(number);
        if (schemaOf(c, ch) != kJointStateType)
          throw Error(name + ": topic " + topic + " carries " + schemaOf(c, ch) + ", expected " +
                      kJointStateType);
        if (ch.message_encoding != "cdr")
          throw Error(name + ": topic " + topic + " is encoded as '" + ch.message_encoding +
                      "', expected cdr");
        JointStateMessage js = deserializeJointState(m.data, where);
        if (js.ns == 0) js.ns = static_cast<std::int64_t>(m.log_time);
        visit(js, number);
      }
  }
  std::string topics() override {
    std::string have;
    for (const auto& [name, c] : files_)
      for (const auto& [id, ch] : c.channels)
        have += (have.empty() ? "" : ", ") + ch.topic + " (" + schemaOf(c, ch) + ")";
    return have.empty() ? "nothing" : have;
  }

 private:
  static std::string schemaOf(const mcap::Contents& c, const mcap::Channel& ch) {
    const auto it = c.schemas.find(ch.schema_id);
    return it == c.schemas.end() ? "no schema" : it->second.name;
  }
  std::vector<std::pair<std::string, mcap::Contents>> files_;
};

// The messages of an export, collected for one MCAP file.
class Ros2Sink : public bag::MessageSink {
 public:
  void writeString(const std::string& topic, std::int64_t ns, const std::string& data) override {
    add(topic, kStringType, ns, serializeString(data));
  }
  void writeJointState(const std::string& topic, const JointStateMessage& m) override {
    add(topic, kJointStateType, m.ns, serializeJointState(m));
  }
  std::vector<mcap::Schema> schemas;
  std::vector<mcap::Channel> channels;
  std::vector<mcap::Message> messages;
  std::map<std::string, std::uint64_t> counts;  ///< per topic
  std::map<std::string, std::string> types;     ///< per topic

 private:
  void add(const std::string& topic, const char* type, std::int64_t ns, std::string data) {
    std::uint16_t schema = 0, channel = 0;
    for (const auto& s : schemas)
      if (s.name == type) schema = s.id;
    if (schema == 0) {
      schema = static_cast<std::uint16_t>(schemas.size() + 1);
      schemas.push_back({schema, type, "ros2msg",
                         std::string(type) == kStringType
                             ? ros2::definitions::kStdMsgsString
                             : ros2::definitions::kSensorMsgsJointState});
    }
    for (const auto& c : channels)
      if (c.topic == topic) channel = c.id;
    if (channel == 0) {
      channel = static_cast<std::uint16_t>(channels.size() + 1);
      channels.push_back({channel, schema, topic, "cdr", {{"offered_qos_profiles", ""}}});
      types[topic] = type;
    }
    const auto t = static_cast<std::uint64_t>(ns);
    messages.push_back(
        {channel, static_cast<std::uint32_t>(++counts[topic]), t, t, std::move(data)});
  }
};

// The offered QoS rosbag2 records for a topic (reliable, volatile, keep last 10, the rest at
// its default: infinite durations) as a YAML list: of ints in version 5 (Humble), of names in 9.
std::string qosText(ros2::Distro d) {
  const bool humble = d == ros2::Distro::kHumble;
  const std::string inf = "\n    sec: 9223372036\n    nsec: 854775807";
  return std::string("- history: ") + (humble ? "1" : "keep_last") + "\n  depth: 10\n" +
         "  reliability: " + (humble ? "1" : "reliable") +
         "\n  durability: " + (humble ? "2" : "volatile") + "\n  deadline:" + inf +
         "\n  lifespan:" + inf + "\n  liveliness: " + (humble ? "1" : "automatic") +
         "\n  liveliness_lease_duration:" + inf + "\n  avoid_ros_namespace_conventions: false";
}

// The same in metadata.yaml: a quoted string in version 5, the list itself in 9.
std::string qosYaml(ros2::Distro d, const std::string& indent) {
  const std::string text = qosText(d);
  if (d == ros2::Distro::kHumble) {
    std::string q = "\"";
    for (const char c : text) q += c == '\n' ? std::string("\\n") : std::string(1, c);
    return q + "\"";
  }
  std::string out;
  size_t k = 0;
  while (k < text.size()) {
    const size_t e = std::min(text.find('\n', k), text.size());
    out += "\n" + indent + text.substr(k, e - k);
    k = e + 1;
  }
  return out;
}

std::string metadataYaml(const Ros2Sink& sink, const std::string& file, ros2::Distro d,
                         const char* storage) {
  std::uint64_t start = 0, end = 0;
  if (!sink.messages.empty()) {
    start = sink.messages.front().log_time;
    for (const auto& m : sink.messages) {
      start = std::min(start, m.log_time);
      end = std::max(end, m.log_time);
    }
  }
  const std::uint64_t duration = end - start;
  const bool humble = d == ros2::Distro::kHumble;
  std::ostringstream y;
  y << "rosbag2_bagfile_information:\n"
    << "  version: " << (humble ? 5 : 9) << "\n"
    << "  storage_identifier: " << storage << "\n"
    << "  duration:\n    nanoseconds: " << duration << "\n"
    << "  starting_time:\n    nanoseconds_since_epoch: " << start << "\n"
    << "  message_count: " << sink.messages.size() << "\n"
    << "  topics_with_message_count:\n";
  for (const auto& c : sink.channels) {
    y << "    - topic_metadata:\n"
      << "        name: " << c.topic << "\n"
      << "        type: " << sink.types.at(c.topic) << "\n"
      << "        serialization_format: cdr\n"
      << "        offered_qos_profiles: " << qosYaml(d, "          ") << "\n";
    if (!humble) y << "        type_description_hash: \"\"\n";
    y << "      message_count: " << sink.counts.at(c.topic) << "\n";
  }
  y << "  compression_format: \"\"\n"
    << "  compression_mode: \"\"\n"
    << "  relative_file_paths:\n    - " << file << "\n"
    << "  files:\n    - path: " << file << "\n"
    << "      starting_time:\n        nanoseconds_since_epoch: " << start << "\n"
    << "      duration:\n        nanoseconds: " << duration << "\n"
    << "      message_count: " << sink.messages.size() << "\n";
  if (!humble) y << "  custom_data: ~\n  ros_distro: jazzy\n";
  return y.str();
}

// The storage files a bag directory's metadata.yaml names, checked.
std::vector<std::string> storageFiles(const std::string& dir) {
  const std::string meta = (fs::path(dir) / "metadata.yaml").string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(meta);
  } catch (const YAML::Exception& e) {
    throw Error(meta + ":" + std::to_string(e.mark.line + 1) + ":" +
                std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  auto where = [&](const YAML::Node& n) {
    return meta + ":" + std::to_string(n.Mark().line + 1) + ":" +
           std::to_string(n.Mark().column + 1);
  };
  const YAML::Node info = root["rosbag2_bagfile_information"];
  if (!info || !info.IsMap()) throw Error(meta + ": no rosbag2_bagfile_information map");
  const YAML::Node storage = info["storage_identifier"];
  const std::string id = storage && storage.IsScalar() ? storage.Scalar() : "";
  if (id != "mcap" && id != "sqlite3")
    throw Error((storage ? where(storage) : meta) + ": storage_identifier '" + id +
                "' is not mcap or sqlite3");
  const std::string want = id == "mcap" ? ".mcap" : ".db3";
  const YAML::Node files = info["relative_file_paths"];
  if (!files || !files.IsSequence() || files.size() == 0)
    throw Error(meta + ": relative_file_paths names no storage file");
  std::vector<std::string> out;
  for (const auto& f : files) {
    if (!f.IsScalar()) throw Error(where(f) + ": a storage file is not a name");
    const fs::path p = fs::path(dir) / f.Scalar();
    if (!fs::is_regular_file(p))
      throw Error(where(f) + ": storage file " + p.string() + " does not exist");
    if (p.extension() != want)
      throw Error(where(f) + ": storage file " + p.string() + " is not a " + want +
                  " file, as storage_identifier " + id + " says");
    out.push_back(p.string());
  }
  const YAML::Node compression = info["compression_format"];
  if (compression && compression.IsScalar() && !compression.Scalar().empty())
    throw Error(where(compression) + ": file compression '" + compression.Scalar() +
                "' is not read (MCAP's own chunk compression is)");
  return out;
}

}  // namespace

std::string serializeJointState(const JointStateMessage& m) {
  std::vector<char*> names;
  for (const auto& n : m.name) names.push_back(const_cast<char*>(n.c_str()));
  char frame[] = "";
  sensor_msgs_msg_dds__JointState_ js{};
  js.header.stamp = {static_cast<int32_t>(m.ns / 1000000000),
                     static_cast<uint32_t>(m.ns % 1000000000)};
  js.header.frame_id = frame;
  ros2::view(js.name, names.data(), names.size());
  ros2::view(js.position, const_cast<double*>(m.position.data()), m.position.size());
  ros2::view(js.velocity, const_cast<double*>(m.velocity.data()), m.velocity.size());
  ros2::view(js.effort, const_cast<double*>(m.effort.data()), m.effort.size());
  return serialize(sensor_msgs_msg_dds__JointState__desc, &js);
}

JointStateMessage deserializeJointState(const std::string& cdr, const std::string& where) {
  sensor_msgs_msg_dds__JointState_ js{};
  deserialize(sensor_msgs_msg_dds__JointState__desc, cdr, &js, where);
  JointStateMessage out;
  out.ns = static_cast<std::int64_t>(js.header.stamp.sec) * 1000000000 + js.header.stamp.nanosec;
  for (uint32_t i = 0; i < js.name._length; ++i) out.name.emplace_back(js.name._buffer[i]);
  out.position.assign(js.position._buffer, js.position._buffer + js.position._length);
  out.velocity.assign(js.velocity._buffer, js.velocity._buffer + js.velocity._length);
  out.effort.assign(js.effort._buffer, js.effort._buffer + js.effort._length);
  dds_stream_free_sample(&js, sensor_msgs_msg_dds__JointState__desc.m_ops);
  return out;
}

Storage parseStorage(const std::string& s) {
  if (s == "mcap") return Storage::kMcap;
  if (s == "sqlite3") return Storage::kSqlite3;
  throw Error("storage '" + s + "' is not mcap or sqlite3");
}

bool isRos2Bag(const std::string& path) {
  const fs::path ext = fs::path(path).extension();
  return (fs::is_directory(path) && fs::exists(fs::path(path) / "metadata.yaml")) ||
         ext == ".mcap" || ext == ".db3";
}

Recording importBag(const std::string& path, const bag::ImportOptions& options,
                    const std::function<void(double)>& progress) {
  if (!fs::exists(path)) throw Error(path + ": no such bag");
  const std::vector<std::string> files =
      fs::is_directory(path) ? storageFiles(path) : std::vector<std::string>{path};
  std::vector<std::pair<std::string, mcap::Contents>> contents;
  for (const std::string& f : files) {
    const fs::path ext = fs::path(f).extension();
    if (ext == ".mcap")
      contents.emplace_back(f, mcap::read(readFile(f), f));
    else if (ext == ".db3")
      contents.emplace_back(f, db3::read(f));
    else
      throw Error(f + ": neither an MCAP (.mcap) nor an SQLite (.db3) storage file");
  }
  Ros2Source source(std::move(contents));
  try {
    return bag::recordingFromMessages(source, path, options, progress);
  } catch (const Error& e) {  // every error names the bag (e.g. the robot its metadata names)
    if (std::string(e.what()).find(path) == std::string::npos) throw Error(path + ": " + e.what());
    throw;
  }
}

void exportBag(const Recording& rec, const std::vector<std::string>& model_joint_names,
               const std::string& path, const bag::ExportOptions& options,
               const WriteOptions& write) {
  Ros2Sink sink;
  bag::messagesFromRecording(rec, model_joint_names, options, sink);
  const fs::path ext = fs::path(path).extension();
  const bool sqlite = ext == ".db3" || (ext != ".mcap" && write.storage == Storage::kSqlite3);
  // One storage file at `file`: MCAP bytes through an atomic write, or a new SQLite database.
  auto store = [&](const fs::path& file, const std::string& metadata) {
    if (!sqlite) {
      writeFileAtomically(file.string(), mcap::write(sink.schemas, sink.channels, sink.messages,
                                                     write.compression));
      return;
    }
    std::vector<std::string> qos(sink.channels.size(), qosText(write.distro));
    db3::write(file.string(), sink.schemas, sink.channels, sink.messages, qos, write.distro,
               metadata);
  };
  if (ext == ".mcap" || ext == ".db3") {
    // A bare file: a database is written beside it and renamed into place.
    const fs::path target = fs::absolute(path).lexically_normal();
    const fs::path tmp = target.parent_path() / ("." + target.filename().string() + ".tmp");
    fs::remove(tmp);
    try {
      store(sqlite ? tmp : target, metadataYaml(sink, target.filename().string(), write.distro,
                                                sqlite ? "sqlite3" : "mcap"));
      if (sqlite) fs::rename(tmp, target);
    } catch (...) {
      fs::remove(tmp);
      throw;
    }
    return;
  }
  // A bag directory, as ros2 bag record makes one: <dir>/<dir>_0.mcap (or .db3) and
  // metadata.yaml. It is written whole beside its place, then renamed there.
  if (fs::exists(path))
    throw Error(path + ": exists already (a ROS 2 bag is a new directory; or give a .mcap file)");
  const fs::path target = fs::absolute(path).lexically_normal();
  const std::string stem = target.filename().string();
  const fs::path tmp = target.parent_path() / ("." + stem + ".tmp");
  fs::remove_all(tmp);
  try {
    fs::create_directories(tmp);
    const std::string file = stem + (sqlite ? "_0.db3" : "_0.mcap");
    const std::string metadata =
        metadataYaml(sink, file, write.distro, sqlite ? "sqlite3" : "mcap");
    store(tmp / file, metadata);
    writeFileAtomically((tmp / "metadata.yaml").string(), metadata);
    fs::rename(tmp, target);
  } catch (const fs::filesystem_error& e) {
    fs::remove_all(tmp);
    throw Error(path + ": cannot write the bag: " + e.what());
  } catch (...) {
    fs::remove_all(tmp);
    throw;
  }
}

}  // namespace proprio::bag2
