// Each estimator against a known external force: a constant push F at a known point of a known
// link while the arm moves, with the measured torque τ = M q̈ + C q̇ + g − Jᵀ F of exact rigid-body
// dynamics. Every estimator must converge to Jᵀ F.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "proprio/core/error.h"
#include "proprio/core/estimator.h"
#include "support/helpers.h"

namespace proprio {
namespace {

struct PushSequence {
  std::vector<Sample> samples;
  std::vector<JointVector> truth;  // Jᵀ F per sample
  double t_on;
};

// Smooth motion (one sinusoid per joint) with a push switched on at t_on and held.
PushSequence makeSequence(const RobotModel& model, double rate_hz, double duration_s, double t_on,
                          int link, const Eigen::Vector3d& p_L, const Eigen::Vector3d& F_W,
                          bool with_dq, double torque_noise = 0.0, unsigned seed = 1) {
  const int n = model.dof();
  Dynamics dyn(model);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  PushSequence seq;
  seq.t_on = t_on;
  PointJacobian J;
  JointVector q(n), dq(n), ddq(n);
  const long count = static_cast<long>(duration_s * rate_hz);
  for (long i = 0; i < count; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    for (int j = 0; j < n; ++j) {
      const double mid = 0.5 * (model.positionLower()[j] + model.positionUpper()[j]);
      const double a = 0.4, w = 2.0 * M_PI * (0.2 + 0.05 * j);
      q[j] = mid + 0.3 + a * std::sin(w * t + j);
      dq[j] = a * w * std::cos(w * t + j);
      ddq[j] = -a * w * w * std::sin(w * t + j);
    }
    dyn.update(q, dq);
    JointVector tau_ext = JointVector::Zero(n);
    if (t >= t_on) {
      dyn.pointJacobian(link, p_L, J);
      tau_ext = J.transpose() * F_W;
    }
    Sample s = Sample::zeros(n);
    s.t = t;
    s.q = q;
    s.dq = dq;
    s.has_dq = with_dq;
    s.tau = dyn.massMatrix() * ddq + dyn.bias() - tau_ext;
    for (int j = 0; j < n; ++j) s.tau[j] += torque_noise * N(rng);
    s.tau_ext_robot = tau_ext;
    s.has_tau_ext_robot = true;
    seq.samples.push_back(s);
    seq.truth.push_back(tau_ext);
  }
  return seq;
}

// The response each estimator is designed to have to the true external torque x = Jᵀ F: the
// momentum observer is ṙ = K_O (x − r), discretised as the observer integrates (x averaged over
// the step, r held); the direct method sees x through the low-pass it applies to q̈ and to the
// rest of the balance; the pass-through is exact.
class IdealResponse {
 public:
  IdealResponse(EstimatorKind kind, const EstimatorOptions& o)
      : kind_(kind), gain_(o.observer_gain), lp_(o.acceleration_cutoff_hz) {}
  JointVector step(const JointVector& x, double dt) {
    if (y_.size() == 0) {
      y_ = JointVector::Zero(x.size());
      x_prev_ = x;
    }
    switch (kind_) {
      case EstimatorKind::kMomentum:
        y_ += gain_ * dt * (0.5 * (x + x_prev_) - y_);
        break;
      case EstimatorKind::kDirect:
        y_ = lp_.step(x, dt);
        break;
      case EstimatorKind::kRobot:
        y_ = x;
        break;
    }
    x_prev_ = x;
    return y_;
  }

