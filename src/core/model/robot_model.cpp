#include "proprio/core/robot_model.h"

#include <mujoco/mujoco.h>

#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/model/mujoco_xml.h"
#include "core/model/urdf.h"
#include "proprio/core/error.h"

namespace proprio {
namespace fs = std::filesystem;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// URDF limits that MuJoCo's importer drops: <limit effort velocity> per joint name.
void applyUrdfLimits(const std::map<std::string, detail::UrdfLimits>& limits,
                     const std::vector<std::string>& names, JointVector& dq_limit,
                     JointVector& tau_limit) {
  for (size_t j = 0; j < names.size(); ++j) {
    const auto it = limits.find(names[j]);
    if (it == limits.end()) continue;
    if (it->second.velocity) dq_limit[static_cast<int>(j)] = *it->second.velocity;
    if (it->second.effort) tau_limit[static_cast<int>(j)] = *it->second.effort;
  }
}

}  // namespace

std::string RobotModel::modelsDirectory() {
  if (const char* env = std::getenv("PROPRIO_MODELS_DIR"); env && *env) return env;
  // The source tree's while it is there (a build), else the install prefix's (the library and
  // the CLI copied there by cmake --install, the source tree gone).
  if (fs::is_directory(PROPRIO_SOURCE_MODELS_DIR)) return PROPRIO_SOURCE_MODELS_DIR;
  return PROPRIO_INSTALL_MODELS_DIR;
}

std::vector<std::string> RobotModel::builtinNames() { return {"iiwa14", "panda"}; }

namespace {

// A built-in model's name (models/NAME/robot.json), not a file's path.
bool isBuiltinName(const std::string& name_or_path) {
  return name_or_path.find('/') == std::string::npos && name_or_path.find('.') == std::string::npos;
}

// What a built-in model's compiled form depends on: its directory and its files' times.
std::string builtinKey(const fs::path& dir) {
  std::string key = dir.string();
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file(ec)) continue;
    const auto t = fs::last_write_time(entry.path(), ec).time_since_epoch().count();
    key += "\n" + entry.path().filename().string() + "@" + std::to_string(t);
  }
  return key;
}

}  // namespace

namespace detail {
std::mutex& mujocoXmlMutex() {
  static std::mutex mutex;
  return mutex;
}

mjModel* loadXml(const char* file, const mjVFS* vfs, char* error, int error_size) {
  std::lock_guard<std::mutex> lock(mujocoXmlMutex());
  return mj_loadXML(file, vfs, error, error_size);
}

mjModel* loadModelFileLocked(const fs::path& file, const std::string& text, char* error,
                             int error_size) {
  if (text.empty()) return mj_loadXML(file.c_str(), nullptr, error, error_size);
  auto vfs = std::make_unique<mjVFS>();  // a virtual file of the same name holds the text
  mj_defaultVFS(vfs.get());
  const std::string name = file.filename().string();
  if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(text.size())) != 0) {
    std::snprintf(error, static_cast<size_t>(error_size), "cannot hold the prepared model");
    return nullptr;
  }
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), name.c_str())], text.data(), text.size());
  mjModel* m = mj_loadXML(name.c_str(), vfs.get(), error, error_size);
  mj_deleteVFS(vfs.get());
  return m;
}
}  // namespace detail

// mj_loadXML takes milliseconds (17 under AddressSanitizer); the built-in models are loaded
// again and again (each command, each Python call, each bag import), so they are compiled once.
RobotModel RobotModel::load(const std::string& name_or_path) {
  if (!isBuiltinName(name_or_path)) return compile(name_or_path);
  const fs::path dir = fs::path(modelsDirectory()) / name_or_path;
  if (!fs::exists(dir / "robot.json")) return compile(name_or_path);  // its error
  const std::string key = builtinKey(dir);
  static std::mutex mutex;
  static std::map<std::string, RobotModel> compiled;  // by key; kept for the process
  std::lock_guard<std::mutex> lock(mutex);
  const auto it = compiled.find(key);
  if (it != compiled.end()) return it->second;
  RobotModel rm = compile(name_or_path);
  compiled.emplace(key, rm);
  return rm;
}

