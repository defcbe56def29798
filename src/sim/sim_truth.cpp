// The simulation's ground truth: the contacts on the robot, their point, force and labels.
#include "sim/simulation.h"

namespace proprio {
namespace simulation {

bool Simulation::robotContact(int c, int& k, Vec3& F, Vec3& p) const {
  const mjContact& con = d_->contact[c];
  int robot_geom = -1;
  double sign = 0.0;
  if (isObstacle(con.geom1) && body_link_[static_cast<size_t>(m_->geom_bodyid[con.geom2])] > 0) {
    robot_geom = con.geom2;
    sign = 1.0;  // the force of geom1 on geom2 acts along the contact frame
  } else if (isObstacle(con.geom2) &&
             body_link_[static_cast<size_t>(m_->geom_bodyid[con.geom1])] > 0) {
    robot_geom = con.geom1;
    sign = -1.0;
  } else {
    return false;
  }
  if (con.dist > kTouchDistance) return false;
  F.setZero();
  if (con.efc_address >= 0) {
    mjtNum f6[6];
    mj_contactForce(m_, d_, c, f6);
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(con.frame);
    F = sign * (frame.transpose() * Vec3(f6[0], f6[1], f6[2]));
  }
  k = body_link_[static_cast<size_t>(m_->geom_bodyid[robot_geom])];
  p = Vec3(con.pos);
  const int g = robot_geom;
  const Vec3 gpos(d_->geom_xpos + 3 * g);
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> gmat(d_->geom_xmat + 9 * g);
  const double half = m_->geom_type[g] == mjGEOM_CAPSULE ? m_->geom_size[3 * g + 1] : 0.0;
  if (m_->geom_type[g] == mjGEOM_CAPSULE || m_->geom_type[g] == mjGEOM_SPHERE) {
    const Vec3 axis = gmat.col(2);
    const Vec3 on = sim::closestOnSegment(gpos - half * axis, gpos + half * axis, p);
    const Vec3 dir = p - on;
    if (dir.norm() > 1e-9) p = on + m_->geom_size[3 * g] * dir.normalized();
  }
  return true;
}

TruthSample Simulation::observeContacts(double t, Episode* ep, double& force) {
  StepContacts sc;
  tau_ext_.setZero();
  for (int c = 0; c < d_->ncon; ++c) {
    int k = 0;
    Vec3 F, p;
    if (!robotContact(c, k, F, p)) continue;
    sc.add(k, F, p);
    // The true external torque (nominal kinematics are at this step's q).
    nom_.pointJacobianWorld(k, p, J_);
    tau_ext_.noalias() += J_.transpose() * F;
  }
  if (push_link_ > 0 && push_F_.norm() > 0.0) {
    // The push's force and point (at the step's q, where it was applied).
    sc.add(push_link_, push_F_, push_p_);
    nom_.pointJacobianWorld(push_link_, push_p_, J_);
    tau_ext_.noalias() += J_.transpose() * push_F_;
  }
  if (push2_link_ > 0 && push2_F_.norm() > 0.0) {
    sc.add(push2_link_, push2_F_, push2_p_);
    nom_.pointJacobianWorld(push2_link_, push2_p_, J_);
    tau_ext_.noalias() += J_.transpose() * push2_F_;
  }
  const int link = sc.strongest(n_);
  Vec3 F_total = Vec3::Zero();
  for (const Vec3& f : sc.F_link) F_total += f;
  force = F_total.norm();
  TruthSample ts;
  if (link == 0) return ts;
  ts.contact = true;
  for (bool b : sc.touched) ts.n_contacts += b ? 1 : 0;
  // With several links touched, the contract's point and force are the strongest link's.
  ts.link = link;
  ts.point =
      surfacePoint(link, sc.p_sum[static_cast<size_t>(link)] / sc.w_sum[static_cast<size_t>(link)]);
  ts.force = sc.F_link[static_cast<size_t>(link)];
  ts.has_point = ts.has_force = ts.has_s = true;
  ts.s = skeleton_.sOfPoint(nom_, link, ts.point);
  labelTwoPushes(link, sc, ts);
  label(t, ts);
  if (ep && force > ep->force_cap && ep->backed_off_at < 0) {
    // Too hard: the post gives way, a moving object withdraws at once.
    if (isPost(ep->kind)) {
      ep->t_end = t;
    } else {
      ep->backed_off_at = t;
      ep->t_end = t + 0.3;
    }
  }
  return ts;
}

void Simulation::labelTwoPushes(int link, const StepContacts& sc, TruthSample& ts) {
  const Episode* ep = current_ < episodes_.size() ? &episodes_[current_] : nullptr;
  const bool post_push = ep && ep->kind == Kind::kPostPush;
  if (push2_link_ == 0 && !(push_link_ > 0 && ep && ep->kind == Kind::kTwoPush) && !post_push)
    return;
  // Ids within the episode: 1 the contact that began first (the first push, or the post's, on
  // the link it presses hardest), 2 the second push.
  auto id_of = [&](int k) {
    return k == push_link_ || (post_push && k != push2_link_) ? 1 : k == push2_link_ ? 2 : 0;
  };
  ts.contact_id = id_of(link);
  const int other = post_push && link != push2_link_ ? push2_link_ : sc.strongest(n_, link);
  if (other == 0) return;
  ContactLabel c;
  c.link = other;
  c.id = id_of(other);
  c.point = surfacePoint(
      other, sc.p_sum[static_cast<size_t>(other)] / sc.w_sum[static_cast<size_t>(other)]);
  c.force = sc.F_link[static_cast<size_t>(other)];
  ts.further.push_back(c);
}

void Simulation::label(double t, TruthSample& ts) {
  const int episode_index = static_cast<int>(std::min(current_, episodes_.size() - 1));
  const Episode& labelled = episodes_[static_cast<size_t>(episode_index)];
  const Labels lab = labelsOf(labelled.kind);
  const bool pushed = labelled.kind == Kind::kForcePush || labelled.kind == Kind::kTwoPush;
  ts.hardness = pushed ? (labelled.rise_s < kHardRiseS ? "hard" : "soft") : lab.hardness;
  ts.motion = lab.motion;
  ts.intent = lab.intent;
  if (episode_index != last_contact_episode_ || t - last_contact_t_ > 0.02) ++event_id_;
  ts.event = event_id_;
  last_contact_t_ = t;
  last_contact_episode_ = episode_index;
}

Vec3 Simulation::surfacePoint(int k, const Vec3& p) {
  Vec3 best = p;
  double best_d = 1e300;
  const Eigen::Matrix3d R = nom_.linkRotation(k);
  const Vec3 x = nom_.linkPosition(k);
  for (const auto& c : capsules_) {
    if (c.link != k) continue;
    const Vec3 on = sim::closestOnSegment(x + R * c.a_L, x + R * c.b_L, p);
    const Vec3 dir = p - on;
    const Vec3 surf = dir.norm() > 1e-12 ? Vec3(on + c.radius * dir.normalized()) : p;
    const double dist = std::abs(dir.norm() - c.radius);
    if (dist < best_d) {
      best_d = dist;
      best = surf;
    }
  }
  return best;
}

}  // namespace simulation
}  // namespace proprio
