#include "sim/planner.h"

#include <algorithm>
#include <cmath>

#include "proprio/core/error.h"

namespace proprio::sim {

namespace {
constexpr double kRangeMargin = 0.15;     // waypoints stay this fraction of the range inside
constexpr double kMaxAcceleration = 4.0;  // rad/s² before speed_scale
constexpr int kWaypointTries = 400;
constexpr double kWaypointMargin = 0.02;  // m, Planner::collisionFree's default
constexpr int kPathChecks = 12;

// Minimum-jerk profile s(τ), τ ∈ [0, 1], and its first two derivatives in τ.
void minimumJerk(double tau, double& s, double& ds, double& dds) {
  const double t2 = tau * tau, t3 = t2 * tau;
  s = t3 * (10.0 - 15.0 * tau + 6.0 * t2);
  ds = 30.0 * t2 * (1.0 - 2.0 * tau + t2);
  dds = 60.0 * tau * (1.0 - 3.0 * tau + 2.0 * t2);
}
}  // namespace

Planner::Planner(const RobotModel& model, std::uint64_t seed, double speed_scale,
                 long long first_traj)
    : model_(model),
      dyn_(model),
      capsules_(robotCapsules(model)),
      rng_(seed),
      speed_scale_(speed_scale),
      traj_(first_traj) {
  const int n = model.dof();
  lo_.resize(n);
  hi_.resize(n);
  home_.resize(n);
  for (int j = 0; j < n; ++j) {
    const double lo = std::isfinite(model.positionLower()[j]) ? model.positionLower()[j] : -M_PI;
    const double hi = std::isfinite(model.positionUpper()[j]) ? model.positionUpper()[j] : M_PI;
    lo_[j] = lo + kRangeMargin * (hi - lo);
    hi_[j] = hi - kRangeMargin * (hi - lo);
    home_[j] = std::clamp(0.0, lo_[j], hi_[j]);
  }
  // A bent home pose: shoulder and elbow flexed (joints 2 and 4 of a 7-axis arm).
  if (n >= 4) {
    home_[1] = std::clamp(0.5, lo_[1], hi_[1]);
    home_[3] = std::clamp(-1.2, lo_[3], hi_[3]);
    if (home_[3] == lo_[3] || home_[3] == hi_[3]) home_[3] = 0.5 * (lo_[3] + hi_[3]);
  }
  // Pairs of capsules on links at least two apart, unless they already touch at home.
  dyn_.updateKinematics(home_);
  auto world = [&](const Capsule& c, Eigen::Vector3d& a, Eigen::Vector3d& b) {
    if (c.link == 0) {
      a = c.a_L;
      b = c.b_L;
      return;
    }
    const Eigen::Matrix3d R = dyn_.linkRotation(c.link);
    const Eigen::Vector3d x = dyn_.linkPosition(c.link);
    a = x + R * c.a_L;
    b = x + R * c.b_L;
  };
  for (size_t i = 0; i < capsules_.size(); ++i)
    for (size_t j = i + 1; j < capsules_.size(); ++j) {
      if (std::abs(capsules_[i].link - capsules_[j].link) < 2) continue;
      Eigen::Vector3d a0, a1, b0, b1;
      world(capsules_[i], a0, a1);
      world(capsules_[j], b0, b1);
      // A pair closer than the waypoints' margin at home stays that close in every pose of a
      // compact wrist (the Panda's): checked, it would fail every waypoint and hold the arm at
      // home for ever.
      if (segmentDistance(a0, a1, b0, b1) >
          capsules_[i].radius + capsules_[j].radius + kWaypointMargin)
        pairs_.emplace_back(static_cast<int>(i), static_cast<int>(j));
    }
  if (!collisionFree(home_, 0.0))
    throw Error("simulator: the home pose of '" + model.name() + "' is not collision-free");
  segments_.push_back({0.0, 1.0, home_, home_, traj_});
  segments_left_in_traj_ = static_cast<int>(rng_() % 3);
}

bool Planner::collisionFree(const JointVector& q, double margin) const {
  dyn_.updateKinematics(q);
  std::vector<Eigen::Vector3d> a(capsules_.size()), b(capsules_.size());
  for (size_t i = 0; i < capsules_.size(); ++i) {
    const Capsule& c = capsules_[i];
    if (c.link == 0) {
      a[i] = c.a_L;
      b[i] = c.b_L;
    } else {
      const Eigen::Matrix3d R = dyn_.linkRotation(c.link);
      const Eigen::Vector3d x = dyn_.linkPosition(c.link);
      a[i] = x + R * c.a_L;
      b[i] = x + R * c.b_L;
      // Above the plane of the base (links 2 and beyond).
      if (c.link >= 2 && std::min(a[i].z(), b[i].z()) - c.radius < 0.0) return false;
    }
  }
  for (const auto& [i, j] : pairs_)
    if (segmentDistance(a[static_cast<size_t>(i)], b[static_cast<size_t>(i)],
                        a[static_cast<size_t>(j)], b[static_cast<size_t>(j)]) <
        capsules_[static_cast<size_t>(i)].radius + capsules_[static_cast<size_t>(j)].radius +
            margin)
      return false;
  return true;
}

JointVector Planner::randomWaypoint() {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  JointVector q(model_.dof());
  for (int j = 0; j < q.size(); ++j) q[j] = lo_[j] + u(rng_) * (hi_[j] - lo_[j]);
  return q;
}

double Planner::durationFor(const JointVector& qa, const JointVector& qb) const {
  double T = 0.5;
  for (int j = 0; j < qa.size(); ++j) {
    const double d = std::abs(qb[j] - qa[j]);
    const double v = std::isfinite(model_.velocityLimit()[j]) ? model_.velocityLimit()[j] : 1.5;
    T = std::max(T, 1.875 * d / (v * speed_scale_));
    T = std::max(T, std::sqrt(5.7735 * d / (kMaxAcceleration * speed_scale_)));
  }
  return T;
}

bool Planner::pathFree(const JointVector& qa, const JointVector& qb) const {
  for (int i = 1; i <= kPathChecks; ++i) {
    const double s = static_cast<double>(i) / kPathChecks;
    if (!collisionFree(JointVector(qa + s * (qb - qa)))) return false;
  }
  return true;
}

void Planner::extendTo(double t) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  while (segments_.back().t0 + segments_.back().duration < t + 1.0) {
    const Segment& last = segments_.back();
    const double t0 = last.t0 + last.duration;
    const JointVector qa = last.qb;
    JointVector qb = qa;
    bool found = false;
    for (int k = 0; k < kWaypointTries && !found; ++k) {
      qb = randomWaypoint();
      found = collisionFree(qb, kWaypointMargin) && pathFree(qa, qb);
    }
    if (!found) qb = home_;  // the straight line back home is always checked free below
    if (!found && !pathFree(qa, qb)) qb = qa;
    if (--segments_left_in_traj_ < 0) {
      ++traj_;
      segments_left_in_traj_ = static_cast<int>(rng_() % 3);
    }
    segments_.push_back({t0, durationFor(qa, qb), qa, qb, traj_});
    // A short rest at the waypoint.
    const double rest = rest_lo_ + (rest_hi_ - rest_lo_) * u(rng_);
    if (rest > 0.05) segments_.push_back({t0 + segments_.back().duration, rest, qb, qb, traj_});
  }
}

bool Planner::restWithin(double t_from, double t_to, double min_len, double& t0,
                         double& len) const {
  for (const Segment& s : segments_) {
    if (s.t0 < t_from || s.t0 > t_to || s.duration < min_len || s.qa != s.qb) continue;
    t0 = s.t0;
    len = s.duration;
    return true;
  }
  return false;
}

const Planner::Segment& Planner::segmentAt(double t) const {
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                             [](double v, const Segment& s) { return v < s.t0; });
  return it == segments_.begin() ? segments_.front() : *(it - 1);
}

void Planner::desired(double t, JointVector& q, JointVector& dq, JointVector& ddq) const {
  const Segment& s = segmentAt(t);
  const double tau = std::clamp((t - s.t0) / s.duration, 0.0, 1.0);
  double p, dp, ddp;
  minimumJerk(tau, p, dp, ddp);
  const JointVector delta = s.qb - s.qa;
  q = s.qa + p * delta;
  dq = (dp / s.duration) * delta;
  ddq = (ddp / (s.duration * s.duration)) * delta;
}

long long Planner::trajectoryAt(double t) const { return segmentAt(t).traj; }

}  // namespace proprio::sim
