// Random smooth point-to-point joint trajectories inside the limits and free of self-collision:
// minimum-jerk segments between random waypoints, with short rests, grouped into trajectories.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "core/model/geometry.h"
#include "proprio/core/dynamics.h"

namespace proprio::sim {

class Planner {
 public:
  Planner(const RobotModel& model, std::uint64_t seed, double speed_scale, long long first_traj);

  /// Plans segments until the plan covers time t.
  void extendTo(double t);
  /// Desired position, velocity and acceleration at t (which extendTo must have covered).
  void desired(double t, JointVector& q, JointVector& dq, JointVector& ddq) const;
  long long trajectoryAt(double t) const;
  const JointVector& home() const { return home_; }

  /// Rests at the waypoints last U(lo, hi) s (default U(0, 0.5); shorter than 0.05 s: none).
  void setRests(double lo, double hi) {
    rest_lo_ = lo;
    rest_hi_ = hi;
  }
  /// The first rest (the arm holding a pose) that starts in [t_from, t_to] and lasts at least
  /// min_len s, from the segments planned so far.
  /// @param[out] t0 its start, s
  /// @param[out] len its duration, s
  /// @return false when none is planned
  bool restWithin(double t_from, double t_to, double min_len, double& t0, double& len) const;

  /// Whether q keeps every pair of non-adjacent links apart by `margin` and every link above
  /// the base plane (capsule pairs that touch at the home pose are left out as by design).
  bool collisionFree(const JointVector& q, double margin = 0.02) const;

 private:
  struct Segment {
    double t0, duration;
    JointVector qa, qb;
    long long traj;
  };
  const Segment& segmentAt(double t) const;
  JointVector randomWaypoint();
  double durationFor(const JointVector& qa, const JointVector& qb) const;
  bool pathFree(const JointVector& qa, const JointVector& qb) const;

  const RobotModel& model_;
  mutable Dynamics dyn_;
  std::vector<Capsule> capsules_;
  std::vector<std::pair<int, int>> pairs_;  // capsule index pairs to check
  std::mt19937_64 rng_;
  double speed_scale_;
  JointVector home_, lo_, hi_;
  std::vector<Segment> segments_;
  long long traj_ = 1;
  int segments_left_in_traj_ = 0;
  double rest_lo_ = 0.0, rest_hi_ = 0.5;
};

}  // namespace proprio::sim
