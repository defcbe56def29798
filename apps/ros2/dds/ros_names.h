// ROS 2's names, as rcl and rmw define them: the validity rules of full topic names, node
// names and namespaces (ros2/rmw: rmw/validate_full_topic_name.h, validate_node_name.h,
// validate_namespace.h), the expansion of relative and private names (ros2/rcl:
// rcl/expand_topic_name.h) and remapping rules (rcl/remap.h), and the DDS topic a ROS topic is
// carried on (ros2/rmw_cyclonedds: namespace_prefix.hpp, "rt" + the full name).
#pragma once

#include <string>
#include <vector>

namespace proprio::ros2 {

/// @return why `name` is not a valid fully qualified ROS 2 topic name, or "" if it is one
std::string topicNameProblem(const std::string& name);
/// @return why `name` is not a valid ROS 2 node name, or ""
std::string nodeNameProblem(const std::string& name);
/// @return why `ns` is not a valid ROS 2 namespace (absolute, "/" allowed), or ""
std::string namespaceProblem(const std::string& ns);

/// One remapping rule `[node:]from:=to` of the command line (`-r`, `--remap`).
struct Remap {
  std::string node;  ///< empty: every node
  std::string from, to;
};

/// A node's name, namespace and remapping rules: turns the names it uses into full names.
class NameResolver {
 public:
  /// @throws proprio::Error if the node name or namespace is not valid
  NameResolver(std::string node, std::string ns, std::vector<Remap> remaps = {});
  /// `name` expanded (`~` and `~/x`: the node's private names, `/<ns>/<node>/x`; `x`: in the
  /// namespace; `/x`: as it is), then remapped by the first rule whose expanded `from` equals
  /// it, then checked.
  /// @throws proprio::Error naming `name` if it or its result is not a valid topic name
  std::string resolve(const std::string& name) const;
  const std::string& node() const { return node_; }
  const std::string& ns() const { return ns_; }

 private:
  std::string expand(const std::string& name) const;
  std::string node_, ns_;
  std::vector<Remap> remaps_;
};

/// The DDS topic of a ROS 2 topic: "rt" + its full name.
inline std::string ddsTopicName(const std::string& full_name) { return "rt" + full_name; }

}  // namespace proprio::ros2
