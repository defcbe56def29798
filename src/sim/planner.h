// Random smooth point-to-point joint trajectories inside the limits and free of self-collision:
// minimum-jerk segments between random waypoints, with short rests, grouped into trajectories.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "proprio/dynamics.h"
#include "sim/geometry.h"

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
};

}  // namespace proprio::sim
