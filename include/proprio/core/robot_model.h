// A robot model: kinematic tree, inertias, limits, collision geometry, skeleton and the
// detector defaults of a serial arm. Loaded once (MJCF or URDF, through MuJoCo), then shared
// read-only by every workspace (Dynamics, estimators, simulators) built from it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "proprio/core/types.h"

struct mjModel_;

namespace proprio {

/// Per-robot defaults that do not belong to the physics: they come from `robot.json` beside a
/// built-in model, or are generic for a user's URDF/MJCF.
struct RobotDefaults {
  /// Detection thresholds on |τ_ext,i|, N·m.
  JointVector thresholds;
  /// Whether detection uses thresholds from the estimate's measured noise by default
  /// (DetectorOptions::adaptive; robot.json `adaptive_thresholds`).
  bool adaptive_thresholds = false;
  /// Sign that turns the robot controller's own external-torque estimate (`tau_ext_robot`)
  /// into proprio's convention τ_ext = Jᵀ F (F the force on the robot): +1 or −1.
  double robot_estimate_sign = 1.0;
};

class RobotModel {
 public:
  /// Loads a built-in model by name ("iiwa14", "panda") or a path to an MJCF (.xml) or URDF
  /// (.urdf) file.
  /// @param name_or_path a built-in name (builtinNames()) or a model file's path
  /// @return the model, a cheap shared handle (copies share the MuJoCo model). A built-in
  ///   model is compiled once per process, and again only when its files change (thread-safe):
  ///   loading it again returns a copy.
  /// @throws proprio::Error naming the file and what is wrong with it
  static RobotModel load(const std::string& name_or_path);

  /// @return the names of the built-in models
  static std::vector<std::string> builtinNames();
  /// Directory that holds the built-in models: PROPRIO_MODELS_DIR if set, else the source
  /// tree's models/ if it exists, else the install prefix's share/proprio/models.
  /// @return that directory's path
  static std::string modelsDirectory();

  /// @return the built-in name, or the file's stem for a user's model
  const std::string& name() const { return name_; }
  /// @return the file the model was loaded from
  const std::string& path() const { return path_; }
  /// @return the number of joints n (every joint is a revolute joint of the serial chain)
  int dof() const { return dof_; }
  /// @return the joint names, from base to flange
  const std::vector<std::string>& jointNames() const { return joint_names_; }

  /// @return the joints' lower position limits, rad
  const JointVector& positionLower() const { return q_lower_; }
  /// @return the joints' upper position limits, rad
  const JointVector& positionUpper() const { return q_upper_; }
  /// @return the joint velocity limits, rad/s (infinity where the model file gives none)
  const JointVector& velocityLimit() const { return dq_limit_; }
  /// @return the joint torque limits, N·m (infinity where the model file gives none)
  const JointVector& torqueLimit() const { return tau_limit_; }
  /// @return the detector defaults (robot.json, or generic ones)
  const RobotDefaults& defaults() const { return defaults_; }
  /// What proprio put in place of the model file's own, one sentence each: for a URDF, a capsule
  /// fitted to each collision mesh (STL) or box, and along the link's segment where a mesh is
  /// not found or not STL or a moving link has no collision geometry (docs/guide/models.md).
  /// @return the notes; empty for the built-in models and for files proprio uses as they are
  const std::vector<std::string>& notes() const { return notes_; }

  /// @param k the link, 1..n (the body moved by joint k)
  /// @return its MuJoCo body id (body 0 is the world)
  int linkBody(int k) const { return link_body_[static_cast<size_t>(k - 1)]; }
  /// @return the MuJoCo body id of the base (the fixed body the chain hangs from; 0 = world)
  int baseBody() const { return base_body_; }
  /// @return the tool flange point in link n's frame, m
  const Eigen::Vector3d& flangeInLastLink() const { return p_flange_; }

  /// @return the underlying MuJoCo model (read-only; for the library's own workspaces)
  const mjModel_* mj() const { return mj_.get(); }

 private:
  RobotModel() = default;
  static RobotModel compile(const std::string& name_or_path);
  std::shared_ptr<const mjModel_> mj_;
  std::string name_, path_;
  int dof_ = 0;
  std::vector<std::string> joint_names_;
  std::vector<int> link_body_;
  int base_body_ = 0;
  Eigen::Vector3d p_flange_ = Eigen::Vector3d::Zero();
  JointVector q_lower_, q_upper_, dq_limit_, tau_limit_;
  RobotDefaults defaults_;
  std::vector<std::string> notes_;
};

}  // namespace proprio
