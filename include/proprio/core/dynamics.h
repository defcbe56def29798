// Rigid-body dynamics of a RobotModel by proprio's own recursive algorithms on fixed-capacity
// types: kinematics, M(q) by the composite-rigid-body algorithm, C(q,q̇)q̇ + g(q) by recursive
// Newton–Euler, and Cᵀ(q,q̇)q̇ (the momentum observer's term) by the same forward pass
// (docs/design/estimators.md, "Dynamics"). MuJoCo reads the model file; it is not called here.
// A Dynamics is a workspace: construct it once per thread, then every call is allocation-free
// and exception-free.
#pragma once

#include <Eigen/Geometry>
#include <array>

#include "proprio/core/robot_model.h"
#include "proprio/core/types.h"

namespace proprio {

/// A dynamics workspace for one RobotModel: state in, dynamics and kinematics out.
class Dynamics {
 public:
  /// Reads the chain's constants from the model (no allocation).
  /// @param model the robot (held as a shared handle: a temporary is safe)
  explicit Dynamics(const RobotModel& model);
  Dynamics(const Dynamics&) = delete;
  Dynamics& operator=(const Dynamics&) = delete;

  /// @return the robot of this workspace
  const RobotModel& model() const { return model_; }
  /// @return its number of joints n
  int dof() const { return dof_; }

  /// Sets the state and computes kinematics, M(q), C(q,q̇)q̇ + g(q), g(q) and Cᵀ(q,q̇)q̇.
  /// Everything below that reads a state uses the one given here.
  /// @param q joint positions, rad (n)
  /// @param dq joint velocities, rad/s (n)
  void update(const JointVector& q, const JointVector& dq);
  /// Sets q only and computes kinematics (no dynamics): enough for poses and Jacobians.
  /// @param q joint positions, rad (n)
  void updateKinematics(const JointVector& q);

  /// @return M(q), kg·m² (after update())
  const JointMatrix& massMatrix() const { return mass_; }
  /// @return C(q,q̇)q̇ + g(q), N·m (after update())
  const JointVector& bias() const { return bias_; }
  /// @return Cᵀ(q,q̇)q̇ = Ṁq̇ − Cq̇, N·m (after update()): the momentum observer's term, exact
  ///   (recursive, not a difference of M)
  const JointVector& coriolisTransposeVelocity() const { return ctdq_; }
  /// Gravity torque at the current q (any velocity): after update() the one it computed, after
  /// updateKinematics() computed from the poses.
  /// @param[out] g_out g(q), N·m (n)
  void gravity(JointVector& g_out);
  /// Ṁ(q,q̇)q̇ = Cq̇ + Cᵀq̇ (after update()), exact.
  /// @param[out] out Ṁ(q,q̇)q̇, N·m (n)
  void massMatrixDerivativeTimesVelocity(JointVector& out);

  /// World position of link k's body frame (after update() or updateKinematics()).
  /// @param k the link, 1..n
  /// @return the position, m
  Eigen::Vector3d linkPosition(int k) const;
  /// World orientation of link k's body frame.
  /// @param k the link, 1..n
  /// @return the rotation from link k's frame to the world's
  Eigen::Matrix3d linkRotation(int k) const;
  /// World position of joint k's origin (its anchor; the skeleton's vertex k).
  /// @param k the joint, 1..n
  /// @return the position, m
  Eigen::Vector3d jointOrigin(int k) const;
  /// @return the world position of the base origin, m
  Eigen::Vector3d baseOrigin() const;
  /// @return the world position of the flange point, m
  Eigen::Vector3d flange() const;

  /// Translational Jacobian (base = world frame) of a point fixed to a link.
  /// @param k the link, 1..n
  /// @param p_L the point in link k's frame, m
  /// @param[out] J_out its 3 × n Jacobian
  void pointJacobian(int k, const Eigen::Vector3d& p_L, PointJacobian& J_out);
  /// Translational and rotational Jacobians of link k's body origin: the Jacobian of any point p
  /// of the link is Jv − [p − x_k]× Jw.
  /// @param k the link, 1..n
  /// @param[out] Jv_out the 3 × n translational Jacobian
  /// @param[out] Jw_out the 3 × n rotational Jacobian
  void linkJacobians(int k, PointJacobian& Jv_out, PointJacobian& Jw_out);
  /// Translational Jacobian of a point given in world coordinates and fixed to link k at this
  /// instant.
  /// @param k the link, 1..n
  /// @param p_W the point in the world frame, m
  /// @param[out] J_out its 3 × n Jacobian
  void pointJacobianWorld(int k, const Eigen::Vector3d& p_W, PointJacobian& J_out);

 private:
  // One link's constants (its frame relative to its parent's, the joint, the inertia of every
  // body welded to it) and its state after an update, all world quantities in the world frame.
  struct Link {
    Eigen::Matrix3d R_body;   // parent frame → body frame at q = qpos0
    Eigen::Vector3d p_body;   // body origin in the parent frame, m
    Eigen::Vector3d anchor;   // joint anchor in the body frame, m
    Eigen::Vector3d axis;     // joint axis in the body frame (unit)
    double q0 = 0.0;          // the joint's reference position, rad
    double armature = 0.0;    // rotor inertia added to M's diagonal, kg·m²
    double mass = 0.0;        // kg
    Eigen::Vector3d com;      // centre of mass in the body frame, m
    Eigen::Matrix3d inertia;  // rotational inertia about the com, body frame, kg·m²
    // State.
    Eigen::Matrix3d R;               // body → world
    Eigen::Vector3d p;               // body origin, world
    Eigen::Vector3d a, r;            // joint axis and anchor, world
    Eigen::Vector3d s_lin;           // the joint's motion (a, r × a): its linear part, m/rad
    Eigen::Vector3d ds_ang, ds_lin;  // Ṡ per unit q̇ (parent velocity × S), after update()
    Eigen::Vector3d h;               // first moment m·c about the world origin, kg·m
    Eigen::Matrix3d I_O;             // rotational inertia about the world origin, kg·m²
  };
  void forwardKinematics(const JointVector& q);
  void computeGravity(JointVector& g_out) const;

  RobotModel model_;  // a shared handle: the caller's model may be a temporary
  int dof_ = 0;
  std::array<Link, kMaxDof> links_;
  Eigen::Matrix3d R_base_;
  Eigen::Vector3d p_base_;
  Eigen::Vector3d gravity_acc_;  // the model's gravity, m/s²
  JointMatrix mass_;
  JointVector bias_, gravity_, ctdq_, q_, dq_;
  bool dynamics_current_ = false;  // gravity_ belongs to the current q
};

}  // namespace proprio