 private:
  EstimatorKind kind_;
  double gain_;
  LowPass lp_;
  JointVector y_, x_prev_;
};

// Largest |τ̂ − ideal response to Jᵀ F| over the samples from t_from on.
double worstError(TorqueEstimator& est, const PushSequence& seq, double t_from) {
  IdealResponse ideal_response(est.kind(), EstimatorOptions{});
  double worst = 0.0;
  JointVector out;
  for (size_t i = 0; i < seq.samples.size(); ++i) {
    const Status st = est.update(seq.samples[i], out);
    const double dt = i > 0 ? seq.samples[i].t - seq.samples[i - 1].t : 0.0;
    const JointVector ideal = ideal_response.step(seq.truth[i], dt);
    if (seq.samples[i].t < t_from) continue;
    EXPECT_EQ(st, Status::kOk);
    worst = std::max(worst, (out - ideal).cwiseAbs().maxCoeff());
  }
  return worst;
}

struct Case {
  const char* robot;
  EstimatorKind kind;
  double rate_hz;
  bool with_dq;
  double settle_s;  // allowed convergence time after the push starts
  double tol_nm;    // allowed error after that against the ideal response, N·m
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.robot << " " << toString(c.kind) << " " << c.rate_hz << " Hz"
      << (c.with_dq ? "" : " (no dq)");
}

class ConvergesToJtF : public ::testing::TestWithParam<Case> {};

TEST_P(ConvergesToJtF, OnAPushDuringMotion) {
  const Case c = GetParam();
  const RobotModel model = RobotModel::load(c.robot);
  const Eigen::Vector3d p_L(0.07, 0.0, 0.1);  // on link 4's surface
  const Eigen::Vector3d F_W(-30.0, 20.0, 10.0);
  const PushSequence seq = makeSequence(model, c.rate_hz, 3.0, 1.0, 4, p_L, F_W, c.with_dq);
  // The push must be large against the tolerance for the check to mean anything.
  ASSERT_GT(seq.truth.back().cwiseAbs().maxCoeff(), 5.0);
  auto est = makeEstimator(c.kind, model);
  // Before the push: no external torque.
  auto before = makeEstimator(c.kind, model);
  JointVector out;
  double worst_before = 0.0;
  for (const Sample& s : seq.samples) {
    const Status st = before->update(s, out);
    if (s.t > 0.3 && s.t < seq.t_on)
      worst_before = std::max(worst_before, out.cwiseAbs().maxCoeff());
    if (s.t >= seq.t_on) break;
    (void)st;
  }
  EXPECT_LT(worst_before, c.tol_nm) << "false external torque in free motion";
  EXPECT_LT(worstError(*est, seq, seq.t_on + c.settle_s), c.tol_nm);
}

INSTANTIATE_TEST_SUITE_P(
    Estimators, ConvergesToJtF,
    ::testing::Values(Case{"iiwa14", EstimatorKind::kMomentum, 1000.0, true, 0.2, 0.02},
                      Case{"iiwa14", EstimatorKind::kMomentum, 100.0, true, 0.3, 0.15},
                      Case{"iiwa14", EstimatorKind::kMomentum, 1000.0, false, 0.3, 0.3},
                      Case{"iiwa14", EstimatorKind::kDirect, 1000.0, true, 0.3, 0.3},
                      Case{"iiwa14", EstimatorKind::kDirect, 1000.0, false, 0.4, 0.5},
                      Case{"iiwa14", EstimatorKind::kRobot, 1000.0, true, 0.0, 1e-12},
                      Case{"panda", EstimatorKind::kMomentum, 1000.0, true, 0.2, 0.02},
                      Case{"panda", EstimatorKind::kDirect, 1000.0, true, 0.3, 0.3}),
    [](const auto& info) {
      return std::string(info.param.robot) + "_" + toString(info.param.kind) + "_" +
             std::to_string(static_cast<int>(info.param.rate_hz)) + "Hz" +
             (info.param.with_dq ? "" : "_no_dq");
    });

// The observer is a first-order filter of the true external torque: after one time constant
// 1/K_O it has covered 1 − 1/e of a step.
TEST(MomentumObserver, RespondsAsAFirstOrderLagWithTimeConstantOneOverGain) {
  const RobotModel model = RobotModel::load("iiwa14");
  EstimatorOptions o;
  o.observer_gain = 20.0;
  const PushSequence seq =
      makeSequence(model, 1000.0, 1.6, 1.0, 5, {0.0, 0.07, 0.1}, {0.0, 0.0, -40.0}, true);
  MomentumObserver obs(model, o);
  JointVector out;
  const double t_check = seq.t_on + 1.0 / o.observer_gain;
  for (size_t i = 0; i < seq.samples.size(); ++i) {
    obs.update(seq.samples[i], out);
    if (std::abs(seq.samples[i].t - t_check) < 0.5e-3) {
      int j = 0;
      seq.truth[i].cwiseAbs().maxCoeff(&j);
      EXPECT_NEAR(out[j] / seq.truth[i][j], 1.0 - std::exp(-1.0), 0.03);
      return;
    }
  }
  FAIL() << "check time not reached";
}

// A gain beyond the sample rate (K·dt = 5 at 1 kHz) and one long gap between samples (0.2 s at
// the default K: K·dt = 8) would make the explicit step multiply r's error by −K·dt: the
// estimate grew without bound (K = 5000 at 1 kHz: non-finite after 0.5 s). Such a step takes r at
// its own end: the estimate stays finite and meets the push's Jᵀ F.
TEST(MomentumObserver, StaysBoundedWhereAStepExceedsOneOverTheGain) {
  const RobotModel model = RobotModel::load("iiwa14");
  const PushSequence seq =
      makeSequence(model, 1000.0, 2.0, 1.0, 4, {0.07, 0.0, 0.1}, {-30.0, 20.0, 10.0}, true);
  const double push = seq.truth.back().cwiseAbs().maxCoeff();
  ASSERT_GT(push, 5.0);
  EstimatorOptions fast;
  fast.observer_gain = 5000.0;
  MomentumObserver high(model, fast), gap(model, {});
  JointVector out;
  double worst_high = 0.0, worst_gap = 0.0;
  for (size_t i = 0; i < seq.samples.size(); ++i) {
    const Sample& s = seq.samples[i];
    high.update(s, out);
    ASSERT_TRUE(out.allFinite()) << "t=" << s.t;
    if (s.t > seq.t_on + 0.01) worst_high = std::max(worst_high, (out - seq.truth[i]).norm());
    if (s.t > 1.3 && s.t < 1.5) continue;  // the gap: 0.2 s without samples
    gap.update(s, out);
    ASSERT_TRUE(out.allFinite()) << "t=" << s.t;
    if (s.t > 1.5) worst_gap = std::max(worst_gap, (out - seq.truth[i]).norm());
  }
  EXPECT_LT(worst_high, 0.05 * push);  // about the direct estimate: no lag, no growth
  EXPECT_LT(worst_gap, 0.5 * push);    // the step over the gap lands near Jᵀ F, then converges
}

TEST(MomentumObserver, NoiseStaysBelowTheIiwaThresholds) {
  const RobotModel model = RobotModel::load("iiwa14");
  // 0.1 N·m torque-sensor noise, no contact: the estimate must stay inside the paper's thresholds.
  const PushSequence seq =
      makeSequence(model, 1000.0, 3.0, 99.0, 1, {0, 0, 0}, {0, 0, 0}, true, 0.1);
  MomentumObserver obs(model, {});
  JointVector out;
  for (const Sample& s : seq.samples) {
    obs.update(s, out);
    for (int j = 0; j < 7; ++j)
      ASSERT_LT(std::abs(out[j]), model.defaults().thresholds[j]) << "t=" << s.t;
  }
}

TEST(RobotEstimate, AppliesTheRobotsSignAndReportsAMissingEstimate) {
  const RobotModel model = RobotModel::load("iiwa14");
  RobotEstimate est(model);
  Sample s = Sample::zeros(7);
  s.tau_ext_robot << 1, 2, 3, 4, 5, 6, 7;
  s.has_tau_ext_robot = true;
  JointVector out;
  EXPECT_EQ(est.update(s, out), Status::kOk);
  EXPECT_TRUE(
      test::nearRel(out, JointVector(model.defaults().robot_estimate_sign * s.tau_ext_robot), 0));
  s.has_tau_ext_robot = false;
  EXPECT_EQ(est.update(s, out), Status::kMissingEstimate);
}

TEST(Estimators, ResetForgetsHistory) {
  const RobotModel model = RobotModel::load("iiwa14");
  const PushSequence seq =
      makeSequence(model, 1000.0, 2.0, 0.5, 3, {0.0, 0.0, 0.1}, {20, 0, 0}, true);
  for (EstimatorKind k : {EstimatorKind::kDirect, EstimatorKind::kMomentum}) {
    auto a = makeEstimator(k, model);
    auto b = makeEstimator(k, model);
    JointVector out_a, out_b;
    for (size_t i = 0; i < 1200; ++i) a->update(seq.samples[i], out_a);
    a->reset();
    for (size_t i = 1200; i < seq.samples.size(); ++i) {
      a->update(seq.samples[i], out_a);
      b->update(seq.samples[i], out_b);
      ASSERT_TRUE(test::nearRel(out_a, out_b, 1e-12)) << toString(k);
    }
  }
}

TEST(Estimators, ParseKnowsTheThreeKindsAndRejectsOthers) {
  EXPECT_EQ(parseEstimatorKind("direct"), EstimatorKind::kDirect);
  EXPECT_EQ(parseEstimatorKind("momentum"), EstimatorKind::kMomentum);
  EXPECT_EQ(parseEstimatorKind("robot"), EstimatorKind::kRobot);
  EXPECT_THROW(parseEstimatorKind("kalman"), Error);
}

}  // namespace
}  // namespace proprio
