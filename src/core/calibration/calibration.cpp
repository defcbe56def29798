#include "proprio/core/calibration.h"

#include "proprio/core/atomic_file.h"

#include <mujoco/mujoco.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "core/estimation/observer_step.h"
#include "core/util/split.h"
#include "proprio/core/error.h"
#include "proprio/core/offline.h"
#include "proprio/core/recording.h"

namespace proprio {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kFormat = "proprio-calibration";
constexpr int kVersion = 1;
const Eigen::Vector3d kUp(0.0, 0.0, 9.81);  // −gravity: Φ θ is the torque that holds the arm

json vectorJson(const Eigen::VectorXd& v) {
  if (v.size() == 0) return nullptr;  // e.g. no held-out trajectories
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v[i]);
  return a;
}

Eigen::VectorXd vectorOf(const json& j, const std::string& where, const char* key,
                         Eigen::Index size) {
  if (!j.contains(key) || j.at(key).is_null()) return {};
  const json& a = j.at(key);
  if (!a.is_array() || static_cast<Eigen::Index>(a.size()) != size)
    throw Error(where + ": '" + key + "' must be an array of " + std::to_string(size) + " numbers");
  Eigen::VectorXd v(size);
  for (Eigen::Index i = 0; i < size; ++i) {
    if (!a[static_cast<size_t>(i)].is_number())
      throw Error(where + ": '" + key + "'[" + std::to_string(i) + "] is not a number");
    v[i] = a[static_cast<size_t>(i)].get<double>();
    if (!std::isfinite(v[i]))
      throw Error(where + ": '" + key + "'[" + std::to_string(i) + "] is not finite");
  }
  return v;
}

// A correction beyond any real model error (kg, kg·m, kg·m², N·m): a corrupt file or a fit that
// diverged. Every entry of θ and of the fit's RMS must be finite and at most this in magnitude.
constexpr double kMaxCorrection = 1e4;

void checkMagnitudes(const Eigen::VectorXd& v, const std::string& where, const char* key) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]) || std::abs(v[i]) > kMaxCorrection)
      throw Error(where + ": '" + key + "'[" + std::to_string(i) + "] = " + std::to_string(v[i]) +
                  " is not a plausible model correction (|value| <= 1e4)");
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Calibration: JSON

std::string Calibration::toJson() const {
  json links = json::array();
  for (int k = 1; k <= joints && !empty(); ++k) {
    const Eigen::Vector3d h = firstMomentCorrection(k);
    links.push_back(
        {{"link", k}, {"mass_kg", massCorrection(k)}, {"first_moment_kgm", {h.x(), h.y(), h.z()}}});
  }
  json offsets = json::array();
  for (int j = 1; j <= joints && !empty(); ++j) offsets.push_back(offset(j));
  json out = {{"format", kFormat},
              {"version", kVersion},
              {"robot", robot},
              {"joints", joints},
              {"estimator", estimator},
              {"inertial", inertial},
              {"velocity_cutoff_hz", velocity_cutoff_hz},
              {"model",
               "per link the mass, first moment and inertia about the link origin (link "
               "frame) added to the nominal model's, then a torque offset per joint; only "
               "their combinations that move the estimate are identified"},
              {"links", links},
              {"offsets_nm", offsets},
              {"parameters", vectorJson(parameters)},
              {"fit",
               {{"samples", samples},
                {"holdout_samples", holdout_samples},
                {"rms_before_nm", vectorJson(rms_before)},
                {"rms_after_nm", vectorJson(rms_after)},
                {"holdout_rms_before_nm", vectorJson(holdout_rms_before)},
                {"holdout_rms_after_nm", vectorJson(holdout_rms_after)},
                {"data", data}}}};
  return out.dump(2) + "\n";
}

