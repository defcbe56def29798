// Rigid-body dynamics of a RobotModel, computed by MuJoCo: M(q), C(q,q̇)q̇ + g(q), g(q),
// Ṁ(q,q̇)q̇, link poses and Jacobians of points fixed to links. A Dynamics is a workspace:
// construct it once per thread (it allocates its MuJoCo data then), then every call is
// allocation-free and exception-free.
#pragma once

#include <Eigen/Geometry>

#include "proprio/robot_model.h"
#include "proprio/types.h"

struct mjData_;

namespace proprio {

/// A MuJoCo workspace for one RobotModel: state in, dynamics and kinematics out.
class Dynamics {
 public:
  /// Allocates the MuJoCo data (the only allocation).
  /// @param model the robot (held as a shared handle: a temporary is safe)
  explicit Dynamics(const RobotModel& model);
  ~Dynamics();
  Dynamics(const Dynamics&) = delete;
  Dynamics& operator=(const Dynamics&) = delete;

  /// @return the robot of this workspace
  const RobotModel& model() const { return model_; }
  /// @return its number of joints n
  int dof() const { return dof_; }

  /// Sets the state and computes kinematics, M(q) and C(q,q̇)q̇ + g(q). Everything below that
  /// reads a state uses the one given here.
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
  /// Gravity torque at the current q (any velocity), computed on demand.
  /// @param[out] g_out g(q), N·m (n)
  void gravity(JointVector& g_out);
  /// Ṁ(q,q̇)q̇ (after update()), by a forward difference of M along q̇ with h·‖q̇‖∞ = 1e-7 rad
  /// (relative error ~1e-7). With Ṁ = C + Cᵀ it gives Cᵀq̇ = Ṁq̇ − Cq̇, which the momentum
  /// observer needs.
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
  void computeMass(mjData_* d, JointMatrix& out);
  RobotModel model_;  // a shared handle: the caller's model may be a temporary
  mjData_* d_ = nullptr;
  mjData_* aux_ = nullptr;  // scratch for finite differences and gravity
  int dof_ = 0;
  JointMatrix mass_, m_plus_;
  JointVector bias_, q_, dq_;
  double* dense_ = nullptr;  // nv*nv scratch owned by this object
  double* jac_ = nullptr;    // 3*nv scratch
  double* jacr_ = nullptr;   // 3*nv scratch
};

}  // namespace proprio
