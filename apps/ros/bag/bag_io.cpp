#include "bag_io.h"

#include "bag_check.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <type_traits>

#include "proprio/core/atomic_file.h"
#include "proprio/core/error.h"

namespace proprio::bag {

namespace fs = std::filesystem;

namespace {

/// Nanoseconds of the header stamp, or of the bag's receive time when the stamp is zero.
std::int64_t stampOf(const rosbag::MessageInstance& m, const std_msgs::Header& h) {
  return static_cast<std::int64_t>(h.stamp.isZero() ? m.getTime().toNSec() : h.stamp.toNSec());
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// The message, its serialized bytes checked first (the deserializer trusts the counts in them);
// null when it is of another type, as instantiate() gives.
template <typename T>
boost::shared_ptr<T> instantiateChecked(const rosbag::MessageInstance& m, const std::string& bag) {
  const std::string md5 = m.getMD5Sum();
  if (md5 != ros::message_traits::MD5Sum<T>::value() && md5 != "*") return {};
  std::vector<std::uint8_t> bytes(m.size());
  ros::serialization::OStream out(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  m.write(out);
  const std::string where =
      bag + ": topic " + m.getTopic() + " at " + fmt(m.getTime().toSec()) + " s";
  if constexpr (std::is_same_v<T, sensor_msgs::JointState>)
    checkJointStateBytes(bytes.data(), bytes.size(), where);
  else
    checkStringBytes(bytes.data(), bytes.size(), where);
  return m.instantiate<T>();
}

// A ROS 1 bag's messages, through rosbag.
class RosbagSource : public MessageSource {
 public:
  explicit RosbagSource(const std::string& path) : path_(path) {
    try {
      bag_.open(path, rosbag::bagmode::Read);
    } catch (const rosbag::BagException& e) {
      throw Error(path + ": not a readable ROS 1 bag: " + e.what());
    }
  }
  bool firstString(const std::string& topic, std::string& data) override {
    rosbag::View view(bag_, rosbag::TopicQuery(std::vector<std::string>{topic}));
    for (const rosbag::MessageInstance& m : view) {
      const auto s = instantiateChecked<std_msgs::String>(m, path_);
      if (!s) continue;
      data = s->data;
      return true;
    }
    return false;
  }
  size_t count(const std::string& topic) override {
    return rosbag::View(bag_, rosbag::TopicQuery(topic)).size();
  }
  void forEachJointState(
      const std::string& topic,
      const std::function<void(const JointStateMessage&, size_t)>& visit) override {
    rosbag::View view(bag_, rosbag::TopicQuery(topic));
    size_t number = 0;
    JointStateMessage out;
    for (const rosbag::MessageInstance& m : view) {
      const auto js = instantiateChecked<sensor_msgs::JointState>(m, path_);
      if (!js)
        throw Error(path_ + ": topic " + m.getTopic() + " carries " + m.getDataType() +
                    ", expected sensor_msgs/JointState");
      out.ns = stampOf(m, js->header);
      out.name = js->name;
      out.position = js->position;
      out.velocity = js->velocity;
      out.effort = js->effort;
      visit(out, ++number);
    }
  }
  std::string topics() override {
    std::string have;
    rosbag::View all(bag_);
    for (const rosbag::ConnectionInfo* c : all.getConnections())
      have += (have.empty() ? "" : ", ") + c->topic + " (" + c->datatype + ")";
    return have.empty() ? "nothing" : have;
  }

 private:
  std::string path_;
  rosbag::Bag bag_;
};

// Messages into a ROS 1 bag, through rosbag.
class RosbagSink : public MessageSink {
 public:
  explicit RosbagSink(rosbag::Bag& bag) : bag_(bag) {}
  void writeString(const std::string& topic, std::int64_t ns, const std::string& data) override {
    std_msgs::String s;
    s.data = data;
    bag_.write(topic, stamp(ns), s);
  }
  void writeJointState(const std::string& topic, const JointStateMessage& m) override {
    js_.header.stamp = stamp(m.ns);
    js_.name = m.name;
    js_.position = m.position;
    js_.velocity = m.velocity;
    js_.effort = m.effort;
    bag_.write(topic, js_.header.stamp, js_);
  }

 private:
  static ros::Time stamp(std::int64_t ns) {
    ros::Time t;
    t.fromNSec(static_cast<std::uint64_t>(ns));
    return t;
  }
  rosbag::Bag& bag_;
  sensor_msgs::JointState js_;
};

}  // namespace

Recording importBag(const std::string& bag_path, const ImportOptions& options,
                    const std::function<void(double)>& progress) {
  if (!fs::exists(bag_path)) throw Error(bag_path + ": no such bag file");
  if (!fs::is_regular_file(bag_path)) throw Error(bag_path + ": not a regular file");
  checkBagStructure(bag_path);  // rosbag trusts the sizes and counts it reads
  try {
    RosbagSource source(bag_path);
    return recordingFromMessages(source, bag_path, options, progress);
  } catch (const Error& e) {  // every error names the bag (e.g. the robot its metadata names)
    if (std::string(e.what()).find(bag_path) == std::string::npos)
      throw Error(bag_path + ": " + e.what());
    throw;
  } catch (const std::exception& e) {  // rosbag's and the message deserializers' errors
    throw Error(bag_path + ": cannot read the bag: " + e.what());
  }
}

void exportBag(const Recording& rec, const std::vector<std::string>& model_joint_names,
               const std::string& bag_path, const ExportOptions& options) {
  // rosbag writes the file itself (it seeks back to its header): a regular file only.
  AtomicFile out(bag_path, AtomicFile::Target::kRegular);
  // A failed write leaves rosbag's Bag unable to close without throwing again, and its
  // destructor would then end the process; such a Bag is kept (reachable, never destroyed)
  // once its error has been reported.
  static auto* const kAbandoned = new std::vector<rosbag::Bag*>;  // never destroyed, by design
  auto bag = std::make_unique<rosbag::Bag>();
  try {
    bag->open(out.writingPath(), rosbag::bagmode::Write);
    RosbagSink sink(*bag);
    messagesFromRecording(rec, model_joint_names, options, sink);
    bag->close();
  } catch (const Error&) {
    kAbandoned->push_back(bag.release());
    throw;
  } catch (const std::exception& e) {
    kAbandoned->push_back(bag.release());
    throw Error(bag_path + ": cannot write the bag: " + e.what());
  }
  out.commit();
}

}  // namespace proprio::bag
