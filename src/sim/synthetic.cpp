#include "proprio/sim/synthetic.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include "core/util/option_check.h"
#include "proprio/core/dynamics.h"
#include "proprio/core/error.h"
#include "proprio/core/filters.h"
#include "proprio/core/skeleton.h"

namespace proprio {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr int kHarmonics = 3;
constexpr double kRampS = 0.05;          // force ramp-in and ramp-out, s
constexpr double kSurfaceRadius = 0.07;  // pushes land this far from the skeleton line, m
constexpr double kFriction = 0.4;        // tangential part of the force, at most this fraction

struct Push {
  double t0, t1;
  int link;
  Eigen::Vector3d p_L;  // point in link frame
  Eigen::Vector3d u_L;  // force direction in link frame (unit)
  double magnitude;
  int event;
  double forceAt(double t) const {
    if (t < t0 || t > t1) return 0.0;
    const double rise = std::min(1.0, (t - t0) / kRampS), fall = std::min(1.0, (t1 - t) / kRampS);
    const double w = std::min(rise, fall);
    return magnitude * 0.5 * (1.0 - std::cos(std::numbers::pi * w));
  }
};

Eigen::Vector3d anyPerpendicular(const Eigen::Vector3d& a) {
  const Eigen::Vector3d t =
      std::abs(a.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return a.cross(t).normalized();
}

using Rng = std::mt19937_64;

// Joint motion: a centre inside the range plus three sinusoids, slowed down to stay well
// inside the velocity limits.
struct Motion {
  std::vector<double> centre, amp;
  std::vector<std::array<double, kHarmonics>> freq, phase, weight;

  Motion(const RobotModel& model, const SyntheticOptions& o, Rng& rng) {
    std::uniform_real_distribution<double> U(0.0, 1.0);
    const int n = model.dof();
    centre.resize(static_cast<size_t>(n));
    amp.resize(static_cast<size_t>(n));
    freq.resize(static_cast<size_t>(n));
    phase.resize(static_cast<size_t>(n));
    weight.resize(static_cast<size_t>(n));
    for (int j = 0; j < n; ++j) {
      const double lo = std::isfinite(model.positionLower()[j]) ? model.positionLower()[j] : -2.0;
      const double hi = std::isfinite(model.positionUpper()[j]) ? model.positionUpper()[j] : 2.0;
      const double half = 0.5 * (hi - lo);
      centre[j] = 0.5 * (lo + hi) + (U(rng) - 0.5) * 0.6 * half;
      double a = o.amplitude * half;
      a = std::min(a, 0.85 * (half - std::abs(centre[j] - 0.5 * (lo + hi))));
      double speed = 0.0;
      for (int h = 0; h < kHarmonics; ++h) {
        freq[j][h] = o.frequency_hz * (0.5 + U(rng)) * (h + 1);
        phase[j][h] = kTwoPi * U(rng);
        weight[j][h] = 1.0 / (h + 1);
        speed += a * weight[j][h] * kTwoPi * freq[j][h];
      }
      const double vmax = std::isfinite(model.velocityLimit()[j]) ? model.velocityLimit()[j] : 1.5;
      if (speed > 0.4 * vmax) a *= 0.4 * vmax / speed;
      amp[j] = a;
    }
  }

  void at(double t, JointVector& q, JointVector& dq, JointVector& ddq) const {
    for (size_t j = 0; j < centre.size(); ++j) {
      double qj = centre[j], vj = 0, aj = 0;
      for (int h = 0; h < kHarmonics; ++h) {
        const double w = kTwoPi * freq[j][h], s = std::sin(w * t + phase[j][h]),
                     c = std::cos(w * t + phase[j][h]);
        qj += amp[j] * weight[j][h] * s;
        vj += amp[j] * weight[j][h] * w * c;
        aj -= amp[j] * weight[j][h] * w * w * s;
      }
      const int k = static_cast<int>(j);
      q[k] = qj;
      dq[k] = vj;
      ddq[k] = aj;
    }
  }
};

// Link k's segment, in link k's frame, for placing pushes (measured at q = 0).
std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> linkSegments(const RobotModel& model,
                                                                      Dynamics& dyn) {
  const int n = model.dof();
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> seg_L(static_cast<size_t>(n + 1));
  JointVector q0 = JointVector::Zero(n);
  dyn.updateKinematics(q0);
  for (int k = 1; k <= n; ++k) {
    const Eigen::Matrix3d R = dyn.linkRotation(k);
    const Eigen::Vector3d x = dyn.linkPosition(k);
    const Eigen::Vector3d a = dyn.jointOrigin(k);
    const Eigen::Vector3d b = k < n ? dyn.jointOrigin(k + 1) : dyn.flange();
    seg_L[static_cast<size_t>(k)] = {R.transpose() * (a - x), R.transpose() * (b - x)};
  }
  return seg_L;
}

// The pushes: one after another with random gaps, each on one of `links` at a point near its
// segment, pushing inward with some friction.
std::vector<Push> drawPushes(const SyntheticOptions& o, const std::vector<int>& links,
                             const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& seg_L,
                             Rng& rng) {
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<Push> pushes;
  double t = 1.0 + U(rng) * o.push_interval_s;
  int next_event = 1;
  while (t < o.duration_s - 0.5) {
    Push p;
    p.t0 = t;
    p.t1 = std::min(t + 0.2 + 2.3 * U(rng), o.duration_s - 0.3);
    p.link = links[static_cast<size_t>(U(rng) * static_cast<double>(links.size())) % links.size()];
    const auto& [a, b] = seg_L[static_cast<size_t>(p.link)];
    Eigen::Vector3d axis = b - a;
    if (axis.norm() < 1e-6) axis = Eigen::Vector3d::UnitZ();  // a zero-length segment
    axis.normalize();
    const Eigen::Vector3d e1 = anyPerpendicular(axis), e2 = axis.cross(e1);
    const double ang = kTwoPi * U(rng);
    const Eigen::Vector3d radial = std::cos(ang) * e1 + std::sin(ang) * e2;
    const Eigen::Vector3d on_line = a + (0.15 + 0.8 * U(rng)) * (b - a);
    p.p_L = on_line + kSurfaceRadius * radial;
    const Eigen::Vector3d tangential =
        (std::cos(kTwoPi * U(rng)) * axis + std::sin(kTwoPi * U(rng)) * radial.cross(axis))
            .normalized();
    p.u_L = (-radial + kFriction * U(rng) * tangential).normalized();
    p.magnitude = o.force_min_n + (o.force_max_n - o.force_min_n) * U(rng);
    p.event = next_event++;
    pushes.push_back(p);
    t = p.t1 + o.push_interval_s * (0.5 + U(rng));
  }
  return pushes;
}

RecordingMeta syntheticMeta(int n, const std::string& robot_name, const SyntheticOptions& o) {
  RecordingMeta meta;
  meta.robot = robot_name;
  meta.joints = n;
  meta.rate_hz = o.rate_hz;
  meta.source = "simulation";
  meta.scenario = "synthetic_pushes";
  meta.seed = static_cast<long long>(o.seed);
  meta.labelled = true;
  meta.notes =
      "proprio built-in synthetic sequence: inverse dynamics of smooth random motion "
      "with pushes of known force at known points; no contact physics.";
  return meta;
}

// The push on at t (if any) as its external torque and ground truth, at dyn's kinematics.
TruthSample pushAt(const Push& p, double t, Dynamics& dyn, const Skeleton& skel, PointJacobian& J,
                   JointVector& tau_ext) {
  TruthSample ts;
  const double f = p.forceAt(t);
  if (!(f > 0.0)) return ts;
  const Eigen::Matrix3d R = dyn.linkRotation(p.link);
  const Eigen::Vector3d p_W = dyn.linkPosition(p.link) + R * p.p_L;
  const Eigen::Vector3d F_W = f * (R * p.u_L);
  dyn.pointJacobianWorld(p.link, p_W, J);
  tau_ext = J.transpose() * F_W;
  ts.contact = true;
  ts.n_contacts = 1;
  ts.link = p.link;
  ts.has_point = ts.has_force = ts.has_s = true;
  ts.point = p_W;
  ts.force = F_W;
  ts.s = skel.sOfPoint(dyn, p.link, p_W);
  ts.event = p.event;
  return ts;
}

}  // namespace

void checkOptions(const SyntheticOptions& o) {
  const char* const who = "synthetic";
  detail::requireIn(who, "duration_s", o.duration_s, 0.0, 1e6, true);
  detail::requireIn(who, "rate_hz", o.rate_hz, 1.0, 1e5);
  detail::requirePositive(who, "push_interval_s", o.push_interval_s);
  detail::requireIn(who, "force_min_n", o.force_min_n, 0.0, 1e4, true);
  detail::requireIn(who, "force_max_n", o.force_max_n, o.force_min_n, 1e4);
  detail::requireIn(who, "torque_noise", o.torque_noise, 0.0, 1e3);
  detail::requireNonNegative(who, "position_noise", o.position_noise);
  detail::requireNonNegative(who, "amplitude", o.amplitude);
  detail::requireNonNegative(who, "frequency_hz", o.frequency_hz);
}

Recording makeSyntheticRecording(const RobotModel& model, const std::string& robot_name,
                                 const SyntheticOptions& o) {
  checkOptions(o);
  const int n = model.dof();
  Rng rng(o.seed);
  std::normal_distribution<double> N(0.0, 1.0);
  const Motion motion(model, o, rng);
  std::vector<int> links = o.links;
  if (links.empty())
    for (int k = 1; k <= n; ++k) links.push_back(k);
  for (int k : links)
    if (k < 1 || k > n)
      throw Error("synthetic: link " + std::to_string(k) + " out of 1.." + std::to_string(n));
  Dynamics dyn(model);
  const Skeleton skel(model);
  const std::vector<Push> pushes = drawPushes(o, links, linkSegments(model, dyn), rng);

  Recording rec;
  rec.meta = syntheticMeta(n, robot_name, o);
  const long count = static_cast<long>(std::floor(o.duration_s * o.rate_hz));
  rec.samples.reserve(static_cast<size_t>(count));
  rec.traj.reserve(static_cast<size_t>(count));
  rec.truth.reserve(static_cast<size_t>(count));
  JointVector q(n), dq(n), ddq(n), tau_ext(n);
  PointJacobian J;
  LowPass robot_filter(20.0);
  size_t active = 0;
  for (long i = 0; i < count; ++i) {
    const double ti = static_cast<double>(i) / o.rate_hz;
    motion.at(ti, q, dq, ddq);
    dyn.update(q, dq);
    tau_ext.setZero();
    while (active < pushes.size() && pushes[active].t1 < ti) ++active;
    const TruthSample ts =
        active < pushes.size() ? pushAt(pushes[active], ti, dyn, skel, J, tau_ext) : TruthSample{};
    Sample s = Sample::zeros(n);
    s.t = ti;
    s.tau = dyn.massMatrix() * ddq + dyn.bias() - tau_ext;
    for (int j = 0; j < n; ++j) {
      s.tau[j] += o.torque_noise * N(rng);
      s.q[j] = q[j] + o.position_noise * N(rng);
      s.dq[j] = dq[j] + 20.0 * o.position_noise * N(rng);
    }
    s.has_dq = o.with_velocity;
    s.tau_ext_robot = robot_filter.step(tau_ext, 1.0 / o.rate_hz);
    for (int j = 0; j < n; ++j) s.tau_ext_robot[j] += 0.5 * o.torque_noise * N(rng);
    s.has_tau_ext_robot = true;
    rec.samples.push_back(s);
    rec.traj.push_back(1 + static_cast<long long>(ti / 20.0));
    rec.truth.push_back(ts);
  }
  return rec;
}

}  // namespace proprio
