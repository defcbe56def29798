#include "ros_names.h"

#include <cctype>

#include "proprio/core/error.h"

namespace proprio::ros2 {
namespace {

// rmw/validate_full_topic_name.h: RMW_TOPIC_MAX_NAME_LENGTH (255, less 8 for the prefixes).
constexpr size_t kTopicMaxLength = 255 - 8;
// rmw/validate_node_name.h: RMW_NODE_NAME_MAX_NAME_LENGTH.
constexpr size_t kNodeMaxLength = 255;
// rmw/validate_namespace.h: RMW_NAMESPACE_MAX_LENGTH (a topic's less the 2 of "/x").
constexpr size_t kNamespaceMaxLength = kTopicMaxLength - 2;

bool alnum(char c) { return std::isalnum(static_cast<unsigned char>(c)) != 0; }
bool digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }
std::string at(size_t i) { return " (at character " + std::to_string(i) + ")"; }

// The rules a full topic name and a namespace share; `max` differs.
std::string absoluteNameProblem(const std::string& n, size_t max, bool root_ok) {
  if (n.empty()) return "must not be empty";
  if (n[0] != '/') return "must be absolute, starting with '/'" + at(0);
  if (n.back() == '/' && !(root_ok && n.size() == 1))
    return "must not end with '/'" + at(n.size() - 1);
  for (size_t i = 0; i < n.size(); ++i)
    if (!alnum(n[i]) && n[i] != '_' && n[i] != '/')
      return std::string("must hold only letters, digits, '_' and '/', not '") + n[i] + "'" + at(i);
  for (size_t i = 0; i + 1 < n.size(); ++i) {
    if (n[i] != '/') continue;
    if (n[i + 1] == '/') return "must not hold '//'" + at(i + 1);
    if (digit(n[i + 1])) return "must not have a token starting with a digit" + at(i + 1);
  }
  if (n.size() > max) return "must not be longer than " + std::to_string(max) + " characters";
  return "";
}

}  // namespace

std::string topicNameProblem(const std::string& name) {
  return absoluteNameProblem(name, kTopicMaxLength, false);
}

std::string namespaceProblem(const std::string& ns) {
  return absoluteNameProblem(ns, kNamespaceMaxLength, true);
}

std::string nodeNameProblem(const std::string& n) {
  if (n.empty()) return "must not be empty";
  for (size_t i = 0; i < n.size(); ++i)
    if (!alnum(n[i]) && n[i] != '_')
      return std::string("must hold only letters, digits and '_', not '") + n[i] + "'" + at(i);
  if (digit(n[0])) return "must not start with a digit";
  if (n.size() > kNodeMaxLength)
    return "must not be longer than " + std::to_string(kNodeMaxLength) + " characters";
  return "";
}

NameResolver::NameResolver(std::string node, std::string ns, std::vector<Remap> remaps)
    : node_(std::move(node)), ns_(std::move(ns)), remaps_(std::move(remaps)) {
  if (const std::string p = nodeNameProblem(node_); !p.empty())
    throw Error("node name '" + node_ + "' " + p);
  if (!ns_.empty() && ns_[0] != '/') ns_ = "/" + ns_;  // rcl: a relative namespace is made absolute
  if (const std::string p = namespaceProblem(ns_); !p.empty())
    throw Error("namespace '" + ns_ + "' " + p);
}

std::string NameResolver::expand(const std::string& name) const {
  const std::string base = ns_ == "/" ? "" : ns_;
  if (name == "~") return base + "/" + node_;
  if (name.rfind("~/", 0) == 0) return base + "/" + node_ + name.substr(1);
  if (!name.empty() && name[0] == '/') return name;
  return base + "/" + name;
}

std::string NameResolver::resolve(const std::string& name) const {
  if (name.empty()) throw Error("topic name must not be empty");
  if (name.find('{') != std::string::npos)
    throw Error("topic name '" + name + "': substitutions ({node}, {ns}) are not supported");
  std::string full = expand(name);
  if (const std::string p = topicNameProblem(full); !p.empty())
    throw Error("topic name '" + name + "' (" + full + ") " + p);
  for (const Remap& r : remaps_) {
    if (!r.node.empty() && r.node != node_) continue;
    if (expand(r.from) != full) continue;
    const std::string to = expand(r.to);
    if (const std::string p = topicNameProblem(to); !p.empty())
      throw Error("remapping " + r.from + ":=" + r.to + ": '" + to + "' " + p);
    return to;
  }
  return full;
}

}  // namespace proprio::ros2
