// proprio import-bag / export-bag: ROS 1 and ROS 2 bags <-> recordings.
#include <iostream>
#include <memory>

#include "bag_commands.h"
#include "commands.h"
#include "common.h"
#include "proprio/core/recording.h"

#if defined(PROPRIO_WITH_ROSBAG) || defined(PROPRIO_WITH_ROS2BAG)
#define PROPRIO_BAG_NOTE "."
#else
#define PROPRIO_BAG_NOTE " (needs a build with ROS 1 or Cyclone DDS; this one has neither)."
#endif

namespace proprio::cli {
namespace {

// import-bag / export-bag, or an error where proprio was built without any bag format.
int runBag(bool import, const ImportBagArgs& i, const ExportBagArgs& e) {
#if defined(PROPRIO_WITH_ROSBAG) || defined(PROPRIO_WITH_ROS2BAG)
  return import ? runImportBag(i) : runExportBag(e);
#else
  (void)import, (void)i, (void)e;
  std::cerr << "proprio: error: this proprio was built without ROS 1 or Cyclone DDS (install the "
               "packages of scripts/install-deps.sh and rebuild)\n";
  return 2;
#endif
}

}  // namespace

void addImportBag(CLI::App& app, Commands& commands) {
  auto ibag = std::make_shared<ImportBagArgs>();
  auto* c_ibag = app.add_subcommand(
      "import-bag",
      "Convert a ROS 1 bag (.bag) or ROS 2 bag (a rosbag2 directory, a .mcap or a .db3 file) "
      "of sensor_msgs/JointState (position, velocity, effort = joint torque) into "
      "a recording" PROPRIO_BAG_NOTE);
  c_ibag->add_option("bag", ibag->bag, "The .bag file, ROS 2 bag directory, .mcap or .db3 file")
      ->required();
  c_ibag->add_option("--out", ibag->out, "Recording directory to write")->required();
  c_ibag->add_option("--joint-states", ibag->joint_states_topic,
                     "JointState topic (default: as the bag's proprio metadata says, else "
                     "/joint_states)");
  c_ibag->add_option("--external-torque", ibag->external_torque_topic,
                     "JointState topic whose effort is the robot's own external-torque estimate "
                     "(becomes tau_ext_robot; default: the metadata's, else none)");
  c_ibag->add_option("--robot", ibag->robot,
                     "Robot model (default: the bag's proprio metadata, else iiwa14)");
  c_ibag
      ->add_option("--joint-names", ibag->joint_names,
                   "Message name of each model joint, comma-separated (default: by name, "
                   "else by trailing number)")
      ->delimiter(',');
  commands.push_back({c_ibag, [ibag] { return runBag(true, *ibag, ExportBagArgs{}); }});
}

void addExportBag(CLI::App& app, Commands& commands) {
  auto ebag = std::make_shared<ExportBagArgs>();
  auto* c_ebag = app.add_subcommand(
      "export-bag",
      "Write a recording as a bag of sensor_msgs/JointState (+ external torque) messages: a "
      "ROS 1 bag for rosbag play (--out *.bag) or a ROS 2 bag for ros2 bag play (--out DIR, "
      "a new rosbag2 directory; or *.mcap, *.db3)" PROPRIO_BAG_NOTE);
  c_ebag->add_option("data", ebag->data, "Recording directory")->required();
  c_ebag
      ->add_option("--out", ebag->out, "The .bag file, new ROS 2 bag directory, .mcap or .db3 file")
      ->required();
  c_ebag
      ->add_option("--distro", ebag->distro,
                   "ROS 2 bags: metadata.yaml as humble (version 5) or jazzy (version 9) writes it")
      ->check(CLI::IsMember({"humble", "jazzy"}))
      ->capture_default_str();
  c_ebag->add_option("--compression", ebag->compression, "ROS 2 bags: MCAP chunk compression")
      ->check(CLI::IsMember({"none", "zstd", "lz4"}))
      ->capture_default_str();
  c_ebag->add_option("--joint-states", ebag->joint_states_topic, "JointState topic")
      ->capture_default_str();
  c_ebag
      ->add_option("--external-torque", ebag->external_torque_topic,
                   "Topic for tau_ext_robot (as JointState effort), when the recording has it")
      ->capture_default_str();
  c_ebag
      ->add_option("--joint-names", ebag->joint_names,
                   "Joint names in the messages, comma-separated (default: the model's)")
      ->delimiter(',');
  commands.push_back({c_ebag, [ebag] { return runBag(false, ImportBagArgs{}, *ebag); }});
}

}  // namespace proprio::cli
