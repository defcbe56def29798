// import-bag / export-bag: their options, and the commands themselves where proprio is built
// with ROS 1 or ROS 2 bags (bag_commands.cpp).
#pragma once

#include <string>
#include <vector>

namespace proprio::cli {

struct ImportBagArgs {
  std::string bag, out, robot;
  std::string joint_states_topic;  // "": the bag's proprio metadata, else /joint_states
  std::string external_torque_topic;
  std::vector<std::string> joint_names;
};
struct ExportBagArgs {
  std::string data, out;
  std::string joint_states_topic = "/joint_states";
  std::string external_torque_topic = "/external_torque";
  std::vector<std::string> joint_names;
  std::string distro = "jazzy";      // ROS 2 bags: metadata.yaml of humble (5) or jazzy (9)
  std::string compression = "zstd";  // ROS 2 bags: MCAP chunks none, zstd or lz4
  std::string storage = "mcap";      // ROS 2 bag directories: mcap or sqlite3 (.db3)
};

int runImportBag(const ImportBagArgs& a);
int runExportBag(const ExportBagArgs& a);

}  // namespace proprio::cli
