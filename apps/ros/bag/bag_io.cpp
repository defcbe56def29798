#include "bag_io.h"

#include "bag_check.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <type_traits>

#include "proprio/atomic_file.h"
#include "proprio/error.h"
#include "proprio/live_input.h"
#include "proprio/robot_model.h"

namespace proprio::bag {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

/// Nanoseconds of the header stamp, or of the bag's receive time when the stamp is zero.
std::int64_t stampOf(const rosbag::MessageInstance& m, const std_msgs::Header& h) {
  return static_cast<std::int64_t>(h.stamp.isZero() ? m.getTime().toNSec() : h.stamp.toNSec());
}

/// Seconds since `offset_ns`, exact to the nanosecond (so 0.001 stays 0.001).
double secondsSince(std::int64_t ns, std::int64_t offset_ns) {
  return static_cast<double>(ns - offset_ns) / 1e9;
}

struct ExternalTorque {
  std::int64_t ns;
  std::vector<std::string> names;
  std::vector<double> effort;
};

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

}  // namespace

namespace {

// What proprio wrote into a bag about its recording (its meta, topics, time offset and
// trajectory starts), when it did.
struct BagMeta {
  std::string js_topic = "/joint_states", ext_topic;
  std::int64_t offset_ns = 0;
  bool have_offset = false, have_meta = false;
  std::vector<std::pair<double, long long>> traj_starts;
};

BagMeta readBagMeta(rosbag::Bag& bag, const std::string& bag_path, Recording& rec) {
  BagMeta bm;
  rosbag::View meta_view(bag, rosbag::TopicQuery(std::vector<std::string>{kMetaTopic}));
  for (const rosbag::MessageInstance& m : meta_view) {
    const auto s = instantiateChecked<std_msgs::String>(m, bag_path);
    if (!s) continue;
    const std::string where = bag_path + ": topic " + kMetaTopic;
    json j;
    try {
      j = json::parse(s->data);
    } catch (const json::exception& e) {
      throw Error(where + ": malformed JSON: " + e.what());
    }
    rec.meta = RecordingMeta::fromJson(j.at("meta").dump(), where);
    rec.meta.labelled = false;  // labels are not carried by the bag
    bm.offset_ns = std::llround(j.value("stamp_offset_s", 0.0) * 1e9);
    bm.have_offset = bm.have_meta = true;
    bm.js_topic = j.value("joint_states_topic", bm.js_topic);
    bm.ext_topic = j.value("external_torque_topic", bm.ext_topic);
    for (const auto& p : j.value("traj", json::array()))
      bm.traj_starts.emplace_back(p.at(0).get<double>(), p.at(1).get<long long>());
    break;
  }
  return bm;
}

sensor_msgs::JointState::ConstPtr jointStateOf(const rosbag::MessageInstance& m,
                                               const std::string& bag_path) {
  auto js = instantiateChecked<sensor_msgs::JointState>(m, bag_path);
  if (!js)
    throw Error(bag_path + ": topic " + m.getTopic() + " carries " + m.getDataType() +
                ", expected sensor_msgs/JointState");
  return js;
}

// The external torque first, all of it: each joint state takes the latest one not after it
// (messages of equal stamps on two topics come out of a bag in either order).
std::vector<ExternalTorque> readExternalTorque(rosbag::Bag& bag, const std::string& bag_path,
                                               const std::string& topic) {
  std::vector<ExternalTorque> ext;
  if (topic.empty()) return ext;
  rosbag::View ext_view(bag, rosbag::TopicQuery(topic));
  for (const rosbag::MessageInstance& m : ext_view) {
    const auto js = jointStateOf(m, bag_path);
    ext.push_back({stampOf(m, js->header), js->name, js->effort});
  }
  std::stable_sort(ext.begin(), ext.end(),
                   [](const ExternalTorque& a, const ExternalTorque& b) { return a.ns < b.ns; });
  return ext;
}

[[noreturn]] void noMessages(rosbag::Bag& bag, const std::string& bag_path,
                             const std::string& topic) {
  std::string have;
  rosbag::View all(bag);
  for (const rosbag::ConnectionInfo* c : all.getConnections())
    have += (have.empty() ? "" : ", ") + c->topic + " (" + c->datatype + ")";
  throw Error(bag_path + ": no messages on " + topic +
              "; the bag has: " + (have.empty() ? "nothing" : have));
}

// A joint state LiveInput refused (or took with a backward time): a bag is a record, so time
// must increase (late, repeated or backward stamps are errors), and the error says why.
[[noreturn]] void refuseJointState(const std::string& where, const LiveVerdict& v,
                                   const RobotModel& model, const sensor_msgs::JointState& js,
                                   const ImportOptions& options, const Recording& rec) {
  std::string detail = describe(v.issue);
  if (v.issue == InputIssue::kUnmappedJoints) {
    try {
      JointMapping::build(model.jointNames(), js.name, options.joint_names);
    } catch (const Error& e) {
      detail = e.what();
    }
  }
  if (v.issue == InputIssue::kTimeBackwards || v.issue == InputIssue::kDuplicateTime ||
      v.issue == InputIssue::kLate)
    detail += " (previous t = " + fmt(rec.samples.back().t) + " s)";
  throw Error(where + ": " + detail);
}

// The nominal rate from the median step, when the bag does not say.
void estimateRate(Recording& rec) {
  std::vector<double> dt;
  for (size_t i = 1; i < rec.samples.size(); ++i)
    dt.push_back(rec.samples[i].t - rec.samples[i - 1].t);
  if (dt.empty()) return;
  std::nth_element(dt.begin(), dt.begin() + dt.size() / 2, dt.end());
  rec.meta.rate_hz = std::round(1.0 / dt[dt.size() / 2]);
}

Recording readBag(const std::string& bag_path, const ImportOptions& options,
                  const std::function<void(double)>& progress) {
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw Error(bag_path + ": not a readable ROS 1 bag: " + e.what());
  }
  // The recording's own meta and trajectory ids, when proprio wrote the bag.
  Recording rec;
  rec.meta.source = "robot";
  rec.meta.labelled = false;
  BagMeta bm = readBagMeta(bag, bag_path, rec);
  if (!options.joint_states_topic.empty()) bm.js_topic = options.joint_states_topic;
  if (!options.external_torque_topic.empty()) bm.ext_topic = options.external_torque_topic;
  if (!options.robot.empty()) rec.meta.robot = options.robot;
  if (rec.meta.robot.empty()) rec.meta.robot = "iiwa14";
  const RobotModel model = RobotModel::load(rec.meta.robot);
  rec.meta.joints = model.dof();

