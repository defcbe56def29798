// The model-error calibration against physics: its regressor against MuJoCo's dynamics, its fit
// against a simulated robot whose model error (and payload) is known, its corrected estimate
// against the simulator's contact forces; its file and its errors.
#include "proprio/core/calibration.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "proprio/core/error.h"
#include "proprio/core/monitor.h"
#include "proprio/core/offline.h"
#include "proprio/sim/simulator.h"
#include "proprio/train/calibration_fit.h"
#include "support/helpers.h"

namespace proprio {
namespace {
namespace fs = std::filesystem;

const RobotModel& iiwa() {
  static const RobotModel m = RobotModel::load("iiwa14");
  return m;
}

// With the nominal model's own inertial parameters, the regressor gives the nominal momentum
// M(q) q̇ and gravity g(q) that MuJoCo computes: the linear parametrisation is right (masses,
// first moments, inertias about the link origins, welded bodies included).
TEST(CalibrationModel, RegressorWithNominalParametersIsMuJoCosDynamics) {
  for (const char* robot : {"iiwa14", "panda"}) {
    const RobotModel model = RobotModel::load(robot);
    const int n = model.dof();
    CalibrationModel cm(model);
    const Eigen::VectorXd theta = cm.nominalParameters();
    Dynamics dyn(model);
    std::mt19937_64 rng(3);
    const int P = Calibration::parameterCount(n);
    Eigen::MatrixXd A(n, P), B(n, P);
    for (int trial = 0; trial < 20; ++trial) {
      JointVector q, dq, g;
      test::randomState(model, rng, q, dq);
      dyn.update(q, dq);
      dyn.gravity(g);
      const JointVector p = dyn.massMatrix() * dq;
      cm.regressor(q, dq, A, B);
      EXPECT_TRUE(test::nearRel(JointVector(A * theta), p, 1e-9)) << robot;
      EXPECT_TRUE(test::nearRel(JointVector(-B * theta), g, 1e-9)) << robot;
    }
  }
}

class CalibrationFit : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("proprio_calib_" + std::to_string(::getpid()));
    SimulationOptions o;
    o.output_rate_hz = 200.0;
    o.payload_kg = 1.5;  // a tool the model does not know, besides the 3 % / 3 mm model error
    o.robot_seed = 11;
    o.scenario = "free";
    o.duration_s = 90.0;
    o.seed = 21;
    free_ = (root_ / "free").string();
    simulate(iiwa(), "iiwa14", o).save(free_);
    o.scenario = "static_load";
    o.duration_s = 60.0;
    o.seed = 22;
    load_ = (root_ / "static_load").string();
    simulate(iiwa(), "iiwa14", o).save(load_);
    o.scenario = "mixed";
    o.duration_s = 90.0;
    o.seed = 23;
    mixed_ = (root_ / "mixed").string();
    simulate(iiwa(), "iiwa14", o).save(mixed_);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path root_;
  static std::string free_, load_, mixed_;
};
fs::path CalibrationFit::root_;
std::string CalibrationFit::free_, CalibrationFit::load_, CalibrationFit::mixed_;

TEST_F(CalibrationFit, RemovesThePayloadAndModelErrorOnHeldOutMotion) {
  OfflineOptions oo;
  CalibrationOptions co;
  co.holdout_share = 0.3;
  const Calibration c = fitCalibration(iiwa(), {free_}, oo, co);
  ASSERT_FALSE(c.empty());
  ASSERT_GT(c.holdout_samples, 1000);
  EXPECT_EQ(c.estimator, "momentum");
  // The 1.5 kg at the flange loads joints 2, 4 and 6 by several N·m; corrected, what is left
  // on held-out trajectories is the sensor noise through the observer.
  for (int j : {1, 3, 5}) {
    EXPECT_GT(c.holdout_rms_before[j], 0.5) << "joint " << j + 1;
    EXPECT_LT(c.holdout_rms_after[j], 0.15 * c.holdout_rms_before[j]) << "joint " << j + 1;
  }
  // Joint 1 (vertical axis) feels no gravity: its error is inertial and noise, and 90 s of
  // motion pin its inertial corrections down only loosely (measured: 0.257 → 0.269 N·m).
  for (int j = 0; j < iiwa().dof(); ++j)
    EXPECT_LE(c.holdout_rms_after[j], 1.1 * c.holdout_rms_before[j]) << "joint " << j + 1;
}

// The corrected estimate against the simulator's own contact forces: during the steady pushes
// of static_load, τ_ext is Σ J(p)ᵀ F of the labelled contact; the calibration (fitted on the
// free motion only) brings the estimate much closer to it.
TEST_F(CalibrationFit, CorrectedEstimateMatchesTheSimulatorsContactForce) {
  OfflineOptions oo;
  oo.keep_tau_ext = true;
  const Calibration c = fitCalibration(iiwa(), {free_}, oo);
  const Recording rec = Recording::load(load_);
  const OfflineResult raw = runOffline(iiwa(), rec, oo);
  OfflineOptions with = oo;
  with.monitor.calibration = c;
  const OfflineResult cal = runOffline(iiwa(), rec, with);
  Dynamics dyn(iiwa());
  PointJacobian J;
  double err_raw = 0.0, err_cal = 0.0;
  long used = 0;
  for (size_t i = 0; i < rec.samples.size(); ++i) {
    const TruthSample& t = rec.truth[i];
    if (!t.contact || !t.has_force || !t.has_point || t.n_contacts != 1) continue;
    dyn.updateKinematics(rec.samples[i].q);
    dyn.pointJacobianWorld(t.link, t.point, J);
    const JointVector truth = J.transpose() * t.force;
    err_raw += (raw.tau_ext[i] - truth).squaredNorm();
    err_cal += (cal.tau_ext[i] - truth).squaredNorm();
    ++used;
  }
  ASSERT_GT(used, 500);
  const double rms_raw = std::sqrt(err_raw / used), rms_cal = std::sqrt(err_cal / used);
  EXPECT_LT(rms_cal, 0.5 * rms_raw)
      << "RMS error of tau_ext: " << rms_cal << " against " << rms_raw << " N*m uncorrected";
}

TEST_F(CalibrationFit, UnlabelledDataIsTrimmedOfItsContacts) {
  // A recording of collisions with its labels removed: the fit must not take the contacts for
  // model error. Trimming keeps most of them out.
  Recording rec = Recording::load(mixed_);
  rec.meta.labelled = false;
  rec.truth.clear();
  const std::string dir = (root_ / "unlabelled").string();
  rec.save(dir);
  OfflineOptions oo;
  oo.keep_tau_ext = true;
  const Calibration clean = fitCalibration(iiwa(), {free_}, oo);
  const Calibration trimmed = fitCalibration(iiwa(), {dir}, oo);
  CalibrationOptions none;
  none.trim_rounds = 0;
  const Calibration untrimmed = fitCalibration(iiwa(), {dir}, oo, none);
  // Judge each by the held-out free motion it never saw: the corrected residual there.
  auto residual = [&](const Calibration& c) {
    OfflineOptions with = oo;
    with.monitor.calibration = c;
    const Recording free = Recording::load(free_);
    const OfflineResult r = runOffline(iiwa(), free, with);
    double sum = 0.0;
    long count = 0;
    for (size_t i = 200; i < r.tau_ext.size(); ++i) {
      sum += r.tau_ext[i].squaredNorm();
      ++count;
    }
    return std::sqrt(sum / count);
  };
  const double r_clean = residual(clean), r_trim = residual(trimmed), r_raw = residual(untrimmed);
  // Measured (N·m): no calibration 9.1, fitted on free motion 0.52 (the same with the mixed
  // recording's labels), unlabelled and trimmed 2.8, unlabelled untrimmed 10.2. Trimming keeps
  // most contacts out; weak long ones stay indistinguishable from model error.
  const double r_none = residual(Calibration{});
  EXPECT_LT(r_trim, 0.4 * r_none) << "trimmed " << r_trim << ", uncorrected " << r_none;
  EXPECT_LT(r_trim, r_raw) << "trimmed " << r_trim << ", untrimmed " << r_raw;
  EXPECT_LT(r_clean, r_trim) << "trimmed " << r_trim << ", clean " << r_clean;
}

// Several recordings per worker thread (each starts afresh, as the monitor does at a new
// recording): a finite fit that still removes the payload's error on the free motion.
TEST_F(CalibrationFit, SeveralRecordingsAtOnce) {
  OfflineOptions oo;
  const Calibration c = fitCalibration(iiwa(), {free_, load_, mixed_, free_, load_}, oo);
  ASSERT_TRUE(c.parameters.allFinite());
  for (int j : {1, 3, 5}) EXPECT_LT(c.holdout_rms_after[j], 0.2 * c.holdout_rms_before[j]);
}

TEST_F(CalibrationFit, FileRoundTripAndErrors) {
  const Calibration c = fitCalibration(iiwa(), {free_}, OfflineOptions{});
  const std::string path = (root_ / "cal" / "iiwa.json").string();
  c.save(path);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const Calibration back = Calibration::load(path, iiwa());
  EXPECT_TRUE(test::nearRel(back.parameters, c.parameters, 1e-12));
  EXPECT_EQ(back.samples, c.samples);
  EXPECT_EQ(back.estimator, "momentum");
  // Without held-out trajectories the file still reads back.
  CalibrationOptions all;
  all.holdout_share = 0.0;
  const Calibration whole = fitCalibration(iiwa(), {free_}, OfflineOptions{}, all);
  EXPECT_EQ(whole.holdout_samples, 0);
  whole.save(path);
  EXPECT_EQ(Calibration::load(path, iiwa()).holdout_rms_after.size(), 0);
  // Another robot's calibration is refused, naming the file and both robots.
  const RobotModel panda = RobotModel::load("panda");
  try {
    Calibration::load(path, panda);
    FAIL() << "loaded an iiwa14 calibration for the panda";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("iiwa14"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("panda"), std::string::npos) << e.what();
  }
  // A missing file, malformed JSON, a wrong count, a non-finite value: each names the file.
  auto expectError = [&](const std::string& text, const std::string& what) {
    const std::string bad = (root_ / "bad.json").string();
    std::ofstream(bad) << text;
    try {
      Calibration::load(bad, iiwa());
      ADD_FAILURE() << "accepted: " << text.substr(0, 80);
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  EXPECT_THROW(Calibration::load((root_ / "none.json").string(), iiwa()), Error);
  expectError("{\"format\": \"proprio-calibration\", ", "parse");
  expectError("{\"format\": \"something else\"}", "not a proprio calibration");
  expectError(
      R"({"format": "proprio-calibration", "robot": "iiwa14", "joints": 7, "parameters": [1, 2]})",
      "parameters");
  // A joint count that is not a whole number (3.3e27 cast to an integer was undefined).
  expectError(R"({"format": "proprio-calibration", "robot": "iiwa14", "joints": 3.3e27})",
              "joints = 3.3e+27 is not a whole number");
  expectError(R"({"format": "proprio-calibration", "robot": "iiwa14", "joints": 7.5})",
              "is not a whole number");
  std::string text = c.toJson();
  const size_t at = text.find("\"parameters\": [");
  ASSERT_NE(at, std::string::npos);
  text.insert(text.find('[', at) + 1, "\"NaN\", ");
  expectError(text, "parameters");
}

TEST_F(CalibrationFit, MonitorRefusesACalibrationOfAnotherEstimator) {
  MonitorOptions o;
  o.calibration = fitCalibration(iiwa(), {free_}, OfflineOptions{});
  o.estimator = EstimatorKind::kDirect;
  try {
    CollisionMonitor m(iiwa(), o);
    FAIL() << "a momentum calibration ran with the direct estimator";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("momentum"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("direct"), std::string::npos) << e.what();
  }
  // Too little contact-free motion: a clear error, no calibration.
  CalibrationOptions co;
  co.skip_after_s = 1e6;
  EXPECT_THROW(fitCalibration(iiwa(), {free_}, OfflineOptions{}, co), Error);
}

}  // namespace
}  // namespace proprio
