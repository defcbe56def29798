// Per-sample cost of the core: dynamics, each estimator, and the whole CollisionMonitor::update,
// on a synthetic iiwa 14 sequence at 1 kHz (one core). Run: build/bin/proprio_bench
#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "proprio/core/dynamics.h"
#include "proprio/core/estimator.h"
#include "proprio/core/monitor.h"
#include "proprio/core/reaction.h"
#include "proprio/learned/learned.h"
#include "proprio/localization/contact_tracker.h"
#include "proprio/localization/localization.h"
#include "proprio/pipeline/pipeline.h"
#include "proprio/sim/synthetic.h"

namespace {

using namespace proprio;

const RobotModel& iiwa() {
  static const RobotModel m = RobotModel::load("iiwa14");
  return m;
}

const Recording& sequence() {
  static const Recording r = [] {
    SyntheticOptions o;
    o.duration_s = 20.0;
    o.push_interval_s = 2.0;
    return makeSyntheticRecording(iiwa(), "iiwa14", o);
  }();
  return r;
}

void BM_DynamicsUpdate(benchmark::State& state) {
  Dynamics dyn(iiwa());
  const auto& s = sequence().samples;
  size_t i = 0;
  for (auto _ : state) {
    dyn.update(s[i].q, s[i].dq);
    benchmark::DoNotOptimize(dyn.bias().data());
    i = (i + 1) % s.size();
  }
}
BENCHMARK(BM_DynamicsUpdate);

// The reference the dynamics are measured against, in the same run: one MuJoCo pass of
// kinematics, M(q) (dense) and C q̇ + g on the same model, as Dynamics called before it had its
// own recursive algorithms.
void BM_MujocoDynamicsPass(benchmark::State& state) {
  const mjModel* m = iiwa().mj();
  mjData* d = mj_makeData(m);
  std::vector<mjtNum> dense(static_cast<size_t>(m->nv * m->nv)), rne(static_cast<size_t>(m->nv));
  const auto& s = sequence().samples;
  size_t i = 0;
  for (auto _ : state) {
    for (int j = 0; j < m->nv; ++j) {
      d->qpos[m->jnt_qposadr[j]] = s[i].q[j];
      d->qvel[j] = s[i].dq[j];
    }
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_fullM(m, dense.data(), d->qM);
    mj_comVel(m, d);
    mj_rne(m, d, 0, rne.data());
    benchmark::DoNotOptimize(rne.data());
    benchmark::DoNotOptimize(dense.data());
    i = (i + 1) % s.size();
  }
  mj_deleteData(d);
}
BENCHMARK(BM_MujocoDynamicsPass);

void BM_PointJacobian(benchmark::State& state) {
  Dynamics dyn(iiwa());
  dyn.updateKinematics(sequence().samples[100].q);
  PointJacobian J;
  const Eigen::Vector3d p(0.05, 0.02, 0.1);
  for (auto _ : state) {
    dyn.pointJacobian(5, p, J);
    benchmark::DoNotOptimize(J.data());
  }
}
BENCHMARK(BM_PointJacobian);

void BM_Estimator(benchmark::State& state) {
  const auto kind = static_cast<EstimatorKind>(state.range(0));
  auto est = makeEstimator(kind, iiwa());
  const auto& s = sequence().samples;
  JointVector out;
  size_t i = 0;
  for (auto _ : state) {
    est->update(s[i], out);
    benchmark::DoNotOptimize(out.data());
    if (++i == s.size()) {
      i = 0;
      est->reset();
    }
  }
  state.SetLabel(toString(kind));
}
BENCHMARK(BM_Estimator)
    ->Arg(static_cast<int>(EstimatorKind::kDirect))
    ->Arg(static_cast<int>(EstimatorKind::kMomentum))
    ->Arg(static_cast<int>(EstimatorKind::kRobot));

// range(0): the estimator; range(1) = 1: with a model-error calibration (every parameter set),
// 2: with adaptive thresholds.
void BM_MonitorUpdate(benchmark::State& state) {
  MonitorOptions o;
  o.estimator = static_cast<EstimatorKind>(state.range(0));
  o.detector.adaptive.enabled = state.range(1) == 2;
  if (state.range(1) == 1) {
    o.calibration.robot = iiwa().name();
    o.calibration.joints = iiwa().dof();
    o.calibration.estimator = toString(o.estimator);
    o.calibration.parameters =
        Eigen::VectorXd::Constant(Calibration::parameterCount(iiwa().dof()), 0.01);
  }
  CollisionMonitor mon(iiwa(), o);
  const auto& s = sequence().samples;
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(mon.update(s[i]).tau_ext.data());
    if (++i == s.size()) {
      i = 0;
      mon.reset();
    }
  }
  state.SetLabel(std::string(toString(o.estimator)) + (state.range(1) == 1   ? ", calibrated"
                                                       : state.range(1) == 2 ? ", adaptive"
                                                                             : ""));
}
BENCHMARK(BM_MonitorUpdate)
    ->Args({static_cast<int>(EstimatorKind::kDirect), 0})
    ->Args({static_cast<int>(EstimatorKind::kMomentum), 0})
    ->Args({static_cast<int>(EstimatorKind::kRobot), 0})
    ->Args({static_cast<int>(EstimatorKind::kMomentum), 1})
    ->Args({static_cast<int>(EstimatorKind::kRobot), 1})
    ->Args({static_cast<int>(EstimatorKind::kMomentum), 2})
    ->Args({static_cast<int>(EstimatorKind::kRobot), 2});

