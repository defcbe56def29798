// ROS 2 bags: a recording through rosbag2 directories (Humble's and Jazzy's metadata) and .mcap
// files (uncompressed, zstd, lz4) and back, unchanged; against an independent MCAP
// implementation (@mcap/core, tests/ros2/js/mcap.mjs) both ways; and corrupted bags, which
// must end in an error naming the file, never in a crash or a recording that differs.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "mcap.h"
#include "proprio/core/error.h"
#include "proprio/sim/simulator.h"
#include "rosbag2.h"
#include "tools.h"

namespace proprio {
namespace {

namespace fs = std::filesystem;

const fs::path kWork =
    fs::temp_directory_path() / ("proprio_bag2_test_" + std::to_string(::getpid()));

const Recording& recording() {
  static const Recording rec = [] {
    SimulationOptions so;
    so.scenario = "mixed";
    so.duration_s = 2.0;
    so.seed = 3;
    return simulate(RobotModel::load("iiwa14"), "iiwa14", so);
  }();
  return rec;
}

const std::vector<std::string>& names() {
  static const std::vector<std::string> n = RobotModel::load("iiwa14").jointNames();
  return n;
}

// The same samples, values and trajectories (what a bag carries).
void expectSame(const Recording& a, const Recording& b, const std::string& what) {
  ASSERT_EQ(a.samples.size(), b.samples.size()) << what;
  EXPECT_EQ(a.traj, b.traj) << what;
  EXPECT_EQ(a.meta.robot, b.meta.robot) << what;
  EXPECT_EQ(a.meta.rate_hz, b.meta.rate_hz) << what;
  for (size_t i = 0; i < a.samples.size(); ++i) {
    const Sample &x = a.samples[i], &y = b.samples[i];
    ASSERT_NEAR(x.t, y.t, 1e-9) << what << " sample " << i;
    ASSERT_EQ(x.q, y.q) << what << " sample " << i;
    ASSERT_EQ(x.tau, y.tau) << what << " sample " << i;
    ASSERT_EQ(x.has_dq, y.has_dq) << what;
    if (x.has_dq) ASSERT_EQ(x.dq, y.dq) << what << " sample " << i;
    ASSERT_EQ(x.has_tau_ext_robot, y.has_tau_ext_robot) << what;
    if (x.has_tau_ext_robot) ASSERT_EQ(x.tau_ext_robot, y.tau_ext_robot) << what << " sample " << i;
  }
}

int run(const std::string& args, std::string& out) {
  return ros2test::runNode("mcap.mjs", args, out);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Ros2Bag : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { fs::create_directories(kWork); }
  static void TearDownTestSuite() { fs::remove_all(kWork); }
};

TEST_F(Ros2Bag, RoundTripsARecordingThroughEachStorageAndCompression) {
  const Recording& rec = recording();
  ASSERT_TRUE(rec.samples.front().has_tau_ext_robot);
  struct Case {
    std::string path;
    ros2::Distro distro;
    mcap::Compression compression;
    bag2::Storage storage;
  };
  const auto kMcap = bag2::Storage::kMcap, kSqlite = bag2::Storage::kSqlite3;
  const std::vector<Case> cases = {
      {"humble_bag", ros2::Distro::kHumble, mcap::Compression::kZstd, kMcap},
      {"jazzy_bag", ros2::Distro::kJazzy, mcap::Compression::kLz4, kMcap},
      {"plain.mcap", ros2::Distro::kJazzy, mcap::Compression::kNone, kMcap},
      {"zstd.mcap", ros2::Distro::kJazzy, mcap::Compression::kZstd, kMcap},
      {"humble_db3_bag", ros2::Distro::kHumble, mcap::Compression::kNone, kSqlite},
      {"jazzy_db3_bag", ros2::Distro::kJazzy, mcap::Compression::kNone, kSqlite},
      {"bare.db3", ros2::Distro::kJazzy, mcap::Compression::kNone, kMcap}};
  for (const Case& c : cases) {
    const std::string path = (kWork / c.path).string();
    bag2::exportBag(rec, names(), path, {}, {c.distro, c.compression, c.storage});
    EXPECT_TRUE(bag2::isRos2Bag(path));
    expectSame(rec, bag2::importBag(path, {}), c.path);
  }
  // A directory is a new bag: an existing one is not overwritten.
  EXPECT_THROW(bag2::exportBag(rec, names(), (kWork / "humble_bag").string(), {}, {}), Error);
}

TEST_F(Ros2Bag, MetadataIsRosbag2sForHumbleAndJazzy) {
  const Recording& rec = recording();
  for (const auto& [dir, version] :
       {std::pair<std::string, int>{"meta_humble", 5}, {"meta_jazzy", 9}}) {
    const fs::path path = kWork / dir;
    bag2::exportBag(
        rec, names(), path.string(), {},
        {version == 5 ? ros2::Distro::kHumble : ros2::Distro::kJazzy, mcap::Compression::kZstd});
    const YAML::Node info =
        YAML::LoadFile((path / "metadata.yaml").string())["rosbag2_bagfile_information"];
    EXPECT_EQ(info["version"].as<int>(), version);
    EXPECT_EQ(info["storage_identifier"].as<std::string>(), "mcap");
    EXPECT_EQ(info["relative_file_paths"][0].as<std::string>(), dir + "_0.mcap");
    EXPECT_TRUE(fs::is_regular_file(path / (dir + "_0.mcap")));
    EXPECT_EQ(info["message_count"].as<size_t>(), 2 * rec.samples.size() + 1);
    EXPECT_EQ(info["files"][0]["message_count"].as<size_t>(), 2 * rec.samples.size() + 1);
    EXPECT_EQ(info["duration"]["nanoseconds"].as<long long>(),
              std::llround((rec.samples.back().t - rec.samples.front().t) * 1e9));
    std::map<std::string, std::string> types;
    for (const auto& t : info["topics_with_message_count"]) {
      const auto m = t["topic_metadata"];
      types[m["name"].as<std::string>()] = m["type"].as<std::string>();
      EXPECT_EQ(m["serialization_format"].as<std::string>(), "cdr");
      // Offered QoS: a YAML string of a list (version 5), a YAML list (9).
      const YAML::Node qos = version == 5 ? YAML::Load(m["offered_qos_profiles"].as<std::string>())
                                          : m["offered_qos_profiles"];
      ASSERT_TRUE(qos.IsSequence()) << dir;
      EXPECT_EQ(qos[0]["reliability"].as<std::string>(), version == 5 ? "1" : "reliable");
      EXPECT_EQ(static_cast<bool>(m["type_description_hash"]), version >= 7);
    }
    EXPECT_EQ(types["/joint_states"], "sensor_msgs/msg/JointState");
    EXPECT_EQ(types["/external_torque"], "sensor_msgs/msg/JointState");
    EXPECT_EQ(types["/proprio/recording"], "std_msgs/msg/String");
    EXPECT_EQ(static_cast<bool>(info["ros_distro"]), version >= 8);
  }
}

// @mcap/core reads proprio's files through their summary and indexes, and foxglove's CDR
// decoder finds each sample's values; a file @mcap/core writes (chunked by it, zstd, messages
// serialized by foxglove) imports to the same recording.
TEST_F(Ros2Bag, McapCoreReadsWhatProprioWritesAndTheReverse) {
  const Recording& rec = recording();
  for (const std::string& compression : {"zstd", "lz4", "none"}) {
    const std::string file = (kWork / ("ours_" + compression + ".mcap")).string();
    bag2::exportBag(rec, names(), file, {},
                    {ros2::Distro::kJazzy, mcap::parseCompression(compression)});
    const std::string json_file = (kWork / ("ours_" + compression + ".json")).string();
    std::string out;
    ASSERT_EQ(run("read " + file + " " + json_file, out), 0)
        << out << "\n(tests/ros2/js needs `npm ci`: scripts/install-npm.sh runs it)";
    const nlohmann::json j = nlohmann::json::parse(slurp(json_file));
    EXPECT_EQ(j["profile"], "ros2");
    const auto& js = j["topics"]["/joint_states"];
    EXPECT_EQ(js["type"], "sensor_msgs/msg/JointState");
    EXPECT_EQ(js["encoding"], "cdr");
    ASSERT_EQ(js["messages"].size(), rec.samples.size()) << compression;
    for (size_t i = 0; i < rec.samples.size(); ++i) {
      const auto& v = js["messages"][i]["values"];
      const Sample& s = rec.samples[i];
      const long long ns = std::llround(s.t * 1e9) + 1000000000LL;  // ExportOptions' 1 s offset
      ASSERT_EQ(v["header"]["stamp"]["sec"].get<long long>() * 1000000000LL +
                    v["header"]["stamp"]["nanosec"].get<long long>(),
                ns)
          << i;
      for (int k = 0; k < 7; ++k) {
        ASSERT_EQ(v["position"][k].get<double>(), s.q[k]) << i;
        ASSERT_EQ(v["effort"][k].get<double>(), s.tau[k]) << i;
        ASSERT_EQ(v["velocity"][k].get<double>(), s.dq[k]) << i;
      }
      ASSERT_EQ(v["name"][0], names()[0]);
    }
    EXPECT_EQ(j["topics"]["/external_torque"]["messages"].size(), rec.samples.size());
    ASSERT_EQ(j["topics"]["/proprio/recording"]["messages"].size(), 1u);
  }
  const std::string theirs = (kWork / "theirs.mcap").string();
  std::string out;
  ASSERT_EQ(run("copy " + (kWork / "ours_none.mcap").string() + " " + theirs + " zstd", out), 0)
      << out;
  expectSame(rec, bag2::importBag(theirs, {}), "@mcap/core's file");
}

// A sample as the JointState an export writes, stamped `offset_ns` + t.
bag::JointStateMessage jointStateOf(const Sample& s, long long offset_ns) {
  bag::JointStateMessage m;
  m.ns = std::llround(s.t * 1e9) + offset_ns;
  m.name = names();
  for (int k = 0; k < 7; ++k) {
    m.position.push_back(s.q[k]);
    m.velocity.push_back(s.dq[k]);
    m.effort.push_back(s.tau[k]);
  }
  return m;
}

using ros2test::toHex;

int python(const std::string& args, std::string& out) {
  return ros2test::runCommand(
      std::string("/usr/bin/python3 ") + PROPRIO_SOURCE_DIR + "/tests/ros2/db3_check.py " + args,
      out);
}

// The .db3 storage read by Python's sqlite3 with rosbag2's tables (tests/ros2/db3_check.py):
// Humble's schema 3 and Jazzy's 4 column by column, every message there in time order with
// the bytes of ROS 2's CDR; and a bag it writes with rosbag2's CREATE statements (rows not in
// time order) imports to the same samples.
TEST_F(Ros2Bag, SqliteStorageIsRosbag2sBothWays) {
  const Recording& rec = recording();
  for (const auto& [distro, version] :
       {std::pair{ros2::Distro::kHumble, 3}, std::pair{ros2::Distro::kJazzy, 4}}) {
    const std::string file = (kWork / ("v" + std::to_string(version) + ".db3")).string();
    bag2::exportBag(rec, names(), file, {}, {distro, mcap::Compression::kNone});
    const std::string json_file = file + ".json";
    std::string out;
    ASSERT_EQ(python("inspect " + file + " " + json_file, out), 0) << out;
    const nlohmann::json j = nlohmann::json::parse(slurp(json_file));
    EXPECT_EQ(j["integrity"], "ok");
    EXPECT_EQ(j["schema"][0][0], version);
    std::vector<std::string> topic_columns = {"id", "name", "type", "serialization_format",
                                              "offered_qos_profiles"};
    if (version == 4) topic_columns.push_back("type_description_hash");
    EXPECT_EQ(j["columns"]["topics"].get<std::vector<std::string>>(), topic_columns);
    EXPECT_EQ(j["columns"]["messages"].get<std::vector<std::string>>(),
              (std::vector<std::string>{"id", "topic_id", "timestamp", "data"}));
    EXPECT_EQ(j["definitions"].is_null(), version == 3);
    if (version == 4) {
      bool joint_state = false;
      for (const auto& d : j["definitions"])
        joint_state = joint_state ||
                      (d[0] == "sensor_msgs/msg/JointState" && d[1] == "ros2msg" &&
                       d[2].get<std::string>().find("MSG: std_msgs/Header") != std::string::npos);
      EXPECT_TRUE(joint_state);
    }
    EXPECT_EQ(j["metadata"][0][0], version == 3 ? 5 : 9);
    const auto& js = j["messages"]["/joint_states"];
    EXPECT_EQ(js["count"], rec.samples.size());
    EXPECT_TRUE(js["ascending"].get<bool>());
    const bag::JointStateMessage first = jointStateOf(rec.samples[0], 1000000000LL);
    EXPECT_EQ(js["first_hex"], toHex(bag2::serializeJointState(first)));
    EXPECT_EQ(js["first_timestamp"], first.ns);
  }
  // Theirs: every sample's JointState, written by Python in reverse row order.
  nlohmann::json spec = {
      {"topics", {{{"name", "/joint_states"}, {"type", "sensor_msgs/msg/JointState"}}}},
      {"messages", nlohmann::json::array()}};
  for (const Sample& s : rec.samples) {
    const bag::JointStateMessage m = jointStateOf(s, 5000000000LL);
    const std::string hex = toHex(bag2::serializeJointState(m));
    spec["messages"].push_back({{"topic", "/joint_states"}, {"timestamp", m.ns}, {"hex", hex}});
  }
  const std::string spec_file = (kWork / "theirs.json").string();
  std::ofstream(spec_file) << spec.dump();
  for (int version : {3, 4}) {
    const std::string theirs = (kWork / ("theirs_v" + std::to_string(version) + ".db3")).string();
    std::string out;
    ASSERT_EQ(python("write " + spec_file + " " + theirs + " " + std::to_string(version), out), 0)
        << out;
    const Recording got = bag2::importBag(theirs, {});
    ASSERT_EQ(got.samples.size(), rec.samples.size());
    for (size_t i = 0; i < rec.samples.size(); ++i) {
      ASSERT_NEAR(got.samples[i].t, rec.samples[i].t - rec.samples[0].t, 1e-9) << i;
      ASSERT_EQ(got.samples[i].q, rec.samples[i].q) << i;
      ASSERT_EQ(got.samples[i].tau, rec.samples[i].tau) << i;
      ASSERT_EQ(got.samples[i].dq, rec.samples[i].dq) << i;
    }
  }
  // Not a database, or one without rosbag2's tables: an error naming the file.
  const std::string junk = (kWork / "junk.db3").string();
  std::ofstream(junk) << "this is not SQLite";
  EXPECT_THROW(bag2::importBag(junk, {}), Error);
  try {
    bag2::importBag(junk, {});
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(junk), std::string::npos) << e.what();
  }
}

// Every byte of a bag changed in turn: an error naming the file, or (where the byte is in a
// part the reader does not need, such as the summary) the same recording. Never a crash, a
// hang or different samples. Truncations fail naming the file.
TEST_F(Ros2Bag, CorruptedBagsAreRefusedNamingTheFile) {
  Recording small = recording();
  small.samples.resize(120);
  small.traj.resize(120);
  for (const auto c : {mcap::Compression::kNone, mcap::Compression::kZstd}) {
    const std::string good = (kWork / "good.mcap").string();
    bag2::exportBag(small, names(), good, {}, {ros2::Distro::kJazzy, c});
    const std::string bytes = slurp(good);
    const Recording want = bag2::importBag(good, {});
    const std::string bad = (kWork / "bad.mcap").string();
    size_t errors = 0, same = 0;
    // Every byte (every third of an uncompressed file's messages); PROPRIO_BAG_SWEEP_STEP
    // thins it out further under the sanitizers.
    const char* sweep = std::getenv("PROPRIO_BAG_SWEEP_STEP");
    const size_t thin = sweep ? std::max(1, std::atoi(sweep)) : 1;
    const size_t step = (c == mcap::Compression::kNone ? 3 : 1) * thin;
    for (size_t i = 0; i < bytes.size(); i += (i < 400 || i + 600 > bytes.size()) ? 1 : step) {
      std::string b = bytes;
      b[i] = static_cast<char>(b[i] ^ 0x5a);
      std::ofstream(bad, std::ios::binary) << b;
      try {
        const Recording got = bag2::importBag(bad, {});
        expectSame(want, got, "byte " + std::to_string(i) + " changed");
        ++same;
      } catch (const Error& e) {
        ASSERT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
        ++errors;
      }
    }
    EXPECT_GT(errors, same) << "most bytes matter";
    for (size_t n :
         {size_t{0}, size_t{7}, size_t{8}, size_t{100}, bytes.size() / 2, bytes.size() - 1}) {
      std::ofstream(bad, std::ios::binary) << bytes.substr(0, n);
      EXPECT_THROW(bag2::importBag(bad, {}), Error) << n;
    }
  }
}

// Names ROS would refuse are refused before anything is written, for either format.
// A changed byte of a .db3 file: SQLite refuses a broken structure and the CDR check a broken
// length, each naming the file; a changed value inside a message cannot be detected (the format
// has no checksum) and is read as it stands. Never a crash or a hang.
TEST_F(Ros2Bag, CorruptedSqliteBagsNeverCrash) {
  Recording small = recording();
  small.samples.resize(120);
  small.traj.resize(120);
  const std::string good = (kWork / "good.db3").string();
  bag2::exportBag(small, names(), good, {}, {});
  const std::string bytes = slurp(good);
  const std::string bad = (kWork / "bad.db3").string();
  const char* sweep = std::getenv("PROPRIO_BAG_SWEEP_STEP");
  const size_t step = 7 * (sweep ? std::max(1, std::atoi(sweep)) : 1);
  size_t errors = 0, read = 0;
  for (size_t i = 0; i < bytes.size(); i += step) {
    std::string b = bytes;
    b[i] = static_cast<char>(b[i] ^ 0x5a);
    fs::remove(bad);
    std::ofstream(bad, std::ios::binary) << b;
    try {
      bag2::importBag(bad, {});
      ++read;
    } catch (const Error& e) {
      ASSERT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
      ++errors;
    }
  }
  EXPECT_GT(errors, 0u);
  EXPECT_GT(read, 0u);
}

TEST_F(Ros2Bag, ExportRefusesTopicAndJointNamesRosWouldNot) {
  const std::string out = (kWork / "names.mcap").string();
  auto expectError = [&](const bag::ExportOptions& o, const std::string& says) {
    try {
      bag2::exportBag(recording(), names(), out, o, {});
      ADD_FAILURE() << "no error for " << says;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(out)) << says;
  };
  for (const auto& [topic, says] : std::vector<std::pair<std::string, std::string>>{
           {"", "is empty"},
           {"joint_states", "is not absolute"},
           {"/joint states", "holds ' '"},
           {"/a//b", "holds '//'"},
           {"/robot/1st", "token starting with a digit"},
           {"/js/", "ends with '/'"}}) {
    bag::ExportOptions o;
    o.joint_states_topic = topic;
    expectError(o, says);
  }
  bag::ExportOptions same;
  same.external_torque_topic = same.joint_states_topic;
  expectError(same, "are the same topic");
  bag::ExportOptions dup;
  dup.joint_names = {"a", "b", "c", "d", "e", "f", "a"};
  expectError(dup, "joint name 'a' is given twice (joints 1 and 7)");
  bag::ExportOptions empty;
  empty.joint_names = {"a", "b", "", "d", "e", "f", "g"};
  expectError(empty, "joint name 3 is empty");
}

TEST_F(Ros2Bag, BadMetadataIsRefusedNamingTheLine) {
  const fs::path dir = kWork / "meta_bad";
  bag2::exportBag(recording(), names(), dir.string(), {}, {});
  const std::string meta = slurp(dir / "metadata.yaml");
  auto expectError = [&](const std::string& text, const std::string& says) {
    std::ofstream(dir / "metadata.yaml") << text;
    try {
      bag2::importBag(dir.string(), {});
      ADD_FAILURE() << "no error for " << says;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  std::string sqlite = meta;
  sqlite.replace(sqlite.find("storage_identifier: mcap"), 24, "storage_identifier: sqlite3");
  expectError(sqlite, "meta_bad_0.mcap is not a .db3 file, as storage_identifier sqlite3 says");
  std::string other = meta;
  other.replace(other.find("storage_identifier: mcap"), 24, "storage_identifier: tape");
  expectError(other, "metadata.yaml:3:23: storage_identifier 'tape' is not mcap or sqlite3");
  std::string missing = meta;
  missing.replace(missing.find("    - meta_bad_0.mcap"), 21, "    - nowhere_0.mcap");
  expectError(missing, "nowhere_0.mcap does not exist");
  expectError("rosbag2_bagfile_information: [\n", "metadata.yaml:");
  expectError("something_else: 1\n", "no rosbag2_bagfile_information map");
  std::ofstream(dir / "metadata.yaml") << meta;
  EXPECT_NO_THROW(bag2::importBag(dir.string(), {}));
}

}  // namespace
}  // namespace proprio
