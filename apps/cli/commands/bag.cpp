// proprio import-bag / export-bag: ROS 1 bags <-> recordings.
#include <iostream>
#include <memory>

#include "bag_commands.h"
#include "commands.h"
#include "common.h"
#include "proprio/recording.h"

#ifdef PROPRIO_WITH_ROSBAG
#define PROPRIO_BAG_NOTE "."
#else
#define PROPRIO_BAG_NOTE " (needs a build with ROS 1; this one has none)."
#endif

namespace proprio::cli {
namespace {

// import-bag / export-bag, or an error where proprio was built without ROS 1.
int runBag(bool import, const ImportBagArgs& i, const ExportBagArgs& e) {
#ifdef PROPRIO_WITH_ROSBAG
  return import ? runImportBag(i) : runExportBag(e);
#else
  (void)import, (void)i, (void)e;
  std::cerr << "proprio: error: this proprio was built without ROS 1 (install the ROS "
               "packages of scripts/install-deps.sh and rebuild)\n";
  return 2;
#endif
}

}  // namespace

void addImportBag(CLI::App& app, Commands& commands) {
  auto ibag = std::make_shared<ImportBagArgs>();
  auto* c_ibag = app.add_subcommand(
      "import-bag",
      "Convert a ROS 1 bag of sensor_msgs/JointState (position, velocity, effort = joint "
      "torque) into a recording" PROPRIO_BAG_NOTE);
  c_ibag->add_option("bag", ibag->bag, "The .bag file")->required();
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
      "Write a recording as a ROS 1 bag of sensor_msgs/JointState (+ external torque) "
      "messages, for rosbag play" PROPRIO_BAG_NOTE);
  c_ebag->add_option("data", ebag->data, "Recording directory")->required();
  c_ebag->add_option("--out", ebag->out, "The .bag file to write")->required();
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