// One CollisionPipeline::update (momentum observer, fixed thresholds) over the synthetic
// sequence, whose pushes the localizer estimates at start, every 50 ms and at the end: range 0
// the monitor alone through the pipeline (localization off), 1 with the surface localizer, 2
// with the localizer and a reflex reaction, 3 with the contact tracker (method track: every
// sample of a push into its posterior, its estimates every 50 ms). Beside BM_MonitorUpdate,
// what the chain adds.
void BM_PipelineUpdate(benchmark::State& state) {
  PipelineOptions o;
  o.localization = state.range(0) == 0 ? PipelineLocalization::kOff : PipelineLocalization::kOn;
  o.react = state.range(0) == 2;
  o.reaction.strategy = ReactionStrategy::kReflex;
  if (state.range(0) == 3) o.localizer.method = LocalizationMethod::kTrack;
  CollisionPipeline pipeline(iiwa(), o);
  const auto& s = sequence().samples;
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(pipeline.update(s[i]).monitor);
    if (++i == s.size()) {
      i = 0;
      pipeline.reset();
    }
  }
  state.SetLabel(state.range(0) == 0   ? "monitor only"
                 : state.range(0) == 1 ? "with the surface localizer"
                 : state.range(0) == 2 ? "with the localizer and a reflex"
                                       : "with the contact tracker");
}
BENCHMARK(BM_PipelineUpdate)->Arg(0)->Arg(1)->Arg(2)->Arg(3);

// One Reaction::update after the monitor's, over a cycle of 1000 samples with a 300-sample
// collision (started, ongoing, ended, held, recovering), for each strategy.
void BM_ReactionUpdate(benchmark::State& state) {
  ReactionOptions ro;
  ro.strategy = static_cast<ReactionStrategy>(state.range(0));
  Reaction reaction(iiwa(), ro);
  const auto& s = sequence().samples;
  MonitorOutput out;
  out.tau_ext = JointVector::Constant(iiwa().dof(), 3.0);
  size_t i = 0;
  for (auto _ : state) {
    const size_t phase = i % 1000;
    out.detection.in_collision = phase < 300;
    out.detection.transition = phase == 0     ? Transition::kStarted
                               : phase == 300 ? Transition::kEnded
                                              : Transition::kNone;
    benchmark::DoNotOptimize(reaction.update(s[i % s.size()], out).blend);
    ++i;
  }
  state.SetLabel(toString(ro.strategy));
}
BENCHMARK(BM_ReactionUpdate)
    ->Arg(static_cast<int>(ReactionStrategy::kStop))
    ->Arg(static_cast<int>(ReactionStrategy::kReflex))
    ->Arg(static_cast<int>(ReactionStrategy::kCompliance))
    ->Arg(static_cast<int>(ReactionStrategy::kAdmittance));

}  // namespace