  LiveInputOptions lo;
  lo.joint_names = options.joint_names;
  lo.gap_reset_s = options.new_traj_gap_s;
  lo.external_max_age_s = 0.05;
  LiveInput input(model, lo);
  const std::vector<ExternalTorque> ext = readExternalTorque(bag, bag_path, bm.ext_topic);
  rosbag::View view(bag, rosbag::TopicQuery(bm.js_topic));
  const size_t total = view.size();
  if (total == 0) noMessages(bag, bag_path, bm.js_topic);
  size_t seen = 0, js_count = 0, next_ext = 0, next_traj = 0;
  long long traj = 0;
  for (const rosbag::MessageInstance& m : view) {
    ++seen;
    if (progress && seen % 2000 == 0) progress(static_cast<double>(seen) / total);
    const auto js = jointStateOf(m, bag_path);
    const std::int64_t stamp = stampOf(m, js->header);
    if (!bm.have_offset) {
      bm.offset_ns = stamp;
      bm.have_offset = true;
    }
    const double t = secondsSince(stamp, bm.offset_ns);
    const std::string where = bag_path + ": topic " + m.getTopic() + ", message " +
                              std::to_string(seen) + " (t = " + fmt(t) + " s)";
    // The latest external torque at or before this stamp.
    while (next_ext < ext.size() && ext[next_ext].ns <= stamp) {
      const ExternalTorque& e = ext[next_ext++];
      const double te = secondsSince(e.ns, bm.offset_ns);
      const LiveVerdict ve = input.externalTorque(te, e.names, e.effort);
      if (!ve.accept)
        throw Error(bag_path + ": topic " + bm.ext_topic + ", message " + std::to_string(next_ext) +
                    " (t = " + fmt(te) + " s): " + describe(ve.issue));
    }
    ++js_count;
    const LiveVerdict v = input.jointState(t, js->name, js->position, js->velocity, js->effort);
    if (!v.accept || (v.has_issue && v.issue == InputIssue::kTimeBackwards))
      refuseJointState(where, v, model, *js, options, rec);
    Sample s = input.sample();
    s.t = t;
    // Trajectory ids: the bag's own, else a new id after each long gap.
    if (!bm.traj_starts.empty()) {
      while (next_traj < bm.traj_starts.size() && bm.traj_starts[next_traj].first <= t + 1e-9)
        traj = bm.traj_starts[next_traj++].second;
    } else if (v.has_issue && v.issue == InputIssue::kGap) {
      ++traj;
    }
    rec.samples.push_back(s);
    rec.traj.push_back(traj);
  }
  if (js_count == 0) throw Error(bag_path + ": no messages on " + bm.js_topic);
  if (!bm.have_meta) estimateRate(rec);
  if (progress) progress(1.0);
  return rec;
}

}  // namespace

