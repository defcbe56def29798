// import-bag / export-bag: ROS 1 bags <-> recordings (apps/ros/bag). Built with ROS 1 only.
#include <filesystem>
#include <iostream>

#include "bag_commands.h"
#include "bag_io.h"
#include "common.h"
#include "proprio/atomic_file.h"
#include "proprio/error.h"
#include "proprio/robot_model.h"

namespace proprio::cli {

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
  const Recording rec = bag::importBag(a.bag, o, [](double f) {
    std::cerr << "\rimport-bag: " << static_cast<int>(100 * f) << " %" << std::flush;
  });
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
  bag::exportBag(rec, model.jointNames(), a.out, o);
  std::cerr << "export-bag: " << a.out << ": " << rec.samples.size() << " JointState messages on "
            << o.joint_states_topic << " (" << std::filesystem::file_size(a.out) / 1024
            << " KiB)\n";
  return 0;
}

}  // namespace proprio::cli