namespace {

// Localization of a push on link 5 of the iiwa 14 (a point of its collision surface, 50 N normal
// force), from one external-torque vector.
struct PushFixture {
  proprio::JointVector q, tau;
  PushFixture() {
    using namespace proprio;
    Dynamics dyn(iiwa());
    q = JointVector::Zero(7);
    q << 0.3, 0.6, -0.2, -1.1, 0.4, 0.8, 0.1;
    dyn.updateKinematics(q);
    PointJacobian J;
    const Eigen::Vector3d p_L(0.075, 0.0, 0.1), n_L(1.0, 0.0, 0.0);  // link 5's capsule side
    const Eigen::Vector3d p = dyn.linkPosition(5) + dyn.linkRotation(5) * p_L;
    dyn.pointJacobianWorld(5, p, J);
    tau = J.transpose() * (-50.0 * (dyn.linkRotation(5) * n_L));
  }
};

// The shipped learned models after the monitor, per sample: features, the learned detector
// (range 0: svm, 1: dtree, 2: mlp when the set holds it), its events, the event classes.
void BM_LearnedUpdate(benchmark::State& state) {
  static const char* names[] = {"svm", "dtree", "mlp"};
  const std::string dir = LearnedModels::defaultDirectory(iiwa());
  if (dir.empty()) {
    state.SkipWithError("no shipped models (scripts/train-default-models.sh)");
    return;
  }
  LearnedOptions lo;
  lo.detector = names[state.range(0)];
  std::unique_ptr<LearnedModels> learned;
  try {
    learned = std::make_unique<LearnedModels>(iiwa(), dir, lo);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  CollisionMonitor mon(iiwa());
  const auto& s = sequence().samples;
  std::vector<MonitorOutput> outs;
  for (const Sample& x : s) outs.push_back(mon.update(x));
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(learned->update(s[i], outs[i]).contact);
    if (++i == s.size()) {
      i = 0;
      learned->reset();
    }
  }
  state.SetLabel(lo.detector);
}
BENCHMARK(BM_LearnedUpdate)->Arg(0)->Unit(benchmark::kMicrosecond);

void BM_LocalizePaper(benchmark::State& state) {
  static const PushFixture f;
  proprio::PaperLocalizer loc(iiwa());
  for (auto _ : state) benchmark::DoNotOptimize(loc.estimate(f.q, f.tau).point.data());
}
BENCHMARK(BM_LocalizePaper)->Unit(benchmark::kMicrosecond);

void BM_LocalizeSurface(benchmark::State& state) {
  static const PushFixture f;
  proprio::SurfaceLocalizer loc(iiwa());
  for (auto _ : state) benchmark::DoNotOptimize(loc.estimate(f.q, f.tau).point.data());
}
BENCHMARK(BM_LocalizeSurface)->Unit(benchmark::kMicrosecond);

void BM_LocalizeSurfaceWarm(benchmark::State& state) {
  static const PushFixture f;
  proprio::SurfaceLocalizer loc(iiwa());
  const proprio::ContactEstimate previous = loc.estimate(f.q, f.tau);
  for (auto _ : state) benchmark::DoNotOptimize(loc.estimate(f.q, f.tau, &previous).point.data());
}
BENCHMARK(BM_LocalizeSurfaceWarm)->Unit(benchmark::kMicrosecond);

// The surface method with a normal force only (the model before the friction cone).
void BM_LocalizeSurfaceNormal(benchmark::State& state) {
  static const PushFixture f;
  proprio::LocalizerOptions o;
  o.surface.friction = 0.0;
  proprio::SurfaceLocalizer loc(iiwa(), o);
  for (auto _ : state) benchmark::DoNotOptimize(loc.estimate(f.q, f.tau).point.data());
}
BENCHMARK(BM_LocalizeSurfaceNormal)->Unit(benchmark::kMicrosecond);

// The contact tracker's update, per sample, on a person's touch: a held pose, a point on link 5
// fixed on the link, 30 N whose direction wanders 20° about the inward normal over 2 s, with
// 0.1 N·m of white noise; start() every 2 s (the onset's samples included). Range 0: iiwa 14,
// 1: Panda. Counters: the median, p99 and largest time of one update, µs; and the largest over
// the contact's samples of each sample's least time over the repetitions of the contact
// (max_repeatable_us: the work's own largest, without what else the machine did then).
void BM_TrackerUpdate(benchmark::State& state) {
  const RobotModel model = RobotModel::load(state.range(0) == 0 ? "iiwa14" : "panda");
  const int dof = model.dof();
  Dynamics dyn(model);
  JointVector q = JointVector::Zero(dof);
  const double pose[7] = {0.3, 0.6, -0.2, -1.1, 0.4, 0.8, 0.1};
  for (int j = 0; j < dof; ++j) q[j] = pose[j];
  dyn.updateKinematics(q);
  const Eigen::Matrix3d R = dyn.linkRotation(5);
  const Eigen::Vector3d p = dyn.linkPosition(5) + R * Eigen::Vector3d(0.075, 0.0, 0.1);
  const Eigen::Vector3d inward = -(R * Eigen::Vector3d::UnitX());
  const Eigen::Vector3d u = R * Eigen::Vector3d::UnitY(), v = R * Eigen::Vector3d::UnitZ();
  PointJacobian J;
  dyn.pointJacobianWorld(5, p, J);
  constexpr int kContact = 2000;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<JointVector> taus;
  for (int i = 0; i < kContact; ++i) {
    const double a = 0.35 * std::sin(2.0 * M_PI * i / 1300.0),
                 b = 0.35 * std::cos(2.0 * M_PI * i / 900.0);
    JointVector tau = J.transpose() * (30.0 * (inward + a * u + b * v).normalized());
    for (int j = 0; j < dof; ++j) tau[j] += noise(rng);
    taus.push_back(tau);
  }
  ContactTracker tracker(model);
  tracker.setJointNoise(JointVector::Constant(dof, 0.1));
  std::vector<double> us;
  us.reserve(1 << 20);
  std::vector<double> least(kContact, 1e300);
  std::vector<int> seen(kContact, 0);
  int i = 0;
  tracker.start(1000.0);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(tracker.update(q, taus[static_cast<size_t>(i)]));
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    state.SetIterationTime(dt);
    if (us.size() < us.capacity()) us.push_back(1e6 * dt);
    least[static_cast<size_t>(i)] = std::min(least[static_cast<size_t>(i)], 1e6 * dt);
    ++seen[static_cast<size_t>(i)];
    if (++i == kContact) {
      i = 0;
      tracker.start(1000.0);
    }
  }
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  state.counters["median_us"] = us[us.size() / 2];
  state.counters["p99_us"] = us[std::min(us.size() - 1, us.size() * 99 / 100)];
  state.counters["max_us"] = us.back();
  double repeatable = 0.0;
  for (size_t k = 0; k < least.size(); ++k)
    if (seen[k] >= 2) repeatable = std::max(repeatable, least[k]);
  state.counters["max_repeatable_us"] = repeatable;
  state.SetLabel(model.name());
}
BENCHMARK(BM_TrackerUpdate)->Arg(0)->Arg(1)->UseManualTime()->Unit(benchmark::kMicrosecond);

}  // namespace
