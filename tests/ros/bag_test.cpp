// Bags <-> recordings: the round trip keeps every sample (times to the nanosecond of ROS time); a
// foreign bag (other joint names and order, no velocity, no stamps) imports; bad bags fail with the
// bag, topic and message named.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <sensor_msgs/JointState.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "bag_io.h"
#include "proprio/core/error.h"
#include "proprio/sim/simulator.h"
#include "support/file_size_limit.h"

namespace proprio {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("proprio_bag_test_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// A bag exported from `seconds` of simulated free motion (seed 5) in dir: its path and bytes.
std::pair<std::string, std::string> exportedFreeMotion(const fs::path& dir, double seconds) {
  const RobotModel model = RobotModel::load("iiwa14");
  SimulationOptions so;
  so.scenario = "free";
  so.duration_s = seconds;
  so.seed = 5;
  const std::string path = (dir / "good.bag").string();
  bag::exportBag(simulate(model, "iiwa14", so), model.jointNames(), path, {});
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return {path, ss.str()};
}

TEST(Bag, RoundTripGivesTheSameSamples) {
  const RobotModel model = RobotModel::load("iiwa14");
  SimulationOptions so;
  so.scenario = "mixed";
  so.duration_s = 3.0;
  so.seed = 11;
  const fs::path dir = tempDir("roundtrip");
  Recording rec = simulate(model, "iiwa14", so);
  // Two trajectories and a recording that starts late, to check ids and times survive.
  for (size_t i = rec.samples.size() / 2; i < rec.samples.size(); ++i) rec.traj[i] = 7;
  for (Sample& s : rec.samples) s.t += 0.25;
  rec.save((dir / "rec").string());
  const Recording saved = Recording::load((dir / "rec").string());
  bag::exportBag(saved, model.jointNames(), (dir / "rec.bag").string(), {});
  const Recording back = bag::importBag((dir / "rec.bag").string(), {});
  back.save((dir / "back").string());
  const Recording loaded = Recording::load((dir / "back").string());

  ASSERT_EQ(loaded.samples.size(), saved.samples.size());
  EXPECT_EQ(loaded.meta.robot, saved.meta.robot);
  EXPECT_EQ(loaded.meta.scenario, saved.meta.scenario);
  EXPECT_EQ(loaded.meta.seed, saved.meta.seed);
  EXPECT_EQ(loaded.meta.rate_hz, saved.meta.rate_hz);
  for (size_t i = 0; i < saved.samples.size(); ++i) {
    const Sample &a = saved.samples[i], &b = loaded.samples[i];
    ASSERT_NEAR(a.t, b.t, 0.6e-9) << i;  // ROS time has nanoseconds
    ASSERT_EQ(saved.traj[i], loaded.traj[i]) << i;
    ASSERT_EQ(a.q, b.q) << i;
    ASSERT_EQ(a.dq, b.dq) << i;
    ASSERT_EQ(a.tau, b.tau) << i;
    ASSERT_EQ(a.has_tau_ext_robot, b.has_tau_ext_robot) << i;
    if (a.has_tau_ext_robot) ASSERT_EQ(a.tau_ext_robot, b.tau_ext_robot) << i;
  }
}

// A bag as another system writes it: iiwa_stack names in reverse order with a gripper joint,
// no velocity, header stamps zero (the bag's receive time is used).
TEST(Bag, ImportsAForeignBag) {
  const fs::path dir = tempDir("foreign");
  const std::string path = (dir / "foreign.bag").string();
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (int i = 0; i < 200; ++i) {
      sensor_msgs::JointState js;
      js.name = {"gripper"};
      js.position = {0.0};
      js.effort = {0.0};
      for (int j = 7; j >= 1; --j) {
        js.name.push_back("iiwa_joint_" + std::to_string(j));
        js.position.push_back(0.01 * j + 1e-4 * i);
        js.effort.push_back(10.0 * j);
      }
      ros::Time t;
      t.fromNSec(1'700'000'000'000'000'000ULL + static_cast<uint64_t>(i) * 1'000'000ULL);
      bag.write("/iiwa/joint_states", t, js);
    }
  }
  bag::ImportOptions o;
  o.joint_states_topic = "/iiwa/joint_states";
  const Recording rec = bag::importBag(path, o);
  ASSERT_EQ(rec.samples.size(), 200u);
  EXPECT_EQ(rec.meta.robot, "iiwa14");
  EXPECT_EQ(rec.meta.rate_hz, 1000.0);
  EXPECT_DOUBLE_EQ(rec.samples[0].t, 0.0);
  EXPECT_DOUBLE_EQ(rec.samples[199].t, 0.199);
  EXPECT_FALSE(rec.samples[0].has_dq);
  for (int j = 0; j < 7; ++j) {
    EXPECT_DOUBLE_EQ(rec.samples[5].q[j], 0.01 * (j + 1) + 5e-4);
    EXPECT_DOUBLE_EQ(rec.samples[5].tau[j], 10.0 * (j + 1));
  }
}

TEST(Bag, BadBagsAreNamed) {
  const fs::path dir = tempDir("bad");
  auto expectError = [](const std::string& path, const bag::ImportOptions& o,
                        const std::string& needle) {
    try {
      bag::importBag(path, o);
      ADD_FAILURE() << "no error for " << path;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectError((dir / "missing.bag").string(), {}, "no such bag file");
  { std::ofstream((dir / "text.bag").string()) << "not a bag\n"; }
  expectError((dir / "text.bag").string(), {}, "not a readable ROS 1 bag");
  // Time going backwards and a NaN: the message and its time are named.
  const std::string path = (dir / "backwards.bag").string();
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    for (int i = 0; i < 10; ++i) {
      sensor_msgs::JointState js;
      for (int j = 1; j <= 7; ++j) js.name.push_back("joint" + std::to_string(j));
      js.position.assign(7, 0.0);
      js.effort.assign(7, 1.0);
      js.header.stamp.fromSec(i == 6 ? 1.002 : 1.0 + 0.001 * i);
      bag.write("/joint_states", ros::Time(1.0 + 0.001 * i), js);
    }
  }
  expectError(path, {}, "message 7 (t = 0.002 s): a message older than the one before it");
  expectError(path, {}, "previous t = 0.005 s");
  bag::ImportOptions wrong;
  wrong.joint_states_topic = "/nothing";
  expectError(path, wrong, "the bag has: /joint_states (sensor_msgs/JointState)");
  bag::ImportOptions names;
  names.joint_names = {"a", "b", "c", "d", "e", "f", "g"};
  expectError(path, names, "no message joint for model joint 1 ('a')");
}

// One corrupted byte anywhere in a bag: import ends quickly with an error naming the bag, or
// imports (a byte of a value); it never crashes, hangs or allocates without bound (rosbag alone
// grew past 3 GB on a corrupted count). Every byte of the headers and index is tried with
// several values, and a stride of the message data.
TEST(Bag, EveryCorruptedByteEndsInAnErrorOrARecording) {
  const fs::path dir = tempDir("corrupt");
  const std::string bytes = exportedFreeMotion(dir, 0.2).second;
  ASSERT_GT(bytes.size(), 4096u);
  // Every byte of the bag header's fields, of the first chunk's header and first messages, and
  // of the connection, chunk-info and index records at the end; a stride through the messages.
  std::vector<size_t> positions;
  // PROPRIO_BAG_SWEEP_STEP > 1 (the sanitizer build, ~10x slower) takes every n-th byte.
  const char* step_env = std::getenv("PROPRIO_BAG_SWEEP_STEP");
  const size_t step = step_env ? std::max(1, std::atoi(step_env)) : 1;
  auto every = [&](size_t from, size_t to) {
    for (size_t p = from; p < std::min(to, bytes.size()); p += step) positions.push_back(p);
  };
  every(0, 600);
  every(4096, 4500);
  for (size_t p = 4500; p + 1500 < bytes.size(); p += 97) positions.push_back(p);
  every(bytes.size() - 1500, bytes.size());
  const std::string bad = (dir / "bad.bag").string();
  int errors = 0, imported = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t p : positions) {
    const unsigned char flipped = static_cast<unsigned char>(bytes[p] ^ 0x40);
    for (const unsigned char v :
         {static_cast<unsigned char>(0x00), static_cast<unsigned char>(0xFF), flipped}) {
      if (static_cast<unsigned char>(bytes[p]) == v) continue;
      std::string copy = bytes;
      copy[p] = static_cast<char>(v);
      { std::ofstream(bad, std::ios::binary) << copy; }
      try {
        bag::importBag(bad, {});
        ++imported;
      } catch (const Error& e) {
        ++errors;
        ASSERT_NE(std::string(e.what()).find(bad), std::string::npos)
            << "byte " << p << ": " << e.what();
      }
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GT(errors, static_cast<int>(1000 / step));
  EXPECT_GT(imported, 0);  // a flipped bit of a joint angle is still a bag
  std::cout << positions.size() << " positions, " << errors << " errors, " << imported
            << " imported in " << s << " s\n";
  fs::remove_all(dir);
}

// A full disk (a file size limit, SIGXFSZ ignored) while rosbag writes: an error naming the
// bag, no abort (rosbag's Bag threw again from its destructor), no temporary file, the old bag
// kept.
TEST(Bag, ExportOnAFullDiskFailsCleanly) {
  const RobotModel model = RobotModel::load("iiwa14");
  SimulationOptions so;
  so.scenario = "free";
  so.duration_s = 2.0;
  const Recording rec = simulate(model, "iiwa14", so);
  const fs::path dir = tempDir("full");
  const std::string path = (dir / "rec.bag").string();
  { std::ofstream(path) << "old"; }
  std::string what;
  {
    test::FileSizeLimit full(64 * 1024);
    ASSERT_TRUE(full.ok());
    try {
      bag::exportBag(rec, model.jointNames(), path, {});
    } catch (const Error& e) {
      what = e.what();
    }
  }
  EXPECT_NE(what.find(path + ": cannot write the bag"), std::string::npos) << what;
  std::ifstream in(path);
  std::string content;
  std::getline(in, content);
  EXPECT_EQ(content, "old");
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string(), "rec.bag") << "left over: " << e.path();
  fs::remove_all(dir);
}

// A JointState whose array count is corrupted: ROS's deserializer would size its vector from it
// (21 GB for this one, found by fuzz_bag); the count is checked against the message's bytes.
TEST(Bag, ACorruptedArrayCountIsRefusedBeforeDeserializing) {
  const RobotModel model = RobotModel::load("iiwa14");
  const fs::path dir = tempDir("count");
  auto [path, bytes] = exportedFreeMotion(dir, 0.05);
  // The first message's position count follows its last joint name.
  const std::string last = model.jointNames().back() + std::string("\x07\0\0\0", 4);
  const size_t at = bytes.find(last);
  ASSERT_NE(at, std::string::npos);
  bytes.replace(at + last.size() - 4, 4, std::string("\xF0\xFF\xFF\xFF", 4));
  { std::ofstream(path, std::ios::binary) << bytes; }
  try {
    bag::importBag(path, {});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("corrupt message: field 'position'"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace proprio
