#include "bag_recording.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "proprio/core/error.h"
#include "proprio/core/live_input.h"
#include "proprio/core/robot_model.h"

namespace proprio::bag {

using nlohmann::json;

namespace {

/// Seconds since `offset_ns`, exact to the nanosecond (so 0.001 stays 0.001).
double secondsSince(std::int64_t ns, std::int64_t offset_ns) {
  return static_cast<double>(ns - offset_ns) / 1e9;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// What proprio wrote into a bag about its recording (its meta, topics, time offset and
// trajectory starts), when it did.
struct BagMeta {
  std::string js_topic = "/joint_states", ext_topic;
  std::int64_t offset_ns = 0;
  bool have_offset = false, have_meta = false;
  std::vector<std::pair<double, long long>> traj_starts;
};

BagMeta readBagMeta(MessageSource& source, const std::string& bag_path, Recording& rec) {
  BagMeta bm;
  std::string data;
  if (!source.firstString(kMetaTopic, data)) return bm;
  const std::string where = bag_path + ": topic " + kMetaTopic;
  json j;
  try {
    j = json::parse(data);
  } catch (const json::exception& e) {
    throw Error(where + ": malformed JSON: " + e.what());
  }
  try {
    rec.meta = RecordingMeta::fromJson(j.at("meta").dump(), where);
    bm.offset_ns = std::llround(j.value("stamp_offset_s", 0.0) * 1e9);
    bm.js_topic = j.value("joint_states_topic", bm.js_topic);
    bm.ext_topic = j.value("external_torque_topic", bm.ext_topic);
    for (const auto& p : j.value("traj", json::array()))
      bm.traj_starts.emplace_back(p.at(0).get<double>(), p.at(1).get<long long>());
  } catch (const json::exception& e) {
    throw Error(where + ": " + e.what());
  }
  rec.meta.labelled = false;  // labels are not carried by the bag
  bm.have_offset = bm.have_meta = true;
  return bm;
}

// The external torque first, all of it: each joint state takes the latest one not after it
// (messages of equal stamps on two topics come out of a bag in either order).
std::vector<JointStateMessage> readExternalTorque(MessageSource& source, const std::string& topic) {
  std::vector<JointStateMessage> ext;
  if (topic.empty()) return ext;
  source.forEachJointState(topic, [&](const JointStateMessage& m, size_t) { ext.push_back(m); });
  std::stable_sort(
      ext.begin(), ext.end(),
      [](const JointStateMessage& a, const JointStateMessage& b) { return a.ns < b.ns; });
  return ext;
}

// A joint state LiveInput refused (or took with a backward time): a bag is a record, so time
// must increase (late, repeated or backward stamps are errors), and the error says why.
[[noreturn]] void refuseJointState(const std::string& where, const LiveVerdict& v,
                                   const RobotModel& model, const JointStateMessage& js,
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

// Why `topic` is not a topic name both ROS 1 and ROS 2 accept, or "": absolute, of letters,
// digits, '_' and '/', no empty token, no token starting with a digit (ROS 1's graph resource
// names; ros2/rmw validate_full_topic_name.h).
std::string topicProblem(const std::string& topic) {
  if (topic.empty()) return "is empty";
  if (topic[0] != '/') return "is not absolute (it must start with '/')";
  if (topic.back() == '/') return "ends with '/'";
  for (size_t i = 0; i < topic.size(); ++i) {
    const char c = topic[i];
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '/')
      return std::string("holds '") + c + "' (only letters, digits, '_' and '/')";
    if (c == '/' && i + 1 < topic.size()) {
      if (topic[i + 1] == '/') return "holds '//'";
      if (std::isdigit(static_cast<unsigned char>(topic[i + 1])))
        return "has a token starting with a digit";
    }
  }
  return "";
}

// The names an export writes: every topic valid, every joint name given once.
void checkExportNames(const ExportOptions& options, const std::vector<std::string>& names) {
  auto topic = [](const char* option, const std::string& t) {
    if (const std::string p = topicProblem(t); !p.empty())
      throw Error("export-bag: " + std::string(option) + " '" + t + "' " + p);
  };
  topic("--joint-states", options.joint_states_topic);
  if (!options.external_torque_topic.empty())
    topic("--external-torque", options.external_torque_topic);
  if (options.external_torque_topic == options.joint_states_topic)
    throw Error("export-bag: --external-torque and --joint-states are the same topic '" +
                options.joint_states_topic + "'");
  for (size_t i = 0; i < names.size(); ++i) {
    if (names[i].empty())
      throw Error("export-bag: joint name " + std::to_string(i + 1) + " is empty");
    for (size_t k = 0; k < i; ++k)
      if (names[k] == names[i])
        throw Error("export-bag: joint name '" + names[i] + "' is given twice (joints " +
                    std::to_string(k + 1) + " and " + std::to_string(i + 1) + ")");
  }
}

}  // namespace

Recording recordingFromMessages(MessageSource& source, const std::string& bag_path,
                                const ImportOptions& options,
                                const std::function<void(double)>& progress) {
  // The recording's own meta and trajectory ids, when proprio wrote the bag.
  Recording rec;
  rec.meta.source = "robot";
  rec.meta.labelled = false;
  BagMeta bm = readBagMeta(source, bag_path, rec);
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
  const std::vector<JointStateMessage> ext = readExternalTorque(source, bm.ext_topic);
  const size_t total = source.count(bm.js_topic);
  if (total == 0)
    throw Error(bag_path + ": no messages on " + bm.js_topic + "; the bag has: " + source.topics());
  size_t next_ext = 0, next_traj = 0;
  long long traj = 0;
  source.forEachJointState(bm.js_topic, [&](const JointStateMessage& js, size_t number) {
    if (progress && number % 2000 == 0) progress(static_cast<double>(number) / total);
    if (!bm.have_offset) {
      bm.offset_ns = js.ns;
      bm.have_offset = true;
    }
    const double t = secondsSince(js.ns, bm.offset_ns);
    const std::string where = bag_path + ": topic " + bm.js_topic + ", message " +
                              std::to_string(number) + " (t = " + fmt(t) + " s)";
    // The latest external torque at or before this stamp.
    while (next_ext < ext.size() && ext[next_ext].ns <= js.ns) {
      const JointStateMessage& e = ext[next_ext++];
      const double te = secondsSince(e.ns, bm.offset_ns);
      const LiveVerdict ve = input.externalTorque(te, e.name, e.effort);
      if (!ve.accept)
        throw Error(bag_path + ": topic " + bm.ext_topic + ", message " + std::to_string(next_ext) +
                    " (t = " + fmt(te) + " s): " + describe(ve.issue));
    }
    const LiveVerdict v = input.jointState(t, js.name, js.position, js.velocity, js.effort);
    if (!v.accept || (v.has_issue && v.issue == InputIssue::kTimeBackwards))
      refuseJointState(where, v, model, js, options, rec);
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
  });
  if (rec.samples.empty()) throw Error(bag_path + ": no messages on " + bm.js_topic);
  if (!bm.have_meta) estimateRate(rec);
  if (progress) progress(1.0);
  return rec;
}

void messagesFromRecording(const Recording& rec, const std::vector<std::string>& model_joint_names,
                           const ExportOptions& options, MessageSink& sink) {
  const int n = rec.meta.joints;
  const std::vector<std::string>& names =
      options.joint_names.empty() ? model_joint_names : options.joint_names;
  if (static_cast<int>(names.size()) != n)
    throw Error("export-bag: " + std::to_string(names.size()) + " joint names for " +
                std::to_string(n) + " joints");
  checkExportNames(options, names);
  if (!rec.samples.empty() && rec.samples.front().t + options.stamp_offset_s <= 0.0)
    throw Error("export-bag: the first sample's time plus the stamp offset must be positive");
  const double t0 = rec.samples.empty() ? 0.0 : rec.samples.front().t;
  json meta = {{"meta", json::parse(rec.meta.toJson())},
               {"stamp_offset_s", options.stamp_offset_s},
               {"joint_states_topic", options.joint_states_topic},
               {"external_torque_topic", options.external_torque_topic},
               {"traj", json::array()}};
  for (size_t i = 0; i < rec.samples.size(); ++i)
    if (i == 0 || rec.traj[i] != rec.traj[i - 1])
      meta["traj"].push_back({rec.samples[i].t, rec.traj[i]});
  const std::int64_t offset_ns = std::llround(options.stamp_offset_s * 1e9);
  auto ns_at = [&](double t) { return std::llround(t * 1e9) + offset_ns; };
  sink.writeString(kMetaTopic, ns_at(t0), meta.dump());

  JointStateMessage js, ext;
  js.name = names;
  ext.name = names;
  js.position.resize(static_cast<size_t>(n));
  js.effort.resize(static_cast<size_t>(n));
  ext.effort.resize(static_cast<size_t>(n));
  for (const Sample& s : rec.samples) {
    js.ns = ns_at(s.t);
    js.velocity.resize(s.has_dq ? static_cast<size_t>(n) : 0);
    for (int j = 0; j < n; ++j) {
      const auto k = static_cast<size_t>(j);
      js.position[k] = s.q[j];
      js.effort[k] = s.tau[j];
      if (s.has_dq) js.velocity[k] = s.dq[j];
    }
    if (s.has_tau_ext_robot && !options.external_torque_topic.empty()) {
      ext.ns = js.ns;
      for (int j = 0; j < n; ++j) ext.effort[static_cast<size_t>(j)] = s.tau_ext_robot[j];
      sink.writeJointState(options.external_torque_topic, ext);  // before the joint state
    }
    sink.writeJointState(options.joint_states_topic, js);
  }
}

}  // namespace proprio::bag
