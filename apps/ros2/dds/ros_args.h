// A ROS 2 node's command line and parameters, as rcl reads them without rclcpp: the arguments
// between `--ros-args` and `--` (ros2/rcl: rcl/arguments.h) — `-r/--remap [node:]from:=to`,
// `-r __node:=name`, `-r __ns:=/ns`, `-p/--param name:=value`, `--params-file FILE`,
// `-e/--enclave` — and the parameter files of rcl_yaml_param_parser (`<node>:` or `/**:`,
// then `ros__parameters:`, nested maps joined by '.').
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <string>
#include <vector>

#include "ros_common/node_settings.h"
#include "ros_names.h"

namespace proprio::ros2 {

struct RosArgs {
  std::string node_name;  ///< `-r __node:=`; empty: the node's own default
  std::string ns;         ///< `-r __ns:=`; empty: "/"
  std::string enclave;    ///< `-e`; empty: "/"
  std::vector<Remap> remaps;
  std::vector<std::string> params_files;
  std::vector<std::pair<std::string, std::string>> params;  ///< `-p name:=value`, in order
  std::vector<std::string> other;  ///< the arguments outside `--ros-args ... --`
};

/// @throws proprio::Error naming the argument that is not understood
RosArgs parseRosArgs(const std::vector<std::string>& argv);

/// The node's parameters: its parameter files' entries for it (`/**`, `<name>`, `/<name>`,
/// `/<ns>/<name>`, `/**/<name>`; later files and more specific keys win), then `-p` values.
class ParamStore : public ros_common::Params {
 public:
  /// @throws proprio::Error naming the file, line and column of what cannot be read
  ParamStore(const RosArgs& args, const std::string& node, const std::string& ns);
  bool get(const std::string& name, std::string& v) const override;
  bool get(const std::string& name, double& v) const override;
  bool get(const std::string& name, int& v) const override;
  bool get(const std::string& name, std::vector<double>& v) const override;
  bool get(const std::string& name, std::vector<std::string>& v) const override;
  std::string display(const std::string& name) const override;
  /// The names set, sorted.
  std::vector<std::string> names() const;

 private:
  struct Value {
    YAML::Node node;
    std::string where;  ///< "file.yaml:3:7" or "-p"
  };
  void add(const YAML::Node& params, const std::string& prefix, const std::string& file);
  const Value* find(const std::string& name) const;
  [[noreturn]] void wrongType(const std::string& name, const Value& v, const char* want) const;
  std::map<std::string, Value> values_;
};

}  // namespace proprio::ros2
