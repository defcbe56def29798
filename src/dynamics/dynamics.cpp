#include "proprio/dynamics.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>

namespace proprio {

namespace {
// Step of the finite difference of M along q̇: h·‖q̇‖∞ = kFdAngle rad. The truncation error
// grows with h and the rounding error as h shrinks: at 1e-7 both are about 1e-6 of Ṁq̇ (measured
// in tests/dynamics), some 1e-6 N·m, far below any torque sensor's noise.
constexpr double kFdAngle = 1e-7;

void setPositions(const mjModel* m, mjData* d, const JointVector& q) {
  for (int j = 0; j < q.size(); ++j) d->qpos[m->jnt_qposadr[j]] = q[j];
}
}  // namespace

Dynamics::Dynamics(const RobotModel& model) : model_(model), dof_(model.dof()) {
  const mjModel* m = model.mj();
  d_ = mj_makeData(m);
  aux_ = mj_makeData(m);
  dense_ = new double[static_cast<size_t>(m->nv * m->nv)];
  jac_ = new double[static_cast<size_t>(3 * m->nv)];
  jacr_ = new double[static_cast<size_t>(3 * m->nv)];
  mass_.setZero(dof_, dof_);
  m_plus_.setZero(dof_, dof_);
  bias_.setZero(dof_);
  q_.setZero(dof_);
  dq_.setZero(dof_);
  updateKinematics(q_);
}

Dynamics::~Dynamics() {
  mj_deleteData(d_);
  mj_deleteData(aux_);
  delete[] dense_;
  delete[] jac_;
  delete[] jacr_;
}

void Dynamics::computeMass(mjData_* d, JointMatrix& out) {
  const mjModel* m = model_.mj();
  mj_crb(m, d);
  mj_fullM(m, dense_, d->qM);
  for (int r = 0; r < dof_; ++r)
    for (int c = 0; c < dof_; ++c) out(r, c) = dense_[r * dof_ + c];
}

void Dynamics::update(const JointVector& q, const JointVector& dq) {
  const mjModel* m = model_.mj();
  q_ = q;
  dq_ = dq;
  setPositions(m, d_, q);
  for (int j = 0; j < dof_; ++j) d_->qvel[j] = dq[j];
  mj_kinematics(m, d_);
  mj_comPos(m, d_);
  computeMass(d_, mass_);
  mj_comVel(m, d_);
  mj_rne(m, d_, 0, dense_);
  for (int j = 0; j < dof_; ++j) bias_[j] = dense_[j];
}

void Dynamics::updateKinematics(const JointVector& q) {
  const mjModel* m = model_.mj();
  q_ = q;
  setPositions(m, d_, q);
  mj_kinematics(m, d_);
  mj_comPos(m, d_);
}

void Dynamics::gravity(JointVector& g_out) {
  const mjModel* m = model_.mj();
  setPositions(m, aux_, q_);
  for (int j = 0; j < dof_; ++j) aux_->qvel[j] = 0.0;
  mj_kinematics(m, aux_);
  mj_comPos(m, aux_);
  mj_comVel(m, aux_);
  mj_rne(m, aux_, 0, dense_);
  g_out.resize(dof_);
  for (int j = 0; j < dof_; ++j) g_out[j] = dense_[j];
}

void Dynamics::massMatrixDerivativeTimesVelocity(JointVector& out) {
  const mjModel* m = model_.mj();
  out.setZero(dof_);
  const double vmax = dq_.cwiseAbs().maxCoeff();
  if (!(vmax > 0.0)) return;
  // Forward difference from the M(q) that update() computed: one more CRB pass, not two.
  const double h = kFdAngle / vmax;
  for (int j = 0; j < dof_; ++j) aux_->qpos[m->jnt_qposadr[j]] = q_[j] + h * dq_[j];
  mj_kinematics(m, aux_);
  mj_comPos(m, aux_);
  computeMass(aux_, m_plus_);
  out.noalias() = ((m_plus_ - mass_) / h) * dq_;
}

Eigen::Vector3d Dynamics::linkPosition(int k) const {
  const int b = model_.linkBody(k);
  return Eigen::Map<const Eigen::Vector3d>(d_->xpos + 3 * b);
}

Eigen::Matrix3d Dynamics::linkRotation(int k) const {
  const int b = model_.linkBody(k);
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(d_->xmat + 9 * b);
}

Eigen::Vector3d Dynamics::jointOrigin(int k) const {
  return Eigen::Map<const Eigen::Vector3d>(d_->xanchor + 3 * (k - 1));
}

Eigen::Vector3d Dynamics::baseOrigin() const {
  const int b = model_.baseBody();
  return Eigen::Map<const Eigen::Vector3d>(d_->xpos + 3 * b);
}

Eigen::Vector3d Dynamics::flange() const {
  return linkPosition(dof_) + linkRotation(dof_) * model_.flangeInLastLink();
}

void Dynamics::pointJacobianWorld(int k, const Eigen::Vector3d& p_W, PointJacobian& J_out) {
  const mjModel* m = model_.mj();
  mj_jac(m, d_, jac_, nullptr, p_W.data(), model_.linkBody(k));
  J_out.resize(3, dof_);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < dof_; ++c) J_out(r, c) = jac_[r * m->nv + c];
}

void Dynamics::linkJacobians(int k, PointJacobian& Jv_out, PointJacobian& Jw_out) {
  const mjModel* m = model_.mj();
  mj_jacBody(m, d_, jac_, jacr_, model_.linkBody(k));
  Jv_out.resize(3, dof_);
  Jw_out.resize(3, dof_);
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < dof_; ++c) {
      Jv_out(r, c) = jac_[r * m->nv + c];
      Jw_out(r, c) = jacr_[r * m->nv + c];
    }
}

void Dynamics::pointJacobian(int k, const Eigen::Vector3d& p_L, PointJacobian& J_out) {
  pointJacobianWorld(k, linkPosition(k) + linkRotation(k) * p_L, J_out);
}

}  // namespace proprio
