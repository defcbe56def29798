#include "proprio/core/dynamics.h"

#include <mujoco/mujoco.h>

#include <cmath>

namespace proprio {

// Spatial vectors are pairs (angular, linear) of world-frame 3-vectors taken at the world
// origin, as in Featherstone's "Rigid Body Dynamics Algorithms" (2008), ch. 2, with every
// body's inertia held as (mass m, first moment h = m·c, rotational inertia I_O about the
// origin): additive, so a composite body is a sum. I·(ω, v) = (I_O ω + h × v, m v − h × ω).
namespace {

Eigen::Matrix3d quatMatrix(const mjtNum* q) {
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

Eigen::Vector3d vec(const mjtNum* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

// Rotation by angle θ about the unit axis a (Rodrigues).
Eigen::Matrix3d axisRotation(const Eigen::Vector3d& a, double theta) {
  const double s = std::sin(theta), c = std::cos(theta), t = 1.0 - c;
  Eigen::Matrix3d R;
  R << t * a.x() * a.x() + c, t * a.x() * a.y() - s * a.z(), t * a.x() * a.z() + s * a.y(),
      t * a.x() * a.y() + s * a.z(), t * a.y() * a.y() + c, t * a.y() * a.z() - s * a.x(),
      t * a.x() * a.z() - s * a.y(), t * a.y() * a.z() + s * a.x(), t * a.z() * a.z() + c;
  return R;
}

Eigen::Matrix3d skewSquared(const Eigen::Vector3d& c) {
  // [c]×[c]× = c cᵀ − (cᵀc) 1
  return c * c.transpose() - c.squaredNorm() * Eigen::Matrix3d::Identity();
}

}  // namespace

Dynamics::Dynamics(const RobotModel& model) : model_(model), dof_(model.dof()) {
  const mjModel* m = model.mj();
  // Pose of each body in its parent's frame at q = qpos0.
  auto local_rotation = [&](int b) { return quatMatrix(m->body_quat + 4 * b); };
  auto local_position = [&](int b) { return vec(m->body_pos + 3 * b); };
  auto link_of = [&](int b) {
    for (int k = dof_; k >= 1; --k)
      if (model.linkBody(k) == b) return k;
    return 0;
  };
  // The base's world pose: the fixed bodies from the world down to it.
  R_base_.setIdentity();
  p_base_.setZero();
  {
    std::array<int, 64> path{};
    int depth = 0;
    for (int b = model.baseBody(); b != 0 && depth < 64; b = m->body_parentid[b]) path[depth++] = b;
    for (int i = depth - 1; i >= 0; --i) {
      p_base_ += R_base_ * local_position(path[i]);
      R_base_ = R_base_ * local_rotation(path[i]);
    }
  }
  for (int k = 1; k <= dof_; ++k) {
    Link& L = links_[k - 1];
    const int b = model.linkBody(k);
    const int j = m->body_jntadr[b];
    L.R_body = local_rotation(b);
    L.p_body = local_position(b);
    L.anchor = vec(m->jnt_pos + 3 * j);
    L.axis = vec(m->jnt_axis + 3 * j).normalized();
    L.q0 = m->qpos0[m->jnt_qposadr[j]];
    L.armature = m->dof_armature[m->jnt_dofadr[j]];
    L.mass = 0.0;
    L.com.setZero();
    L.inertia.setZero();
  }
  // Every body's inertia to the link it is welded to (itself, or its nearest jointed ancestor),
  // summed as (m, m·c, I about the link origin) in the link's frame.
  std::array<double, kMaxDof> mass{};
  std::array<Eigen::Vector3d, kMaxDof> first;
  std::array<Eigen::Matrix3d, kMaxDof> rot_inertia;
  for (int k = 0; k < dof_; ++k) {
    first[static_cast<size_t>(k)].setZero();
    rot_inertia[static_cast<size_t>(k)].setZero();
  }
  for (int b = 1; b < m->nbody; ++b) {
    if (!(m->body_mass[b] > 0.0)) continue;
    // The body's pose in its link's frame.
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    int a = b, k = link_of(a);
    while (k == 0 && a != 0) {
      p = local_position(a) + local_rotation(a) * p;
      R = local_rotation(a) * R;
      a = m->body_parentid[a];
      k = link_of(a);
    }
    if (k == 0) continue;  // fixed to the world: no joint moves it
    const double mb = m->body_mass[b];
    const Eigen::Vector3d c = p + R * vec(m->body_ipos + 3 * b);
    const Eigen::Matrix3d Rc = R * quatMatrix(m->body_iquat + 4 * b);
    const Eigen::Matrix3d Ic = Rc * vec(m->body_inertia + 3 * b).asDiagonal() * Rc.transpose();
    const auto kk = static_cast<size_t>(k - 1);
    mass[kk] += mb;
    first[kk] += mb * c;
    rot_inertia[kk] += Ic - mb * skewSquared(c);
  }
  for (int k = 0; k < dof_; ++k) {
    Link& L = links_[static_cast<size_t>(k)];
    const auto kk = static_cast<size_t>(k);
    L.mass = mass[kk];
    L.com = L.mass > 0.0 ? Eigen::Vector3d(first[kk] / L.mass) : Eigen::Vector3d::Zero();
    L.inertia = rot_inertia[kk] + L.mass * skewSquared(L.com);
  }
  gravity_acc_ = vec(m->opt.gravity);
  mass_.setZero(dof_, dof_);
  bias_.setZero(dof_);
  gravity_.setZero(dof_);
  ctdq_.setZero(dof_);
  q_.setZero(dof_);
  dq_.setZero(dof_);
  updateKinematics(q_);
}

void Dynamics::forwardKinematics(const JointVector& q) {
  Eigen::Matrix3d R_parent = R_base_;
  Eigen::Vector3d p_parent = p_base_;
  for (int k = 0; k < dof_; ++k) {
    Link& L = links_[static_cast<size_t>(k)];
    const Eigen::Matrix3d R_pre = R_parent * L.R_body;
    const Eigen::Vector3d p_pre = p_parent + R_parent * L.p_body;
    L.a.noalias() = R_pre * L.axis;
    L.r = p_pre + R_pre * L.anchor;
    L.R.noalias() = R_pre * axisRotation(L.axis, q[k] - L.q0);
    L.p = L.r - L.R * L.anchor;
    L.s_lin = L.r.cross(L.a);
    const Eigen::Vector3d c = L.p + L.R * L.com;
    L.h = L.mass * c;
    L.I_O.noalias() = L.R * L.inertia * L.R.transpose();
    L.I_O -= L.mass * skewSquared(c);
    R_parent = L.R;
    p_parent = L.p;
  }
}

void Dynamics::computeGravity(JointVector& g_out) const {
  // g_k = S_kᵀ Σ_{i ≥ k} I_i (0, −g): the subtree's weight as a spatial force.
  g_out.resize(dof_);
  const Eigen::Vector3d a0 = -gravity_acc_;
  Eigen::Vector3d n = Eigen::Vector3d::Zero(), f = Eigen::Vector3d::Zero();
  for (int k = dof_ - 1; k >= 0; --k) {
    const Link& L = links_[static_cast<size_t>(k)];
    n += L.h.cross(a0);
    f += L.mass * a0;
    g_out[k] = L.a.dot(n) + L.s_lin.dot(f);
  }
}

void Dynamics::update(const JointVector& q, const JointVector& dq) {
  q_ = q;
  dq_ = dq;
  forwardKinematics(q);

  // Recursive Newton–Euler with q̈ = 0 and the base accelerating at −g: forces f_k of each
  // body; on the way, each body's momentum I_k v_k for Cᵀq̇.
  std::array<Eigen::Vector3d, kMaxDof> f_ang, f_lin, m_ang, m_lin;
  Eigen::Vector3d v_w = Eigen::Vector3d::Zero(), v_l = Eigen::Vector3d::Zero();
  Eigen::Vector3d acc_w = Eigen::Vector3d::Zero(), acc_l = -gravity_acc_;
  for (int k = 0; k < dof_; ++k) {
    Link& L = links_[static_cast<size_t>(k)];
    const auto kk = static_cast<size_t>(k);
    // Ṡ = v_parent × S (world coordinates), and the acceleration it gives at q̈ = 0.
    L.ds_ang = v_w.cross(L.a);
    L.ds_lin = v_w.cross(L.s_lin) + v_l.cross(L.a);
    acc_w += L.ds_ang * dq[k];
    acc_l += L.ds_lin * dq[k];
    v_w += L.a * dq[k];
    v_l += L.s_lin * dq[k];
    m_ang[kk].noalias() = L.I_O * v_w;
    m_ang[kk] += L.h.cross(v_l);
    m_lin[kk] = L.mass * v_l - L.h.cross(v_w);
    // f = I a + v ×* (I v), with (ω, v) ×* (n, f) = (ω × n + v × f, ω × f).
    f_ang[kk].noalias() = L.I_O * acc_w;
    f_ang[kk] += L.h.cross(acc_l) + v_w.cross(m_ang[kk]) + v_l.cross(m_lin[kk]);
    f_lin[kk] = L.mass * acc_l - L.h.cross(acc_w) + v_w.cross(m_lin[kk]);
  }
  // Backward: the subtree's force gives C q̇ + g, the subtree's momentum Cᵀq̇ = Ṡᵀ Σ I v
  // (ṗ = d/dt Sᵀ Σ I v = Sᵀ Σ (I a + v ×* I v) + Ṡᵀ Σ I v at q̈ = 0, and ṗ = Ṁq̇ there).
  // The composite inertias give M (CRBA): M_jk = S_jᵀ (Σ_{i ≥ k} I_i) S_k for j ≤ k.
  Eigen::Vector3d F_ang = Eigen::Vector3d::Zero(), F_lin = Eigen::Vector3d::Zero();
  Eigen::Vector3d H_ang = Eigen::Vector3d::Zero(), H_lin = Eigen::Vector3d::Zero();
  double mc = 0.0;
  Eigen::Vector3d hc = Eigen::Vector3d::Zero();
  Eigen::Matrix3d Ic = Eigen::Matrix3d::Zero();
  for (int k = dof_ - 1; k >= 0; --k) {
    const Link& L = links_[static_cast<size_t>(k)];
    const auto kk = static_cast<size_t>(k);
    F_ang += f_ang[kk];
    F_lin += f_lin[kk];
    H_ang += m_ang[kk];
    H_lin += m_lin[kk];
    bias_[k] = L.a.dot(F_ang) + L.s_lin.dot(F_lin);
    ctdq_[k] = L.ds_ang.dot(H_ang) + L.ds_lin.dot(H_lin);
    mc += L.mass;
    hc += L.h;
    Ic += L.I_O;
    Eigen::Vector3d s_ang;
    s_ang.noalias() = Ic * L.a;
    s_ang += hc.cross(L.s_lin);
    const Eigen::Vector3d s_l = mc * L.s_lin - hc.cross(L.a);
    for (int j = k; j >= 0; --j) {
      const Link& Lj = links_[static_cast<size_t>(j)];
      const double mjk = Lj.a.dot(s_ang) + Lj.s_lin.dot(s_l);
      mass_(j, k) = mjk;
      mass_(k, j) = mjk;
    }
    mass_(k, k) += L.armature;
  }
  computeGravity(gravity_);
  dynamics_current_ = true;
}

void Dynamics::updateKinematics(const JointVector& q) {
  q_ = q;
  forwardKinematics(q);
  dynamics_current_ = false;
}

void Dynamics::gravity(JointVector& g_out) {
  if (dynamics_current_) {
    g_out = gravity_;
    return;
  }
  computeGravity(g_out);
}

void Dynamics::massMatrixDerivativeTimesVelocity(JointVector& out) {
  out = bias_ - gravity_ + ctdq_;
}

Eigen::Vector3d Dynamics::linkPosition(int k) const { return links_[static_cast<size_t>(k - 1)].p; }

Eigen::Matrix3d Dynamics::linkRotation(int k) const { return links_[static_cast<size_t>(k - 1)].R; }

Eigen::Vector3d Dynamics::jointOrigin(int k) const { return links_[static_cast<size_t>(k - 1)].r; }

Eigen::Vector3d Dynamics::baseOrigin() const { return p_base_; }

Eigen::Vector3d Dynamics::flange() const {
  return linkPosition(dof_) + linkRotation(dof_) * model_.flangeInLastLink();
}

void Dynamics::pointJacobianWorld(int k, const Eigen::Vector3d& p_W, PointJacobian& J_out) {
  J_out.setZero(3, dof_);
  for (int j = 0; j < k; ++j) {
    const Link& L = links_[static_cast<size_t>(j)];
    J_out.col(j) = L.a.cross(p_W - L.r);
  }
}

void Dynamics::linkJacobians(int k, PointJacobian& Jv_out, PointJacobian& Jw_out) {
  const Eigen::Vector3d& x = links_[static_cast<size_t>(k - 1)].p;
  Jv_out.setZero(3, dof_);
  Jw_out.setZero(3, dof_);
  for (int j = 0; j < k; ++j) {
    const Link& L = links_[static_cast<size_t>(j)];
    Jv_out.col(j) = L.a.cross(x - L.r);
    Jw_out.col(j) = L.a;
  }
}

void Dynamics::pointJacobian(int k, const Eigen::Vector3d& p_L, PointJacobian& J_out) {
  pointJacobianWorld(k, linkPosition(k) + linkRotation(k) * p_L, J_out);
}

}  // namespace proprio