Calibration Calibration::fromJson(const std::string& text, const std::string& where,
                                  const RobotModel& model) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw Error(where + ": " + e.what());
  }
  if (!j.is_object() || !j.contains("format") || j["format"] != kFormat)
    throw Error(where + ": not a proprio calibration (format \"" + std::string(kFormat) + "\")");
  Calibration c;
  try {
    c.robot = j.at("robot").get<std::string>();
    // A whole number first: a float such as 3.3e27 cast to an integer is undefined (found by
    // fuzz_calibration).
    if (!j.at("joints").is_number_integer())
      throw Error(where + ": joints = " + j["joints"].dump() + " is not a whole number");
    const long long joints = j.at("joints").get<long long>();
    if (joints < 1 || joints > kMaxDof)
      throw Error(where + ": joints = " + std::to_string(joints) + " is not in 1.." +
                  std::to_string(kMaxDof));
    c.joints = static_cast<int>(joints);
    c.estimator = j.value("estimator", std::string("momentum"));
    c.inertial = j.value("inertial", true);
    c.velocity_cutoff_hz = j.value("velocity_cutoff_hz", 5.0);
    if (!(c.velocity_cutoff_hz > 0.0) || !std::isfinite(c.velocity_cutoff_hz))
      throw Error(where + ": velocity_cutoff_hz must be a positive number");
  } catch (const json::exception& e) {
    throw Error(where + ": " + e.what());
  }
  if (c.robot != model.name() || c.joints != model.dof())
    throw Error(where + ": fitted for robot '" + c.robot + "' (" + std::to_string(c.joints) +
                " joints), not '" + model.name() + "' (" + std::to_string(model.dof()) + ")");
  c.parameters = vectorOf(j, where, "parameters", parameterCount(c.joints));
  if (c.parameters.size() == 0) throw Error(where + ": no 'parameters'");
  checkMagnitudes(c.parameters, where, "parameters");
  if (j.contains("fit") && j["fit"].is_object()) {
    const json& f = j["fit"];
    try {
      c.samples = f.value("samples", 0L);
      c.holdout_samples = f.value("holdout_samples", 0L);
    } catch (const json::exception& e) {
      throw Error(where + ": fit: " + e.what());
    }
    c.rms_before = vectorOf(f, where, "rms_before_nm", c.joints);
    c.rms_after = vectorOf(f, where, "rms_after_nm", c.joints);
    c.holdout_rms_before = vectorOf(f, where, "holdout_rms_before_nm", c.joints);
    c.holdout_rms_after = vectorOf(f, where, "holdout_rms_after_nm", c.joints);
    if (f.contains("data") && f["data"].is_array())
      for (const auto& d : f["data"])
        if (d.is_string()) c.data.push_back(d.get<std::string>());
  }
  return c;
}

Calibration Calibration::load(const std::string& path, const RobotModel& model) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the calibration file");
  std::stringstream ss;
  ss << in.rdbuf();
  return fromJson(ss.str(), path, model);
}

void Calibration::save(const std::string& path) const {
  // What is written must load again: a full θ of finite, plausible corrections.
  if (parameters.size() != parameterCount(joints))
    throw Error(path + ": not written: the calibration has " + std::to_string(parameters.size()) +
                " parameters, " + std::to_string(parameterCount(joints)) + " expected");
  checkMagnitudes(parameters, path + ": not written", "parameters");
  writeFileAtomically(path, toJson());
}

// ---------------------------------------------------------------------------------------------
// CalibrationModel

Eigen::Matrix3d Calibration::inertiaCorrection(int link) const {
  const auto v = parameters.segment<6>(kPerLink * (link - 1) + 4);
  Eigen::Matrix3d I;
  I << v[0], v[1], v[2], v[1], v[3], v[4], v[2], v[4], v[5];
  return I;
}

namespace {

// u = E_ab ω for the symmetric basis xx, xy, xz, yy, yz, zz of inertia tensors.
Eigen::Vector3d inertiaBasisTimes(int idx, const Eigen::Vector3d& w) {
  static constexpr int kRow[6] = {0, 0, 0, 1, 1, 2}, kCol[6] = {0, 1, 2, 1, 2, 2};
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  u[kRow[idx]] += w[kCol[idx]];
  if (kRow[idx] != kCol[idx]) u[kCol[idx]] += w[kRow[idx]];
  return u;
}

}  // namespace

CalibrationModel::CalibrationModel(const RobotModel& model, const EstimatorOptions& options)
    : model_(model), options_(options), dyn_(model), velocity_(options.velocity_cutoff_hz) {
  const int n = model.dof();
  for (JointVector* v : {&dq_, &p_, &p0_, &beta_, &beta_prev_, &integral_, &r_}) v->setZero(n);
}
CalibrationModel::~CalibrationModel() = default;

void CalibrationModel::reset() {
  velocity_.reset();
  smooth_.reset();
  started_ = false;
}

void CalibrationModel::regressor(const JointVector& q, const JointVector& dq,
                                 Eigen::Ref<Eigen::MatrixXd> A, Eigen::Ref<Eigen::MatrixXd> B) {
  const int n = model_.dof();
  constexpr int kL = Calibration::kPerLink;
  dyn_.updateKinematics(q);
  A.setZero();
  B.setZero();
  for (int k = 1; k <= n; ++k) {
    dyn_.linkJacobians(k, Jv_, Jw_);
    const Eigen::Matrix3d R = dyn_.linkRotation(k);
    const Eigen::Vector3d v = Jv_ * dq, w = Jw_ * dq, w_L = R.transpose() * w;
    const int c = kL * (k - 1);
    A.col(c).noalias() = Jv_.transpose() * v;
    B.col(c).noalias() = -(Jv_.transpose() * kUp);
    for (int i = 0; i < 3; ++i) {
      const Eigen::Vector3d e = R.col(i);
      A.col(c + 1 + i).noalias() = Jv_.transpose() * (-e.cross(w));
      A.col(c + 1 + i).noalias() += Jw_.transpose() * e.cross(v);
      B.col(c + 1 + i).noalias() = -(Jw_.transpose() * e.cross(kUp));
    }
    for (int i = 0; i < 6; ++i)
      A.col(c + 4 + i).noalias() = Jw_.transpose() * (R * inertiaBasisTimes(i, w_L));
  }
  for (int j = 0; j < n; ++j) B(j, kL * n + j) = -1.0;
}

