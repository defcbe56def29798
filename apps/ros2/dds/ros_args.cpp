#include "ros_args.h"

#include <algorithm>

#include "proprio/core/error.h"

namespace proprio::ros2 {
namespace {

// `name:=value` split at the first ":=".
bool splitRule(const std::string& s, std::string& lhs, std::string& rhs) {
  const size_t k = s.find(":=");
  if (k == std::string::npos || k == 0) return false;
  lhs = s.substr(0, k);
  rhs = s.substr(k + 2);
  return true;
}

std::string mark(const std::string& file, const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

}  // namespace

RosArgs parseRosArgs(const std::vector<std::string>& argv) {
  RosArgs a;
  bool ros = false;
  for (size_t i = 0; i < argv.size(); ++i) {
    const std::string& s = argv[i];
    if (s == "--ros-args") {
      ros = true;
      continue;
    }
    if (!ros) {
      a.other.push_back(s);
      continue;
    }
    if (s == "--") {
      ros = false;
      continue;
    }
    auto next = [&]() -> const std::string& {
      if (i + 1 >= argv.size()) throw Error("--ros-args: " + s + " needs a value");
      return argv[++i];
    };
    std::string lhs, rhs;
    if (s == "-r" || s == "--remap") {
      const std::string& rule = next();
      if (!splitRule(rule, lhs, rhs))
        throw Error("--ros-args " + s + " '" + rule + "': not a rule from:=to");
      if (lhs == "__node" || lhs == "__name") {
        a.node_name = rhs;
      } else if (lhs == "__ns") {
        a.ns = rhs;
      } else {
        Remap r;
        const size_t colon = lhs.find(':');
        if (colon != std::string::npos) {
          r.node = lhs.substr(0, colon);
          lhs = lhs.substr(colon + 1);
        }
        r.from = lhs;
        r.to = rhs;
        a.remaps.push_back(r);
      }
    } else if (s == "-p" || s == "--param") {
      const std::string& rule = next();
      if (!splitRule(rule, lhs, rhs))
        throw Error("--ros-args " + s + " '" + rule + "': not name:=value");
      a.params.emplace_back(lhs, rhs);
    } else if (s == "--params-file") {
      a.params_files.push_back(next());
    } else if (s == "-e" || s == "--enclave") {
      a.enclave = next();
    } else if (s == "--log-level" || s == "--log-file-name") {
      next();  // logging goes to stderr; accepted so that launch files' arguments work
    } else if (s == "--disable-rosout-logs" || s == "--disable-stdout-logs" ||
               s == "--enable-rosout-logs" || s == "--enable-stdout-logs" ||
               s == "--disable-external-lib-logs" || s == "--enable-external-lib-logs") {
    } else {
      throw Error("--ros-args: '" + s + "' is not understood (-r, -p, --params-file, -e)");
    }
  }
  return a;
}

ParamStore::ParamStore(const RosArgs& args, const std::string& node, const std::string& ns) {
  const std::string base = ns == "/" || ns.empty() ? "" : ns;
  // Less specific keys first: the more specific ones overwrite them.
  const std::vector<std::string> keys = {"/**", "/**/" + node, node, "/" + node, base + "/" + node};
  for (const std::string& file : args.params_files) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(file);
    } catch (const YAML::BadFile&) {
      throw Error("cannot read the parameter file " + file);
    } catch (const YAML::Exception& e) {
      throw Error(file + ":" + std::to_string(e.mark.line + 1) + ":" +
                  std::to_string(e.mark.column + 1) + ": " + e.msg);
    }
    if (!root.IsMap()) throw Error(mark(file, root) + ": a parameter file is a map of node names");
    for (const std::string& key : keys) {
      const YAML::Node entry = root[key];
      if (!entry) continue;
      if (!entry.IsMap() || !entry["ros__parameters"])
        throw Error(mark(file, entry) + ": '" + key + "' has no ros__parameters map");
      const YAML::Node params = entry["ros__parameters"];
      if (!params.IsMap()) throw Error(mark(file, params) + ": ros__parameters is not a map");
      add(params, "", file);
    }
  }
  for (const auto& [name, text] : args.params) {
    YAML::Node v;
    try {
      v = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw Error("-p " + name + ":=" + text + ": " + e.msg);
    }
    values_[name] = {v, "-p " + name + ":=" + text};
  }
}

void ParamStore::add(const YAML::Node& params, const std::string& prefix, const std::string& file) {
  for (const auto& kv : params) {
    const std::string name = prefix + kv.first.as<std::string>();
    if (kv.second.IsMap())
      add(kv.second, name + ".", file);
    else
      values_[name] = {kv.second, mark(file, kv.second)};
  }
}

const ParamStore::Value* ParamStore::find(const std::string& name) const {
  const auto it = values_.find(name);
  return it == values_.end() || it->second.node.IsNull() ? nullptr : &it->second;
}

void ParamStore::wrongType(const std::string& name, const Value& v, const char* want) const {
  YAML::Emitter e;
  e << YAML::Flow << v.node;
  throw Error(v.where + ": parameter " + name + " must be " + want + ", not " + e.c_str());
}

std::string ParamStore::display(const std::string& name) const {
  const auto it = values_.find(name);
  return it == values_.end() ? name : name + " (" + it->second.where + ")";
}

std::vector<std::string> ParamStore::names() const {
  std::vector<std::string> out;
  for (const auto& kv : values_) out.push_back(kv.first);
  return out;
}

namespace {

bool isBool(const YAML::Node& n) {
  bool b;
  return n.IsScalar() && YAML::convert<bool>::decode(n, b) && n.Tag() != "!";
}

}  // namespace

bool ParamStore::get(const std::string& name, std::string& out) const {
  const Value* v = find(name);
  if (v == nullptr) return false;
  if (!v->node.IsScalar()) wrongType(name, *v, "a string");
  out = v->node.Scalar();
  return true;
}

bool ParamStore::get(const std::string& name, double& out) const {
  const Value* v = find(name);
  if (v == nullptr) return false;
  if (!v->node.IsScalar() || isBool(v->node) || !YAML::convert<double>::decode(v->node, out))
    wrongType(name, *v, "a number");
  return true;
}

bool ParamStore::get(const std::string& name, int& out) const {
  const Value* v = find(name);
  if (v == nullptr) return false;
  if (!v->node.IsScalar() || isBool(v->node) || !YAML::convert<int>::decode(v->node, out))
    wrongType(name, *v, "an integer");
  return true;
}

bool ParamStore::get(const std::string& name, std::vector<double>& out) const {
  const Value* v = find(name);
  if (v == nullptr) return false;
  if (!v->node.IsSequence()) wrongType(name, *v, "a list of numbers");
  out.clear();
  for (const auto& e : v->node) {
    double d;
    if (!e.IsScalar() || isBool(e) || !YAML::convert<double>::decode(e, d))
      wrongType(name, *v, "a list of numbers");
    out.push_back(d);
  }
  return true;
}

bool ParamStore::get(const std::string& name, std::vector<std::string>& out) const {
  const Value* v = find(name);
  if (v == nullptr) return false;
  if (!v->node.IsSequence()) wrongType(name, *v, "a list of strings");
  out.clear();
  for (const auto& e : v->node) {
    if (!e.IsScalar()) wrongType(name, *v, "a list of strings");
    out.push_back(e.Scalar());
  }
  return true;
}

}  // namespace proprio::ros2