RobotModel RobotModel::compile(const std::string& name_or_path) {
  RobotModel rm;
  fs::path file;
  nlohmann::json defaults_json;
  const fs::path builtin_dir = fs::path(modelsDirectory()) / name_or_path;
  if (isBuiltinName(name_or_path)) {
    const fs::path json_path = builtin_dir / "robot.json";
    if (!fs::exists(json_path)) {
      std::string names;
      for (const auto& n : builtinNames()) names += (names.empty() ? "" : ", ") + n;
      throw Error(
          "unknown robot '" + name_or_path + "': not a built-in model (" + names +
          ") and not a path to a .xml or .urdf file (models directory: " + modelsDirectory() + ")");
    }
    try {
      defaults_json = nlohmann::json::parse(readFile(json_path));
      file = builtin_dir / defaults_json.at("mjcf").get<std::string>();
    } catch (const nlohmann::json::exception& e) {
      throw Error(json_path.string() + ": " + e.what());
    }
    rm.name_ = name_or_path;
  } else {
    file = name_or_path;
    rm.name_ = file.stem().string();
  }
  if (!fs::exists(file)) throw Error("robot model file '" + file.string() + "' not found");
  if (!fs::is_regular_file(file)) throw Error("robot model '" + file.string() + "' is not a file");
  rm.path_ = file.string();

  // A URDF: its limits read, and its geometry made what MuJoCo and proprio use (model/urdf.h).
  detail::PreparedUrdf urdf;
  if (file.extension() == ".urdf") urdf = detail::prepareUrdf(file);
  rm.notes_ = urdf.notes;
  std::array<char, 1024> err{};
  mjModel* m = nullptr;
  {
    std::lock_guard<std::mutex> lock(detail::mujocoXmlMutex());
    m = detail::loadModelFileLocked(file, urdf.xml, err.data(), static_cast<int>(err.size()));
  }
  if (!m) throw Error("robot model '" + file.string() + "' could not be loaded: " + err.data());
  rm.mj_ = std::shared_ptr<const mjModel>(
      m, [](const mjModel* p) { mj_deleteModel(const_cast<mjModel*>(p)); });

  // A serial chain of hinge joints, one per body, each body the child of the previous one.
  const int n = m->njnt;
  if (n < 1) throw Error("robot model '" + file.string() + "' has no joints");
  if (n > kMaxDof)
    throw Error("robot model '" + file.string() + "' has " + std::to_string(n) +
                " joints; at most " + std::to_string(kMaxDof) + " are supported");
  if (m->nv != n) throw Error("robot model '" + file.string() + "': nv != njnt (not a serial arm)");
  rm.dof_ = n;
  for (int j = 0; j < n; ++j) {
    if (m->jnt_type[j] != mjJNT_HINGE)
      throw Error("robot model '" + file.string() + "': joint " + std::to_string(j + 1) +
                  " is not a revolute (hinge) joint");
    const int body = m->jnt_bodyid[j];
    if (m->body_jntnum[body] != 1)
      throw Error("robot model '" + file.string() + "': body of joint " + std::to_string(j + 1) +
                  " has more than one joint");
    if (j > 0 && m->body_parentid[body] != rm.link_body_.back())
      throw Error("robot model '" + file.string() + "': joint " + std::to_string(j + 1) +
                  " is not the child of joint " + std::to_string(j) + " (not a serial chain)");
    rm.link_body_.push_back(body);
    const char* jn = mj_id2name(m, mjOBJ_JOINT, j);
    rm.joint_names_.emplace_back(jn ? jn : "joint" + std::to_string(j + 1));
  }
  rm.base_body_ = m->body_parentid[rm.link_body_.front()];

  // Flange: a site named "flange" on the last link, else the last link's origin.
  const int site = mj_name2id(m, mjOBJ_SITE, "flange");
  if (site >= 0 && m->site_bodyid[site] == rm.link_body_.back())
    rm.p_flange_ = Eigen::Vector3d(m->site_pos[3 * site], m->site_pos[3 * site + 1],
                                   m->site_pos[3 * site + 2]);

  // Limits.
  rm.q_lower_.setConstant(n, -kInf);
  rm.q_upper_.setConstant(n, kInf);
  rm.dq_limit_.setConstant(n, kInf);
  rm.tau_limit_.setConstant(n, kInf);
  for (int j = 0; j < n; ++j) {
    if (m->jnt_limited[j]) {
      rm.q_lower_[j] = m->jnt_range[2 * j];
      rm.q_upper_[j] = m->jnt_range[2 * j + 1];
    }
  }
  for (int a = 0; a < m->nu; ++a) {
    if (m->actuator_trntype[a] != mjTRN_JOINT) continue;
    const int j = m->actuator_trnid[2 * a];
    if (j < 0 || j >= n) continue;
    if (m->actuator_forcelimited[a])
      rm.tau_limit_[j] = std::max(std::abs(m->actuator_forcerange[2 * a]),
                                  std::abs(m->actuator_forcerange[2 * a + 1]));
  }
  const int vel = mj_name2id(m, mjOBJ_NUMERIC, "proprio_velocity_limit");
  if (vel >= 0 && m->numeric_size[vel] == n) {
    for (int j = 0; j < n; ++j) rm.dq_limit_[j] = m->numeric_data[m->numeric_adr[vel] + j];
  }
  applyUrdfLimits(urdf.limits, rm.joint_names_, rm.dq_limit_, rm.tau_limit_);

  // Detector defaults: the built-in robot's robot.json, else a generic 2 N·m everywhere.
  rm.defaults_.thresholds.setConstant(n, 2.0);
  if (!defaults_json.is_null()) {
    const auto& th = defaults_json.at("thresholds");
    if (static_cast<int>(th.size()) != n)
      throw Error(builtin_dir.string() + "/robot.json: thresholds has " +
                  std::to_string(th.size()) + " values, the model has " + std::to_string(n) +
                  " joints");
    for (int j = 0; j < n; ++j)
      rm.defaults_.thresholds[j] = th[static_cast<size_t>(j)].get<double>();
    rm.defaults_.robot_estimate_sign = defaults_json.value("robot_estimate_sign", 1.0);
    rm.defaults_.adaptive_thresholds = defaults_json.value("adaptive_thresholds", false);
  }
  return rm;
}

}  // namespace proprio