Recording importBag(const std::string& bag_path, const ImportOptions& options,
                    const std::function<void(double)>& progress) {
  if (!fs::exists(bag_path)) throw Error(bag_path + ": no such bag file");
  if (!fs::is_regular_file(bag_path)) throw Error(bag_path + ": not a regular file");
  checkBagStructure(bag_path);  // rosbag trusts the sizes and counts it reads
  try {
    return readBag(bag_path, options, progress);
  } catch (const Error& e) {  // every error names the bag (e.g. the robot its metadata names)
    if (std::string(e.what()).find(bag_path) == std::string::npos)
      throw Error(bag_path + ": " + e.what());
    throw;
  } catch (const std::exception& e) {  // rosbag's and the message deserializers' errors
    throw Error(bag_path + ": cannot read the bag: " + e.what());
  }
}

// The recording's messages: the proprio metadata, then per sample the external torque (when
// carried) and the joint state.
static void writeMessages(rosbag::Bag& bag, const Recording& rec,
                          const std::vector<std::string>& names, const ExportOptions& options) {
  const int n = rec.meta.joints;
  const double t0 = rec.samples.empty() ? 0.0 : rec.samples.front().t;
  json meta = {{"meta", json::parse(rec.meta.toJson())},
               {"stamp_offset_s", options.stamp_offset_s},
               {"joint_states_topic", options.joint_states_topic},
               {"external_torque_topic", options.external_torque_topic},
               {"traj", json::array()}};
  for (size_t i = 0; i < rec.samples.size(); ++i)
    if (i == 0 || rec.traj[i] != rec.traj[i - 1])
      meta["traj"].push_back({rec.samples[i].t, rec.traj[i]});
  std_msgs::String meta_msg;
  meta_msg.data = meta.dump();
  const std::int64_t offset_ns = std::llround(options.stamp_offset_s * 1e9);
  auto stamp_at = [&](double t) {
    ros::Time stamp;
    stamp.fromNSec(static_cast<std::uint64_t>(std::llround(t * 1e9) + offset_ns));
    return stamp;
  };
  bag.write(kMetaTopic, stamp_at(t0), meta_msg);

  sensor_msgs::JointState js, ext;
  js.name = names;
  ext.name = names;
  js.position.resize(static_cast<size_t>(n));
  js.effort.resize(static_cast<size_t>(n));
  ext.effort.resize(static_cast<size_t>(n));
  for (const Sample& s : rec.samples) {
    const ros::Time stamp = stamp_at(s.t);
    js.header.stamp = stamp;
    js.velocity.resize(s.has_dq ? static_cast<size_t>(n) : 0);
    for (int j = 0; j < n; ++j) {
      const auto k = static_cast<size_t>(j);
      js.position[k] = s.q[j];
      js.effort[k] = s.tau[j];
      if (s.has_dq) js.velocity[k] = s.dq[j];
    }
    if (s.has_tau_ext_robot && !options.external_torque_topic.empty()) {
      ext.header.stamp = stamp;
      for (int j = 0; j < n; ++j) ext.effort[static_cast<size_t>(j)] = s.tau_ext_robot[j];
      bag.write(options.external_torque_topic, stamp, ext);  // before the joint state
    }
    bag.write(options.joint_states_topic, stamp, js);
  }
}

void exportBag(const Recording& rec, const std::vector<std::string>& model_joint_names,
               const std::string& bag_path, const ExportOptions& options) {
  const int n = rec.meta.joints;
  const std::vector<std::string>& names =
      options.joint_names.empty() ? model_joint_names : options.joint_names;
  if (static_cast<int>(names.size()) != n)
    throw Error("export-bag: " + std::to_string(names.size()) + " joint names for " +
                std::to_string(n) + " joints");
  if (!rec.samples.empty() && rec.samples.front().t + options.stamp_offset_s <= 0.0)
    throw Error("export-bag: the first sample's time plus the stamp offset must be positive");
  // rosbag writes the file itself (it seeks back to its header): a regular file only.
  AtomicFile out(bag_path, AtomicFile::Target::kRegular);
  // A failed write leaves rosbag's Bag unable to close without throwing again, and its
  // destructor would then end the process; such a Bag is kept (reachable, never destroyed)
  // once its error has been reported.
  static auto* const kAbandoned = new std::vector<rosbag::Bag*>;  // never destroyed, by design
  auto bag = std::make_unique<rosbag::Bag>();
  try {
    bag->open(out.writingPath(), rosbag::bagmode::Write);
    writeMessages(*bag, rec, names, options);
    bag->close();
  } catch (const std::exception& e) {
    kAbandoned->push_back(bag.release());
    throw Error(bag_path + ": cannot write the bag: " + e.what());
  }
  out.commit();
}

}  // namespace proprio::bag
