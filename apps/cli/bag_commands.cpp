// import-bag / export-bag: ROS 1 bags (apps/ros/bag) and ROS 2 bags (apps/ros2/bag2) <->
// recordings. Built with either.
#include <filesystem>
#include <iostream>

#include "bag_commands.h"
#include "bag_recording.h"
#include "common.h"
#ifdef PROPRIO_WITH_ROSBAG
#include "bag_io.h"
#endif
#ifdef PROPRIO_WITH_ROS2BAG
#include "rosbag2.h"
#endif
#include "proprio/core/atomic_file.h"
#include "proprio/core/error.h"
#include "proprio/core/robot_model.h"

namespace proprio::cli {
namespace {

namespace fs = std::filesystem;

// A ROS 2 bag (a rosbag2 directory or .mcap file) or else a ROS 1 bag, by what this build reads.
Recording readBag(const std::string& path, const bag::ImportOptions& o,
                  const std::function<void(double)>& progress) {
#ifdef PROPRIO_WITH_ROS2BAG
  if (bag2::isRos2Bag(path)) return bag2::importBag(path, o, progress);
#endif
#ifdef PROPRIO_WITH_ROSBAG
  return bag::importBag(path, o, progress);
#else
  (void)o, (void)progress;
  throw Error(path +
              ": not a ROS 2 bag (a directory with metadata.yaml, or a .mcap file), and "
              "this proprio was built without ROS 1 for .bag files");
#endif
}

// A ROS 1 bag for a path ending in .bag, else a ROS 2 bag.
void writeBag(const Recording& rec, const std::vector<std::string>& names, const ExportBagArgs& a,
              const bag::ExportOptions& o) {
  if (fs::path(a.out).extension() == ".bag") {
#ifdef PROPRIO_WITH_ROSBAG
    bag::exportBag(rec, names, a.out, o);
    return;
#else
    throw Error(a.out +
                ": a .bag file needs a build with ROS 1; give a directory or a .mcap "
                "file for a ROS 2 bag");
#endif
  }
#ifdef PROPRIO_WITH_ROS2BAG
  bag2::WriteOptions w;
  w.distro = ros2::parseDistro(a.distro);
  w.compression = mcap::parseCompression(a.compression);
  w.storage = bag2::parseStorage(a.storage);
  bag2::exportBag(rec, names, a.out, o, w);
#else
  (void)rec, (void)names, (void)o;
  throw Error(a.out + ": a ROS 2 bag needs a build with Cyclone DDS; give a .bag file");
#endif
}

// The size of a file, or of the files in a directory.
std::uintmax_t bytesOf(const std::string& path) {
  if (!fs::is_directory(path)) return fs::file_size(path);
  std::uintmax_t n = 0;
  for (const auto& e : fs::directory_iterator(path))
    if (e.is_regular_file()) n += e.file_size();
  return n;
}

}  // namespace

int runImportBag(const ImportBagArgs& a) {
  refuseInputAsOutput("--out", a.out, {a.bag});
  refuseInputAsOutput("--out", (std::filesystem::path(a.out) / "meta.json").string(), {a.bag});
  refuseInputAsOutput("--out", (std::filesystem::path(a.out) / "samples.csv").string(), {a.bag});
  bag::ImportOptions o;
  o.joint_states_topic = a.joint_states_topic;
  o.external_torque_topic = a.external_torque_topic;
  o.robot = a.robot;
  o.joint_names = a.joint_names;
  std::cerr << "import-bag: reading " << a.bag << "\n";
  const auto progress = [](double f) {
    std::cerr << "\rimport-bag: " << static_cast<int>(100 * f) << " %" << std::flush;
  };
  const Recording rec = readBag(a.bag, o, progress);
  std::cerr << "\n";
  rec.save(a.out);
  long with_ext = 0;
  for (const Sample& s : rec.samples) with_ext += s.has_tau_ext_robot;
  std::cerr << "import-bag: " << a.out << ": " << rec.samples.size() << " samples, "
            << rec.duration() << " s at " << rec.meta.rate_hz << " Hz, robot " << rec.meta.robot
            << ", velocity " << (rec.samples.front().has_dq ? "from the bag" : "derived later")
            << ", external torque on " << with_ext << " samples\n";
  return 0;
}

int runExportBag(const ExportBagArgs& a) {
  refuseInputAsOutput("--out", a.out, {a.data});
  const Recording rec = Recording::load(a.data);
  const RobotModel model = loadRobot(Recording::resolveRobot(a.data, rec.meta.robot));
  bag::ExportOptions o;
  o.joint_states_topic = a.joint_states_topic;
  o.external_torque_topic = a.external_torque_topic;
  o.joint_names = a.joint_names;
  writeBag(rec, model.jointNames(), a, o);
  std::cerr << "export-bag: " << a.out << ": " << rec.samples.size() << " JointState messages on "
            << o.joint_states_topic << " (" << bytesOf(a.out) / 1024 << " KiB)\n";
  return 0;
}

}  // namespace proprio::cli