bool CalibrationModel::momentumVelocity(const Sample& s, double cutoff_hz, JointVector& dq) {
  if (!velocity_.step(s, dq)) return false;
  if (!smooth_.initialized() || smooth_cutoff_ != cutoff_hz) {
    smooth_ = LowPass(cutoff_hz);
    smooth_cutoff_ = cutoff_hz;
    smooth_t_ = s.t;
  }
  dq = smooth_.step(dq, s.t - smooth_t_);
  smooth_t_ = s.t;
  return true;
}

void CalibrationModel::apply(const Calibration& cal, EstimatorKind kind, const Sample& s,
                             JointVector& tau_ext) {
  if (cal.empty()) return;
  const int n = model_.dof();
  const bool momentum = kind == EstimatorKind::kMomentum;
  if (momentum && !momentumVelocity(s, cal.velocity_cutoff_hz, dq_)) return;
  if (!momentum) dq_.setZero(n);
  dyn_.updateKinematics(s.q);
  p_.setZero();
  beta_.setZero();
  for (int k = 1; k <= n; ++k) {
    dyn_.linkJacobians(k, Jv_, Jw_);
    const Eigen::Matrix3d R = dyn_.linkRotation(k);
    const double m = cal.massCorrection(k);
    const Eigen::Vector3d h = R * cal.firstMomentCorrection(k);
    beta_.noalias() -= Jv_.transpose() * (m * kUp);
    beta_.noalias() -= Jw_.transpose() * h.cross(kUp);
    if (!momentum || !cal.inertial) continue;
    const Eigen::Vector3d v = Jv_ * dq_, w = Jw_ * dq_;
    const Eigen::Vector3d Iw = R * (cal.inertiaCorrection(k) * (R.transpose() * w));
    p_.noalias() += Jv_.transpose() * (m * v - h.cross(w));
    p_.noalias() += Jw_.transpose() * (h.cross(v) + Iw);
  }
  for (int j = 1; j <= n; ++j) beta_[j - 1] -= cal.offset(j);
  if (!momentum) {
    tau_ext -= beta_;
    return;
  }
  estimation::observerStep(s.t, options_.observer_gain, p_, beta_, p0_, integral_, r_, beta_prev_,
                           started_, prev_t_);
  tau_ext += r_;
}

Eigen::VectorXd CalibrationModel::nominalParameters() const {
  const mjModel* m = model_.mj();
  const int n = model_.dof();
  constexpr int kL = Calibration::kPerLink;
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(Calibration::parameterCount(n));
  // Bodies welded to a link (no joint of their own) move with it: their inertia counts for it.
  mjData* d = mj_makeData(m);
  mj_kinematics(m, d);
  for (int b = 1; b < m->nbody; ++b) {
    int link = 0;
    for (int a = b; a > 0 && link == 0; a = m->body_parentid[a])
      for (int k = 1; k <= n; ++k)
        if (model_.linkBody(k) == a) link = k;
    if (link == 0) continue;
    const int lb = model_.linkBody(link);
    using Mat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
    const Eigen::Map<const Mat3> R(d->xmat + 9 * lb), Ri(d->ximat + 9 * b);
    const Eigen::Vector3d x(d->xpos + 3 * lb), com(d->xipos + 3 * b);
    const double mass = m->body_mass[b];
    const Eigen::Vector3d c = R.transpose() * (com - x);  // link frame
    const Eigen::Matrix3d Rc = R.transpose() * Ri;        // inertial frame in the link frame
    const Eigen::Vector3d principal(m->body_inertia + 3 * b);
    const Eigen::Matrix3d I =
        Rc * principal.asDiagonal() * Rc.transpose() +
        mass * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    const int o = kL * (link - 1);
    theta[o] += mass;
    theta.segment<3>(o + 1) += mass * c;
    const double sym[6] = {I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2)};
    for (int i = 0; i < 6; ++i) theta[o + 4 + i] += sym[i];
  }
  mj_deleteData(d);
  return theta;
}

}  // namespace proprio
