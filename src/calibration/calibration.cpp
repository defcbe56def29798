#include "proprio/calibration.h"

#include "proprio/atomic_file.h"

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

#include "estimation/observer_step.h"
#include "eval/split.h"
#include "proprio/error.h"
#include "proprio/offline.h"
#include "proprio/recording.h"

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

// Runs fn(worker, begin, end) over [0, count) on every core.
template <typename Fn>
void parallelFor(size_t count, Fn fn) {
  const size_t workers = std::max(1u, std::thread::hardware_concurrency());
  std::vector<std::future<void>> jobs;
  for (size_t w = 0; w < workers; ++w) {
    const size_t a = count * w / workers, b = count * (w + 1) / workers;
    jobs.push_back(std::async(std::launch::async, [&fn, w, a, b] { fn(w, a, b); }));
  }
  for (auto& j : jobs) j.get();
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
  static constexpr int a[6] = {0, 0, 0, 1, 1, 2}, b[6] = {0, 1, 2, 1, 2, 2};
  Eigen::Vector3d u = Eigen::Vector3d::Zero();
  u[a[idx]] += w[b[idx]];
  if (a[idx] != b[idx]) u[b[idx]] += w[a[idx]];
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

// ---------------------------------------------------------------------------------------------
// Fitting

namespace {

// One recording, run through the uncorrected monitor, with the use of each sample:
// 0 not used (contact, just after one, warming up), 1 fit, 2 held out.
struct Prepared {
  Recording rec;
  std::vector<JointVector> tau_ext;
  std::vector<char> use;
};

// The regressor columns of a whole recording in time order, through the estimator's filter:
// fn(i, Φ) with corrected estimate r_i + Φ θ, for the samples whose estimate is meaningful.
class ColumnStream {
 public:
  ColumnStream(const RobotModel& model, const OfflineOptions& o, bool inertial,
               double velocity_cutoff_hz)
      : inertial_(inertial),
        n_(model.dof()),
        P_(Calibration::parameterCount(model.dof())),
        o_(o),
        cm_(model, o.monitor.estimator_options),
        limits_(SampleLimits::of(model)),
        velocity_cutoff_hz_(velocity_cutoff_hz) {
    for (Eigen::MatrixXd* m : {&A_, &B_, &p0_, &integral_, &phi_, &beta_prev_}) m->setZero(n_, P_);
  }
  template <typename Fn>
  void run(const Recording& rec, Fn fn) {
    const bool momentum = o_.monitor.estimator == EstimatorKind::kMomentum;
    bool started = false, have_prev = false;
    double prev_t = 0.0, obs_t = 0.0;
    cm_.reset();  // a new recording: as the monitor starts afresh
    JointVector dq(n_);
    for (size_t i = 0; i < rec.samples.size(); ++i) {
      const Sample& s = rec.samples[i];
      if (checkSample(s, limits_) != Status::kOk || (have_prev && !(s.t > prev_t))) continue;
      if (have_prev && s.t - prev_t > o_.reset_gap_s) {  // the monitor resets here
        started = false;
        cm_.reset();
      }
      prev_t = s.t;
      have_prev = true;
      if (!momentum) {
        cm_.regressor(s.q, JointVector::Zero(n_), A_, B_);
        phi_ = -B_;
        fn(i, phi_);
        continue;
      }
      if (!cm_.momentumVelocity(s, velocity_cutoff_hz_, dq)) continue;
      cm_.regressor(s.q, dq, A_, B_);
      if (!inertial_) A_.setZero();
      if (estimation::observerStep(s.t, o_.monitor.estimator_options.observer_gain, A_, B_, p0_,
                                   integral_, phi_, beta_prev_, started, obs_t))
        fn(i, phi_);
    }
  }

 private:
  bool inertial_;
  int n_, P_;
  OfflineOptions o_;
  CalibrationModel cm_;
  SampleLimits limits_;  // samples the monitor would reject are not fitted either
  double velocity_cutoff_hz_;
  Eigen::MatrixXd A_, B_, p0_, integral_, phi_, beta_prev_;
};

}  // namespace

Calibration fitCalibration(const RobotModel& model, const std::vector<std::string>& recordings,
                           const OfflineOptions& offline, const CalibrationOptions& o,
                           const std::function<void(const std::string&)>& progress) {
  if (recordings.empty()) throw Error("calibrate: no recordings given");
  const int n = model.dof();
  const int P = Calibration::parameterCount(n);
  OfflineOptions run = offline;
  run.monitor.calibration = Calibration{};
  run.keep_tau_ext = true;

  // Every recording through the uncorrected monitor, and which samples are contact-free.
  std::vector<Prepared> data(recordings.size());
  std::vector<std::string> problems(recordings.size());
  parallelFor(recordings.size(), [&](size_t, size_t a, size_t b) {
    for (size_t r = a; r < b; ++r) {
      try {
        Prepared& p = data[r];
        p.rec = Recording::load(recordings[r]);
        if (p.rec.meta.joints != n)
          throw Error((fs::path(recordings[r]) / "meta.json").string() +
                      ": joints = " + std::to_string(p.rec.meta.joints) + " but robot '" +
                      model.name() + "' has " + std::to_string(n));
        p.tau_ext = runOffline(model, p.rec, run).tau_ext;
        const std::string name = fs::path(recordings[r]).filename().string();
        p.use.assign(p.rec.samples.size(), 0);
        double segment_start = -1e300, last_contact = -1e300, prev_t = -1e300;
        for (size_t i = 0; i < p.rec.samples.size(); ++i) {
          const double t = p.rec.samples[i].t;
          if (t - prev_t > run.reset_gap_s) segment_start = t;
          prev_t = t;
          if (p.rec.meta.labelled && p.rec.truth[i].contact) last_contact = t;
          if (t - segment_start < o.skip_after_s || t - last_contact < o.skip_after_s) continue;
          p.use[i] = 1;
        }
      } catch (const std::exception& e) {
        problems[r] = e.what();
      }
    }
  });
  for (const auto& p : problems)
    if (!p.empty()) throw Error(p);
  // Held out: whole trajectories in the order of a seeded hash, until they hold holdout_share
  // of the contact-free samples (never every trajectory; a hash threshold alone can take most
  // of a short recording's few trajectories).
  {
    struct Traj {
      double key;
      size_t recording;
      long long traj;
      long count;
    };
    std::vector<Traj> trajs;
    long total = 0;
    for (size_t r = 0; r < data.size(); ++r) {
      std::map<long long, long> counts;
      for (size_t i = 0; i < data[r].use.size(); ++i)
        if (data[r].use[i]) ++counts[data[r].rec.traj[i]];
      const std::string name = fs::path(recordings[r]).filename().string();
      for (const auto& [traj, count] : counts) {
        trajs.push_back({split::unitOf(name, traj, o.seed), r, traj, count});
        total += count;
      }
    }
    std::sort(trajs.begin(), trajs.end(),
              [](const Traj& a, const Traj& b) { return a.key < b.key; });
    long held = 0;
    std::set<std::pair<size_t, long long>> holdout;
    for (size_t k = 0; k + 1 < trajs.size() && held < o.holdout_share * total; ++k) {
      if (held + trajs[k].count > 1.5 * o.holdout_share * total) continue;  // too big a piece
      holdout.insert({trajs[k].recording, trajs[k].traj});
      held += trajs[k].count;
    }
    for (size_t r = 0; r < data.size(); ++r)
      for (size_t i = 0; i < data[r].use.size(); ++i)
        if (data[r].use[i] && holdout.count({r, data[r].rec.traj[i]})) data[r].use[i] = 2;
  }
  bool labelled = true;
  long candidates = 0;
  for (size_t r = 0; r < data.size(); ++r) {
    labelled = labelled && data[r].rec.meta.labelled;
    const long c = std::count_if(data[r].use.begin(), data[r].use.end(), [](char u) { return u; });
    candidates += c;
    if (progress)
      progress("calibrate: " + recordings[r] + ": " + std::to_string(c) + " contact-free samples");
  }
  const long needed = std::max<long>(200, 20L * P);  // 20 equations per parameter
  if (candidates < needed)
    throw Error("calibrate: only " + std::to_string(candidates) +
                " contact-free samples in the recordings given (need at least " +
                std::to_string(needed) + " for " + std::to_string(P) +
                " parameters; record more free motion)");

  // A pass over every recording (both cores): fn(worker, recording, sample, Φ).
  const size_t workers = std::max(1u, std::thread::hardware_concurrency());
  auto pass = [&](const auto& fn) {
    parallelFor(data.size(), [&](size_t w, size_t a, size_t b) {
      ColumnStream stream(model, run, o.inertial, o.velocity_cutoff_hz);
      for (size_t r = a; r < b; ++r)
        stream.run(data[r].rec, [&](size_t i, const Eigen::MatrixXd& phi) {
          if (data[r].use[i]) fn(w, r, i, phi);
        });
    });
  };
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(P);
  // Least squares over the fitting samples: min Σ ‖r + Φ θ‖² + λ‖θ‖².
  auto solve = [&] {
    std::vector<Eigen::MatrixXd> AtA(workers, Eigen::MatrixXd::Zero(P, P));
    std::vector<Eigen::VectorXd> Atr(workers, Eigen::VectorXd::Zero(P));
    pass([&](size_t w, size_t r, size_t i, const Eigen::MatrixXd& phi) {
      if (data[r].use[i] != 1) return;
      AtA[w].selfadjointView<Eigen::Lower>().rankUpdate(phi.transpose());
      Atr[w].noalias() += phi.transpose() * data[r].tau_ext[i];
    });
    for (size_t w = 1; w < workers; ++w) {
      AtA[0] += AtA[w];
      Atr[0] += Atr[w];
    }
    Eigen::MatrixXd A = AtA[0].selfadjointView<Eigen::Lower>();
    const double lambda = o.ridge * std::max(1e-12, A.diagonal().mean());
    A.diagonal().array() += lambda;
    theta = -A.ldlt().solve(Atr[0]);
  };
  // Sums of squares per joint, before and after, over fit (0) and held-out (1) samples.
  struct Sums {
    Eigen::VectorXd before, after;
    long count = 0;
  };
  auto statistics = [&](std::array<Sums, 2>& out) {
    std::vector<std::array<Sums, 2>> part(workers);
    for (auto& p : part)
      for (Sums& s : p) {
        s.before = s.after = Eigen::VectorXd::Zero(n);
      }
    pass([&](size_t w, size_t r, size_t i, const Eigen::MatrixXd& phi) {
      const JointVector& tau = data[r].tau_ext[i];
      Sums& s = part[w][data[r].use[i] == 2 ? 1 : 0];
      s.before += tau.cwiseAbs2();
      s.after += (tau + phi * theta).cwiseAbs2();
      ++s.count;
    });
    out = part[0];
    for (size_t w = 1; w < workers; ++w)
      for (int k = 0; k < 2; ++k) {
        out[k].before += part[w][k].before;
        out[k].after += part[w][k].after;
        out[k].count += part[w][k].count;
      }
  };

  solve();
  if (!labelled && o.trim_rounds > 0) {
    // Unlabelled data may hold contacts: set aside the samples whose estimate, corrected by
    // the last fit, lies beyond trim_sigma robust deviations from its median on any joint, and
    // fit again. Each round judges every candidate afresh.
    const std::vector<std::vector<char>> candidates = [&] {
      std::vector<std::vector<char>> c;
      for (const auto& p : data) c.push_back(p.use);
      return c;
    }();
    std::vector<std::vector<char>> kept = candidates;
    for (int round = 0; round < o.trim_rounds; ++round) {
      std::vector<std::vector<JointVector>> corrected(data.size());
      for (size_t r = 0; r < data.size(); ++r) {
        data[r].use = candidates[r];
        corrected[r].resize(data[r].use.size());
      }
      pass([&](size_t, size_t r, size_t i, const Eigen::MatrixXd& phi) {
        corrected[r][i] = data[r].tau_ext[i] + phi * theta;
      });
      Eigen::VectorXd centre(n), sigma(n);
      for (int j = 0; j < n; ++j) {
        std::vector<double> a;
        for (size_t r = 0; r < data.size(); ++r)
          for (size_t i = 0; i < data[r].use.size(); ++i)
            if (data[r].use[i] && corrected[r][i].size() == n) a.push_back(corrected[r][i][j]);
        if (a.empty()) break;
        const auto mid = a.begin() + static_cast<long>(a.size() / 2);
        std::nth_element(a.begin(), mid, a.end());
        centre[j] = *mid;
        for (double& v : a) v = std::abs(v - centre[j]);
        std::nth_element(a.begin(), mid, a.end());
        sigma[j] = std::max(1e-6, 1.4826 * *mid);
      }
      // An outlier and the samples within skip_after_s of it (a contact's onset and decay,
      // below the cut but not free of it) are set aside.
      long dropped = 0;
      for (size_t r = 0; r < data.size(); ++r) {
        const auto& samples = data[r].rec.samples;
        std::vector<char> outlier(samples.size(), 0);
        for (size_t i = 0; i < samples.size(); ++i)
          outlier[i] =
              data[r].use[i] && corrected[r][i].size() == n &&
              !((corrected[r][i] - centre).cwiseAbs().array() <= o.trim_sigma * sigma.array())
                   .all();
        double last = -1e300;  // forward: after an outlier
        for (size_t i = 0; i < samples.size(); ++i) {
          if (outlier[i]) last = samples[i].t;
          if (data[r].use[i] && samples[i].t - last < o.skip_after_s) {
            data[r].use[i] = 0;
            ++dropped;
          }
        }
        last = 1e300;  // backward: before an outlier
        for (size_t i = samples.size(); i-- > 0;) {
          if (outlier[i]) last = samples[i].t;
          if (data[r].use[i] && last - samples[i].t < o.skip_after_s) {
            data[r].use[i] = 0;
            ++dropped;
          }
        }
      }
      long left = 0;
      for (const auto& p : data) left += std::count(p.use.begin(), p.use.end(), 1);
      if (left < 200) {  // nothing sensible is left: keep the last fit
        for (size_t r = 0; r < data.size(); ++r) data[r].use = kept[r];
        if (progress)
          progress("calibrate: round " + std::to_string(round + 1) + " would leave " +
                   std::to_string(left) + " samples; stopping");
        break;
      }
      for (size_t r = 0; r < data.size(); ++r) kept[r] = data[r].use;
      if (progress)
        progress("calibrate: round " + std::to_string(round + 1) + " sets aside " +
                 std::to_string(dropped) + " samples beyond " + std::to_string(o.trim_sigma) +
                 " robust deviations");
      solve();
    }
  }
  std::array<Sums, 2> stats;
  statistics(stats);
  if (stats[0].count == 0) throw Error("calibrate: every contact-free sample is held out");

  Calibration c;
  c.robot = model.name();
  c.joints = n;
  c.estimator = toString(offline.monitor.estimator);
  c.inertial = o.inertial && offline.monitor.estimator == EstimatorKind::kMomentum;
  c.velocity_cutoff_hz = o.velocity_cutoff_hz;
  c.parameters = theta;
  c.samples = stats[0].count;
  c.holdout_samples = stats[1].count;
  c.rms_before = (stats[0].before / static_cast<double>(stats[0].count)).cwiseSqrt();
  c.rms_after = (stats[0].after / static_cast<double>(stats[0].count)).cwiseSqrt();
  if (stats[1].count > 0) {
    c.holdout_rms_before = (stats[1].before / static_cast<double>(stats[1].count)).cwiseSqrt();
    c.holdout_rms_after = (stats[1].after / static_cast<double>(stats[1].count)).cwiseSqrt();
  }
  c.data = recordings;
  return c;
}

}  // namespace proprio
