// The simulation's episodes: the robot and obstacles found in the scene, where and when each
// contact happens, obstacles placed, driven and parked, force pushes.
#include "sim/simulation.h"

namespace proprio {
namespace simulation {

void Simulation::findRobot() {
  qadr_.resize(static_cast<size_t>(n_));
  vadr_.resize(static_cast<size_t>(n_));
  body_link_.assign(static_cast<size_t>(m_->nbody), 0);
  link_body_.assign(static_cast<size_t>(n_ + 1), 0);
  for (int k = 1; k <= n_; ++k) {
    const std::string& jn = nominal_.jointNames()[static_cast<size_t>(k - 1)];
    const int j = mj_name2id(m_, mjOBJ_JOINT, jn.c_str());
    if (j < 0) throw Error("simulate: joint '" + jn + "' missing from the scene");
    qadr_[static_cast<size_t>(k - 1)] = m_->jnt_qposadr[j];
    vadr_[static_cast<size_t>(k - 1)] = m_->jnt_dofadr[j];
    body_link_[static_cast<size_t>(m_->jnt_bodyid[j])] = k;
    link_body_[static_cast<size_t>(k)] = m_->jnt_bodyid[j];
  }
  // Robot geoms touch obstacles but not each other (the planner keeps links apart).
  for (int g = 0; g < m_->ngeom; ++g) {
    const std::string gname = mj_id2name(m_, mjOBJ_GEOM, g) ? mj_id2name(m_, mjOBJ_GEOM, g) : "";
    if (gname.rfind("proprio_", 0) == 0) continue;
    m_->geom_contype[g] = 1;
    m_->geom_conaffinity[g] = 0;
  }
}

void Simulation::findObstacles() {
  post_mocap_ = m_->body_mocapid[mj_name2id(m_, mjOBJ_BODY, "proprio_post_base")];
  object_mocap_ = m_->body_mocapid[mj_name2id(m_, mjOBJ_BODY, "proprio_object_base")];
  object_joint_ = mj_name2id(m_, mjOBJ_JOINT, "proprio_object_slide");
  pusher_mocap_ = m_->body_mocapid[mj_name2id(m_, mjOBJ_BODY, "proprio_pusher_base")];
  pusher_joint_ = mj_name2id(m_, mjOBJ_JOINT, "proprio_pusher_slide");
  obstacle_geoms_ = {mj_name2id(m_, mjOBJ_GEOM, "proprio_post_g"),
                     mj_name2id(m_, mjOBJ_GEOM, "proprio_object_g"),
                     mj_name2id(m_, mjOBJ_GEOM, "proprio_pusher_g")};
}

void Simulation::setUpRobot() {
  // Damping of the impedance law: ζ of each joint's own inertia at home.
  nom_.update(planner_.home(), JointVector::Zero(n_));
  damping_.resize(n_);
  for (int j = 0; j < n_; ++j)
    damping_[j] = 2.0 * o_.damping_ratio * std::sqrt(o_.stiffness * nom_.massMatrix()(j, j));
  std::mt19937_64 robot_rng(o_.robot_seed * 31 + 5);
  std::uniform_real_distribution<double> Ur(-1.0, 1.0);
  offset_.resize(n_);
  ripple_phase_.resize(n_);
  for (int j = 0; j < n_; ++j) {
    offset_[j] = o_.torque_offset * Ur(robot_rng);
    ripple_phase_[j] = M_PI * Ur(robot_rng);
  }
  encoder_step_ = 2.0 * M_PI / std::pow(2.0, o_.encoder_bits);
  for (int j = 0; j < n_; ++j) d_->qpos[qadr_[static_cast<size_t>(j)]] = planner_.home()[j];
  parkAll();
  mj_forward(m_, d_);
  kinds_ = kindsOf(o_.scenario);
  // A touch comes while the arm holds a pose: rests of 2.5-6 s at the waypoints.
  if (o_.scenario == "touch") planner_.setRests(2.5, 6.0);
  next_episode_ = 1.0 + o_.contact_gap_s * U_(rng_);
}

void Simulation::park(int mocap, double z) {
  d_->mocap_pos[3 * mocap] = 0.0;
  d_->mocap_pos[3 * mocap + 1] = 0.0;
  d_->mocap_pos[3 * mocap + 2] = z;
}

void Simulation::parkAll() {
  park(post_mocap_, -10.0);
  park(object_mocap_, -11.0);
  park(pusher_mocap_, -12.0);
}

void Simulation::place(int mocap, const Vec3& p, const Eigen::Vector4d& q) {
  for (int i = 0; i < 3; ++i) d_->mocap_pos[3 * mocap + i] = p[i];
  for (int i = 0; i < 4; ++i) d_->mocap_quat[4 * mocap + i] = q[i];
}

double Simulation::choosePoint(Episode& e, const sim::Capsule& cap, const Vec3& axis) {
  const Vec3 e1 = sim::perpendicular(axis), e2 = axis.cross(e1);
  const bool on_cap = U_(rng_) < 0.25;
  const Vec3 base =
      on_cap ? cap.b_L : Vec3(cap.a_L + (0.15 + 0.7 * U_(rng_)) * (cap.b_L - cap.a_L));
  double best = -1e9;
  for (int k = 0; k < 12; ++k) {
    const double ang = 2.0 * M_PI * (k + U_(rng_)) / 12.0;
    const Vec3 radial = std::cos(ang) * e1 + std::sin(ang) * e2;
    const double tilt = on_cap ? 0.5 * M_PI * U_(rng_) : 0.0;  // from the axis, on the cap
    const Vec3 n_L = on_cap ? Vec3(std::cos(tilt) * axis + std::sin(tilt) * radial) : radial;
    const Vec3 p_L = base + cap.radius * n_L;
    Vec3 p, nrm, v;
    plannedPoint(e.t_contact, e.link, p_L, n_L, p, nrm, &v);
    const double score = isPost(e.kind) ? nrm.dot(v) : U_(rng_) + (p.z() > 0.1 ? 1.0 : 0.0);
    if (score > best) {
      best = score;
      e.p_L = p_L;
      e.n_L = n_L;
    }
  }
  return best;
}

bool Simulation::clearOfOthers(size_t cap_index, const Vec3& a, const Vec3& b, double radius) {
  for (size_t c = 0; c < capsules_.size(); ++c) {
    if (c == cap_index) continue;
    const sim::Capsule& oc = capsules_[c];
    Vec3 oa = oc.a_L, ob = oc.b_L;
    if (oc.link > 0) {
      const Eigen::Matrix3d R = plan_dyn_.linkRotation(oc.link);
      const Vec3 x = plan_dyn_.linkPosition(oc.link);
      oa = x + R * oc.a_L;
      ob = x + R * oc.b_L;
    }
    if (sim::segmentDistance(a, b, oa, ob) < radius + oc.radius + 0.01) return false;
  }
  return true;
}

bool Simulation::placePost(Episode& e, const Vec3& axis, const Vec3& p, const Vec3& nrm,
                           size_t cap_index) {
  const Vec3 link_axis = (plan_dyn_.linkRotation(e.link) * axis).normalized();
  Vec3 post_axis = nrm.cross(link_axis);
  if (post_axis.norm() < 1e-6) post_axis = sim::perpendicular(nrm);
  e.post_center = p + nrm * kPostRadius;
  {
    // Carrier frame: x toward the robot (the mount's spring axis), z along the post.
    Eigen::Matrix3d R;
    R.col(0) = -nrm.normalized();
    R.col(2) = (post_axis - post_axis.dot(R.col(0)) * R.col(0)).normalized();
    R.col(1) = R.col(2).cross(R.col(0));
    const Eigen::Quaterniond qq(R);
    e.post_quat = {qq.w(), qq.x(), qq.y(), qq.z()};
  }
  const Vec3 half = kPostHalfLength * post_axis.normalized();
  if (!clearOfOthers(cap_index, e.post_center - half, e.post_center + half, kPostRadius))
    return false;
  e.t_appear = e.t_contact - 0.3;
  e.t_press_end = e.t_contact;
  // The clamp stays 1-3 s whatever the force: the plan keeps driving the link into it.
  e.t_hold_end = e.kind == Kind::kClamp ? e.t_contact + 1.0 + 2.0 * U_(rng_)
                                        : e.t_contact + 0.2 + 2.3 * U_(rng_);
  e.t_end = e.t_hold_end;
  return true;
}

double Simulation::drawPushRise() {
  return U_(rng_) < 0.5 ? 0.005 + 0.02 * U_(rng_) : 0.06 + 0.14 * U_(rng_);
}

Vec3 Simulation::drawPushForce(const Vec3& n_L, double least_n, double span_n) {
  const Vec3 tangent = sim::perpendicular(n_L);
  const double turn = 2.0 * M_PI * U_(rng_);
  const Vec3 t_dir = std::cos(turn) * tangent + std::sin(turn) * n_L.cross(tangent);
  return Vec3((least_n + span_n * U_(rng_)) * o_.force_scale *
              (-n_L + 0.3 * U_(rng_) * t_dir).normalized());
}

void Simulation::shapeForcePush(Episode& e) {
  // A linear ramp of duration T rises 10-90 % in 0.8 T.
  e.rise_s = drawPushRise();
  e.t_appear = e.t_contact;
  e.t_press_end = e.t_contact + e.rise_s / 0.8;
  e.t_hold_end = e.t_press_end + 0.1 + 1.4 * U_(rng_);
  e.t_end = e.t_hold_end + 0.05 + 0.25 * U_(rng_);
  e.push_force_L = drawPushForce(e.n_L, 10.0, 90.0);
  e.force_cap = 1e9;  // the force is what it is
}

bool Simulation::shapeTwoPush(Episode& e) {
  if (n_ < 2) return false;
  e.rise_s = drawPushRise();
  e.t_appear = e.t_contact;
  e.t_press_end = e.t_contact + e.rise_s / 0.8;
  e.t2_contact = e.t_contact + 0.1 + 0.4 * U_(rng_);
  e.t2_press_end = e.t2_contact + drawPushRise() / 0.8;
  // Both held together 0.6-1.8 s, then each released in its own time.
  const double together_end = e.t2_press_end + 0.6 + 1.2 * U_(rng_);
  e.t_hold_end = together_end + 0.3 * U_(rng_);
  e.t2_hold_end = together_end + 0.3 * U_(rng_);
  e.t_first_end = e.t_hold_end + 0.05 + 0.25 * U_(rng_);
  e.t2_end = e.t2_hold_end + 0.05 + 0.25 * U_(rng_);
  e.t_end = std::max(e.t_first_end, e.t2_end);
  e.push_force_L = drawPushForce(e.n_L, 20.0, 60.0);
  e.force_cap = 1e9;
  return placeSecondPush(e);
}

bool Simulation::shapePostPush(Episode& e) {
  // The post holds the link from t_contact; the push begins 0.1-0.5 s later on another link, both
  // held together 0.6-1.8 s, as in kTwoPush.
  const double rise = drawPushRise();
  e.t2_contact = e.t_contact + 0.1 + 0.4 * U_(rng_);
  e.t2_press_end = e.t2_contact + rise / 0.8;
  const double together_end = e.t2_press_end + 0.6 + 1.2 * U_(rng_);
  e.t_hold_end = together_end + 0.3 * U_(rng_);
  e.t2_hold_end = together_end + 0.3 * U_(rng_);
  e.t2_end = e.t2_hold_end + 0.05 + 0.25 * U_(rng_);
  e.t_end = std::max(e.t_hold_end, e.t2_end);
  return placeSecondPush(e);
}

bool Simulation::placeSecondPush(Episode& e) {
  // The second push: another link, a point of its surface facing up from the floor.
  int link2 = 1 + static_cast<int>(rng_() % static_cast<unsigned>(n_ - 1));
  if (link2 >= e.link) ++link2;
  std::vector<const sim::Capsule*> on_link;
  for (const auto& c : capsules_)
    if (c.link == link2) on_link.push_back(&c);
  if (on_link.empty()) return false;
  const sim::Capsule& cap = *on_link[rng_() % on_link.size()];
  Vec3 axis = cap.b_L - cap.a_L;
  if (axis.norm() < 1e-9) axis = Vec3::UnitZ();
  Episode second = e;
  second.kind = Kind::kForcePush;
  second.link = link2;
  second.t_contact = e.t2_contact;
  choosePoint(second, cap, axis.normalized());
  Vec3 p, nrm, v;
  plannedPoint(e.t2_contact, link2, second.p_L, second.n_L, p, nrm, &v);
  if (p.z() < 0.05) return false;
  e.link2 = link2;
  e.p2_L = second.p_L;
  e.n2_L = second.n_L;
  e.push2_force_L = drawPushForce(e.n2_L, 20.0, 60.0);
  return true;
}

bool Simulation::shapeTouch(Episode& e) {
  const double total = std::min(1.0 + 2.5 * U_(rng_), e.room_s);
  if (total < 1.0) return false;
  const double ramp = 0.15 + 0.25 * U_(rng_), release = 0.15 + 0.25 * U_(rng_);
  e.t_appear = e.t_contact;
  e.t_press_end = e.t_contact + ramp;
  e.t_end = e.t_contact + total;
  e.t_hold_end = e.t_end - release;
  e.rise_s = 0.8 * ramp;
  e.push_force_L = (10.0 + 50.0 * U_(rng_)) * o_.force_scale * -e.n_L;
  e.wander = (10.0 + 15.0 * U_(rng_)) * M_PI / 180.0 * o_.touch_wander_scale;
  e.wander_hz[0] = 0.3 + 0.9 * U_(rng_);
  e.wander_hz[1] = 0.2 + 0.6 * U_(rng_);
  e.wander_phase[0] = 2.0 * M_PI * U_(rng_);
  e.wander_phase[1] = 2.0 * M_PI * U_(rng_);
  e.force_cap = 1e9;
  return true;
}

bool Simulation::timeEpisode(Episode& e, const Vec3& axis, const Vec3& p, const Vec3& nrm,
                             size_t cap_index) {
  // The straight approach of a moving object of radius r from `gap` away.
  auto path_clear = [&](double r, double gap) {
    return clearOfOthers(cap_index, p + nrm * (r + 0.005), p + nrm * (r + gap), r);
  };
  switch (e.kind) {
    case Kind::kPost:
    case Kind::kClamp:
      return placePost(e, axis, p, nrm, cap_index);
    case Kind::kPostPush:
      return n_ >= 2 && placePost(e, axis, p, nrm, cap_index) && shapePostPush(e);
    case Kind::kHardObject:
    case Kind::kSoftPusher: {
      e.approach_gap = 0.15 + 0.1 * U_(rng_);
      e.approach_speed = (0.2 + 0.4 * U_(rng_)) * o_.approach_speed_scale;
      e.t_appear = e.t_contact - e.approach_gap / e.approach_speed;
      if (!path_clear(e.kind == Kind::kHardObject ? kObjectRadius : kPusherRadius, e.approach_gap))
        return false;
      e.t_press_end = e.t_contact;  // set below, from the depth and the speed
      e.t_hold_end = U_(rng_) < 0.6 ? 0.1 + 0.6 * U_(rng_) : 1.0 + 1.5 * U_(rng_);  // hold, for now
      e.depth = e.kind == Kind::kHardObject ? 0.003 + 0.02 * U_(rng_) : 0.02 + 0.1 * U_(rng_);
      return true;
    }
    case Kind::kSoftHold:
      e.approach_gap = 0.1;
      e.t_appear = e.t_contact - 0.4;
      if (!path_clear(kPusherRadius, e.approach_gap)) return false;
      e.t_press_end = e.t_contact + 0.3;
      e.t_hold_end = e.t_press_end + 2.0 + 6.0 * U_(rng_);
      e.t_end = e.t_hold_end + 0.4;
      e.depth = 0.04 + 0.06 * U_(rng_);
      return true;
    case Kind::kForcePush:
      shapeForcePush(e);
      return true;
    case Kind::kTouch:
      return shapeTouch(e);
    case Kind::kTwoPush:
      return shapeTwoPush(e);
    case Kind::kGuided:
      e.approach_gap = 0.08;
      e.t_appear = e.t_contact - 1.0;
      if (!path_clear(kPusherRadius, e.approach_gap)) return false;
      e.t_press_end = e.t_contact + 0.8 + 0.6 * U_(rng_);  // slow force build-up
      e.t_hold_end = e.t_press_end + 1.0 + 2.0 * U_(rng_);
      e.t_end = e.t_hold_end + 0.8;  // slow release
      e.depth = 0.04 + 0.06 * U_(rng_);
      return true;
  }
  return false;
}

bool Simulation::finishEpisode(Episode& e) {
  if (!isForceOnly(e.kind)) e.force_cap = (40.0 + (kForceCap - 40.0) * U_(rng_)) * o_.force_scale;
  if (e.kind == Kind::kClamp || e.kind == Kind::kPostPush) e.force_cap = 1e9;  // they hold
  if (!isPost(e.kind) && !isForceOnly(e.kind)) {
    const int jnt = e.kind == Kind::kHardObject ? object_joint_ : pusher_joint_;
    const double k = e.kind == Kind::kHardObject ? 3000 + 5000 * U_(rng_)
                     : e.kind == Kind::kGuided   ? 300 + 500 * U_(rng_)
                                                 : 400 + 1100 * U_(rng_);
    const double mass = e.kind == Kind::kHardObject ? 2.0 : 1.0;
    m_->jnt_stiffness[jnt] = k;
    m_->dof_damping[m_->jnt_dofadr[jnt]] = 2.0 * std::sqrt(k * mass);
    e.depth = std::clamp(e.depth, 10.0 * o_.force_scale / k, 150.0 * o_.force_scale / k);
  }
  if (e.approach_speed > 0.0) {
    // A moving object reaches the link at its approach speed (an impact) and its mount
    // decelerates uniformly over the commanded depth past the surface, then holds.
    e.t_press_end = e.t_contact + 2.0 * e.depth / e.approach_speed;
    e.t_hold_end += e.t_press_end;
    e.t_end = e.t_hold_end + 0.3;
    if (e.t_end > o_.duration_s - 0.2) return false;
  }
  return true;
}

bool Simulation::planEpisode(double t_now) {
  const Kind kind = kinds_[static_cast<size_t>(rng_() % kinds_.size())];
  const int link = 1 + static_cast<int>(rng_() % static_cast<unsigned>(n_));
  for (int attempt = 0; attempt < 60; ++attempt) {
    Episode e{};
    e.kind = kind;
    const double lead = kind == Kind::kGuided ? 1.5 : 0.7;
    e.t_contact = t_now + lead + 0.1 * attempt;
    planner_.extendTo(e.t_contact + 12.0);
    if (kind == Kind::kTouch) {
      // Into the next rest of the plan long enough for a touch, 0.25 s after it begins.
      double t0 = 0.0, len = 0.0;
      if (!planner_.restWithin(e.t_contact, e.t_contact + 10.0, 1.6, t0, len)) continue;
      e.t_contact = t0 + 0.25;
      e.room_s = len - 0.5;
    }
    e.link = link;
    std::vector<const sim::Capsule*> on_link;
    for (const auto& c : capsules_)
      if (c.link == e.link) on_link.push_back(&c);
    if (on_link.empty()) continue;
    const sim::Capsule& cap = *on_link[rng_() % on_link.size()];
    const size_t cap_index = static_cast<size_t>(&cap - capsules_.data());
    Vec3 axis = cap.b_L - cap.a_L;
    if (axis.norm() < 1e-9) axis = Vec3::UnitZ();
    axis.normalize();
    const double best = choosePoint(e, cap, axis);
    if (isPost(kind) && (best < 0.01 || best > 0.12)) continue;  // run into it, gently
    Vec3 p, nrm, v;
    plannedPoint(e.t_contact, e.link, e.p_L, e.n_L, p, nrm, &v);
    if (p.z() < 0.05) continue;
    if (!timeEpisode(e, axis, p, nrm, cap_index)) continue;
    if (e.t_end > o_.duration_s - 0.2) return false;
    if (!finishEpisode(e)) return false;
    episodes_.push_back(e);
    return true;
  }
  return false;
}

Episode* Simulation::scheduleEpisodes(double t) {
  planner_.extendTo(t + 15.0);
  if (!kinds_.empty() && t >= next_episode_ && (current_ >= episodes_.size())) {
    if (!planEpisode(t))
      next_episode_ = t + 0.5;
    else
      next_episode_ = 1e300;
  }
  parkAll();
  Episode* ep = current_ < episodes_.size() ? &episodes_[current_] : nullptr;
  if (ep && t >= ep->t_end) {
    ++current_;
    next_episode_ = t + o_.contact_gap_s * (0.5 + U_(rng_));
    ep = nullptr;
  }
  return ep;
}

void Simulation::dropIfInsideArm(double t, Episode* ep) {
  if (!o_.react || !ep || !ep->active(t) || isForceOnly(ep->kind) || ep->spawn_checked) return;
  ep->spawn_checked = true;
  Vec3 a, b;
  double r;
  if (isPost(ep->kind)) {
    const Vec3 axis =
        Eigen::Quaterniond(ep->post_quat[0], ep->post_quat[1], ep->post_quat[2], ep->post_quat[3])
            .toRotationMatrix()
            .col(2);
    a = ep->post_center - kPostHalfLength * axis;
    b = ep->post_center + kPostHalfLength * axis;
    r = kPostRadius;
  } else {  // a moving object where it appears, as a sphere around all of it
    Vec3 p, nrm;
    plannedPoint(t, ep->link, ep->p_L, ep->n_L, p, nrm, nullptr);
    r = ep->kind == Kind::kHardObject ? kObjectRadius + kObjectHalfLength : kPusherRadius;
    a = b = p + nrm * (r + ep->approach_gap);
  }
  if (!clearOfArm(d_, capsules_, link_body_, nominal_.baseBody(), a, b, r)) ep->t_end = t;
}

double Simulation::objectGap(double t, Episode& e) {
  const bool backing = e.backed_off_at > 0;
  const double t_back = backing ? e.backed_off_at : e.t_hold_end;
  double gap;
  if (t >= t_back) {
    const double from = backing ? e.gap_at_back_off : -e.depth;
    gap = from + (e.approach_gap - from) * smoothStep((t - t_back) / (e.t_end - t_back));
  } else if (t < e.t_contact) {
    gap = e.approach_speed > 0.0
              ? e.approach_speed * (e.t_contact - t)
              : e.approach_gap * (1.0 - smoothStep((t - e.t_appear) / (e.t_contact - e.t_appear)));
  } else if (e.approach_speed > 0.0) {
    const double x = std::clamp((t - e.t_contact) / (e.t_press_end - e.t_contact), 0.0, 1.0);
    gap = -e.depth * (1.0 - (1.0 - x) * (1.0 - x));
  } else {
    gap = -e.depth * smoothStep((t - e.t_contact) / (e.t_press_end - e.t_contact));
  }
  if (!backing) e.gap_at_back_off = gap;
  return gap;
}

void Simulation::driveObstacle(double t, Episode* ep) {
  if (!ep || !ep->active(t) || isForceOnly(ep->kind)) return;
  if (isPost(ep->kind)) {
    place(post_mocap_, ep->post_center, ep->post_quat);
    return;
  }
  // An object strikes the link where the plan has it. In closed loop, from the strike on, it
  // presses toward that point fixed in the world (it does not chase a plan the reacting arm
  // no longer follows); open loop, it follows the planned point throughout.
  Vec3 p, nrm;
  plannedPoint(o_.react ? std::min(t, ep->t_contact) : t, ep->link, ep->p_L, ep->n_L, p, nrm,
               nullptr);
  const double gap = objectGap(t, *ep);
  if (ep->kind == Kind::kHardObject)
    place(object_mocap_, p + nrm * (kObjectRadius + gap), sim::quatFromX(-nrm));
  else
    place(pusher_mocap_, p + nrm * (kPusherRadius + gap), sim::quatFromX(-nrm));
}

namespace {
// A push's level in [0, 1]: a ramp up from t0 to t1, a hold to t2, a ramp down to t3.
double pushLevel(double t, double t0, double t1, double t2, double t3) {
  if (t < t0 || t >= t3) return 0.0;
  const double a = t < t1 ? (t - t0) / (t1 - t0) : t < t2 ? 1.0 : (t3 - t) / (t3 - t2);
  return std::clamp(a, 0.0, 1.0);
}
}  // namespace

void Simulation::applyForce(int link, const Vec3& p_L, const Vec3& F_L, double level, Vec3& F_W,
                            Vec3& p_W) {
  const int b = link_body_[static_cast<size_t>(link)];
  const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> R(d_->xmat + 9 * b);
  p_W = Vec3(d_->xpos + 3 * b) + R * p_L;
  F_W = level * (R * F_L);
  const Vec3 moment = (p_W - Vec3(d_->xipos + 3 * b)).cross(F_W);
  double* xf = d_->xfrc_applied + 6 * b;
  for (int i = 0; i < 3; ++i) {
    xf[i] += F_W[i];
    xf[3 + i] += moment[i];
  }
}

void Simulation::applyPush(double t, Episode* ep) {
  push_F_.setZero();
  push_p_.setZero();
  push_link_ = 0;
  push2_F_.setZero();
  push2_p_.setZero();
  push2_link_ = 0;
  for (int k = 1; k <= n_; ++k) {
    double* xf = d_->xfrc_applied + 6 * link_body_[static_cast<size_t>(k)];
    std::fill(xf, xf + 6, 0.0);
  }
  if (!ep || !(isForceOnly(ep->kind) || isSeveral(ep->kind)) || t < ep->t_contact || t >= ep->t_end)
    return;
  const double first_end = ep->kind == Kind::kTwoPush ? ep->t_first_end : ep->t_end;
  const double a = pushLevel(t, ep->t_contact, ep->t_press_end, ep->t_hold_end, first_end);
  Vec3 F_L = ep->push_force_L;
  if (ep->kind == Kind::kTouch) {
    // The tilt from the inward normal swings in [0, wander] while it turns around the normal.
    const double s = t - ep->t_contact;
    const double tilt =
        ep->wander *
        (0.5 - 0.5 * std::cos(2.0 * M_PI * ep->wander_hz[0] * s + ep->wander_phase[0]));
    const double turn = ep->wander_phase[1] + 2.0 * M_PI * ep->wander_hz[1] * s;
    const Vec3 u1 = sim::perpendicular(ep->n_L), u2 = ep->n_L.cross(u1);
    F_L = ep->push_force_L.norm() * (-std::cos(tilt) * ep->n_L +
                                     std::sin(tilt) * (std::cos(turn) * u1 + std::sin(turn) * u2));
  }
  if (a > 0.0 && isForceOnly(ep->kind)) {
    push_link_ = ep->link;
    applyForce(ep->link, ep->p_L, F_L, a, push_F_, push_p_);
  }
  if (isSeveral(ep->kind) && ep->link2 > 0) {
    const double a2 = pushLevel(t, ep->t2_contact, ep->t2_press_end, ep->t2_hold_end, ep->t2_end);
    if (a2 > 0.0) {
      push2_link_ = ep->link2;
      applyForce(ep->link2, ep->p2_L, ep->push2_force_L, a2, push2_F_, push2_p_);
    }
  }
}

}  // namespace simulation
}  // namespace proprio
