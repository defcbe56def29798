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

class Dynamics {
 public:
  explicit Dynamics(const RobotModel& model);
  ~Dynamics();
  Dynamics(const Dynamics&) = delete;
  Dynamics& operator=(const Dynamics&) = delete;

  const RobotModel& model() const { return model_; }
  int dof() const { return dof_; }

  /// Sets the state and computes kinematics, M(q) and C(q,q̇)q̇ + g(q). Everything below that
  /// reads a state uses the one given here.
  void update(const JointVector& q, const JointVector& dq);
  /// Sets q only and computes kinematics (no dynamics): enough for poses and Jacobians.
  void updateKinematics(const JointVector& q);

  /// M(q), kg·m² (after update()).
  const JointMatrix& massMatrix() const { return mass_; }
  /// C(q,q̇)q̇ + g(q), N·m (after update()).
  const JointVector& bias() const { return bias_; }
  /// g(q), N·m: gravity torque at the current q (any velocity), computed on demand.
  void gravity(JointVector& g_out);
  /// Ṁ(q,q̇)q̇, N·m (after update()), by a forward difference of M along q̇ with
  /// h·‖q̇‖∞ = 1e-7 rad (relative error ~1e-7). With Ṁ = C + Cᵀ it gives Cᵀq̇ = Ṁq̇ − Cq̇, which
  /// the momentum observer needs.
  void massMatrixDerivativeTimesVelocity(JointVector& out);

  /// World pose of link k (1..n) body frame (after update() or updateKinematics()).
  Eigen::Vector3d linkPosition(int k) const;
  Eigen::Matrix3d linkRotation(int k) const;
  /// World position of joint k's origin (its anchor; the skeleton's vertex k).
  Eigen::Vector3d jointOrigin(int k) const;
  /// World position of the base origin and of the flange point.
  Eigen::Vector3d baseOrigin() const;
  Eigen::Vector3d flange() const;

  /// Translational Jacobian (3 × n, base = world frame) of the point p_L fixed to link k,
  /// given in link k's frame.
  void pointJacobian(int k, const Eigen::Vector3d& p_L, PointJacobian& J_out);
  /// Translational and rotational Jacobians (3 × n each) of link k's body origin: the Jacobian
  /// of any point p of the link is Jv − [p − x_k]× Jw.
  void linkJacobians(int k, PointJacobian& Jv_out, PointJacobian& Jw_out);
  /// Same, for a point given in world coordinates and fixed to link k at this instant.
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
