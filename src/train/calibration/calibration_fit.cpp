// fitCalibration: the model-error calibration's least-squares fit on contact-free samples
// (the apply side, Calibration and CalibrationModel, is calibration.cpp in proprio::core).
#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "core/estimation/observer_step.h"
#include "core/util/option_check.h"
#include "core/util/split.h"
#include "proprio/core/calibration.h"
#include "proprio/core/error.h"
#include "proprio/core/offline.h"
#include "proprio/core/parallel.h"
#include "proprio/core/recording.h"
#include "proprio/train/calibration_fit.h"

namespace proprio {
namespace fs = std::filesystem;

namespace {

const Eigen::Vector3d kUp(0.0, 0.0, 9.81);  // −gravity: Φ θ is the torque that holds the arm

// Runs fn(worker, begin, end) over [0, count) in one contiguous slice per worker (each
// worker keeps its own accumulators, indexed by `worker`).
template <typename Fn>
void slicesOnAllCores(size_t count, Fn fn) {
  const size_t workers = workerCount();
  parallelFor(workers, [&](size_t w) { fn(w, count * w / workers, count * (w + 1) / workers); });
}

}  // namespace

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

namespace {

// The least-squares fit in its steps: the recordings through the uncorrected monitor (their
// contact-free samples), whole trajectories held out, the fit, the trimming rounds on
// unlabelled data, and the residuals before and after.
class CalibrationFit {
 public:
  CalibrationFit(const RobotModel& model, const std::vector<std::string>& recordings,
                 const OfflineOptions& offline, const CalibrationOptions& o,
                 const std::function<void(const std::string&)>& progress)
      : model_(model),
        recordings_(recordings),
        offline_(offline),
        o_(o),
        progress_(progress),
        n_(model.dof()),
        P_(Calibration::parameterCount(n_)),
        workers_(workerCount()),
        theta_(Eigen::VectorXd::Zero(P_)) {
    run_ = offline;
    run_.monitor.calibration = Calibration{};
    run_.keep_tau_ext = true;
  }

  Calibration fit() {
    prepareAll();
    holdOut();
    requireEnoughSamples();
    solve();
    if (!labelled_ && o_.trim_rounds > 0) trim();
    return result();
  }

 private:
  // Sums of squares per joint, before and after, over fit (0) and held-out (1) samples.
  struct Sums {
    Eigen::VectorXd before, after;
    long count = 0;
  };

  // One recording through the uncorrected monitor, and which samples are contact-free.
  void prepare(size_t r) {
    Prepared& p = data_[r];
    p.rec = Recording::load(recordings_[r]);
    if (p.rec.meta.joints != n_)
      throw Error((fs::path(recordings_[r]) / "meta.json").string() +
                  ": joints = " + std::to_string(p.rec.meta.joints) + " but robot '" +
                  model_.name() + "' has " + std::to_string(n_));
    p.tau_ext = runOffline(model_, p.rec, run_).tau_ext;
    p.use.assign(p.rec.samples.size(), 0);
    double segment_start = -1e300, last_contact = -1e300, prev_t = -1e300;
    for (size_t i = 0; i < p.rec.samples.size(); ++i) {
      const double t = p.rec.samples[i].t;
      if (t - prev_t > run_.reset_gap_s) segment_start = t;
      prev_t = t;
      if (p.rec.meta.labelled && p.rec.truth[i].contact) last_contact = t;
      if (t - segment_start < o_.skip_after_s || t - last_contact < o_.skip_after_s) continue;
      p.use[i] = 1;
    }
  }

  void prepareAll() {
    data_.resize(recordings_.size());
    std::vector<std::string> problems(recordings_.size());
    slicesOnAllCores(recordings_.size(), [&](size_t, size_t a, size_t b) {
      for (size_t r = a; r < b; ++r) {
        try {
          prepare(r);
        } catch (const std::exception& e) {
          problems[r] = e.what();
        }
      }
    });
    for (const auto& p : problems)
      if (!p.empty()) throw Error(p);
  }

  // Held out: whole trajectories in the order of a seeded hash, until they hold holdout_share
  // of the contact-free samples (never every trajectory; a hash threshold alone can take most
  // of a short recording's few trajectories).
  void holdOut() {
    struct Traj {
      double key;
      size_t recording;
      long long traj;
      long count;
    };
    std::vector<Traj> trajs;
    long total = 0;
    for (size_t r = 0; r < data_.size(); ++r) {
      std::map<long long, long> counts;
      for (size_t i = 0; i < data_[r].use.size(); ++i)
        if (data_[r].use[i]) ++counts[data_[r].rec.traj[i]];
      const std::string name = fs::path(recordings_[r]).filename().string();
      for (const auto& [traj, count] : counts) {
        trajs.push_back({split::unitOf(name, traj, o_.seed), r, traj, count});
        total += count;
      }
    }
    std::sort(trajs.begin(), trajs.end(),
              [](const Traj& a, const Traj& b) { return a.key < b.key; });
    long held = 0;
    std::set<std::pair<size_t, long long>> holdout;
    for (size_t k = 0; k + 1 < trajs.size() && held < o_.holdout_share * total; ++k) {
      if (held + trajs[k].count > 1.5 * o_.holdout_share * total) continue;  // too big a piece
      holdout.insert({trajs[k].recording, trajs[k].traj});
      held += trajs[k].count;
    }
    for (size_t r = 0; r < data_.size(); ++r)
      for (size_t i = 0; i < data_[r].use.size(); ++i)
        if (data_[r].use[i] && holdout.count({r, data_[r].rec.traj[i]})) data_[r].use[i] = 2;
  }

  void requireEnoughSamples() {
    long candidates = 0;
    for (size_t r = 0; r < data_.size(); ++r) {
      labelled_ = labelled_ && data_[r].rec.meta.labelled;
      const long c =
          std::count_if(data_[r].use.begin(), data_[r].use.end(), [](char u) { return u; });
      candidates += c;
      if (progress_)
        progress_("calibrate: " + recordings_[r] + ": " + std::to_string(c) +
                  " contact-free samples");
    }
    const long needed = std::max<long>(200, 20L * P_);  // 20 equations per parameter
    if (candidates < needed)
      throw Error("calibrate: only " + std::to_string(candidates) +
                  " contact-free samples in the recordings given (need at least " +
                  std::to_string(needed) + " for " + std::to_string(P_) +
                  " parameters; record more free motion)");
  }

  // A pass over every recording (both cores): fn(worker, recording, sample, Φ) on the samples
  // in use.
  template <typename Fn>
  void pass(const Fn& fn) {
    slicesOnAllCores(data_.size(), [&](size_t w, size_t a, size_t b) {
      ColumnStream stream(model_, run_, o_.inertial, o_.velocity_cutoff_hz);
      for (size_t r = a; r < b; ++r)
        stream.run(data_[r].rec, [&](size_t i, const Eigen::MatrixXd& phi) {
          if (data_[r].use[i]) fn(w, r, i, phi);
        });
    });
  }

  // Least squares over the fitting samples: min Σ ‖r + Φ θ‖² + λ‖θ‖².
  void solve() {
    std::vector<Eigen::MatrixXd> AtA(workers_, Eigen::MatrixXd::Zero(P_, P_));
    std::vector<Eigen::VectorXd> Atr(workers_, Eigen::VectorXd::Zero(P_));
    pass([&](size_t w, size_t r, size_t i, const Eigen::MatrixXd& phi) {
      if (data_[r].use[i] != 1) return;
      AtA[w].selfadjointView<Eigen::Lower>().rankUpdate(phi.transpose());
      Atr[w].noalias() += phi.transpose() * data_[r].tau_ext[i];
    });
    for (size_t w = 1; w < workers_; ++w) {
      AtA[0] += AtA[w];
      Atr[0] += Atr[w];
    }
    Eigen::MatrixXd A = AtA[0].selfadjointView<Eigen::Lower>();
    const double lambda = o_.ridge * std::max(1e-12, A.diagonal().mean());
    A.diagonal().array() += lambda;
    theta_ = -A.ldlt().solve(Atr[0]);
  }

  std::array<Sums, 2> statistics() {
    std::vector<std::array<Sums, 2>> part(workers_);
    for (auto& p : part)
      for (Sums& s : p) s.before = s.after = Eigen::VectorXd::Zero(n_);
    pass([&](size_t w, size_t r, size_t i, const Eigen::MatrixXd& phi) {
      const JointVector& tau = data_[r].tau_ext[i];
      Sums& s = part[w][data_[r].use[i] == 2 ? 1 : 0];
      s.before += tau.cwiseAbs2();
      s.after += (tau + phi * theta_).cwiseAbs2();
      ++s.count;
    });
    std::array<Sums, 2> out = part[0];
    for (size_t w = 1; w < workers_; ++w)
      for (int k = 0; k < 2; ++k) {
        out[k].before += part[w][k].before;
        out[k].after += part[w][k].after;
        out[k].count += part[w][k].count;
      }
    return out;
  }

  // The median and robust deviation per joint of the corrected estimate over the samples in use.
  void robustSpread(const std::vector<std::vector<JointVector>>& corrected, Eigen::VectorXd& centre,
                    Eigen::VectorXd& sigma) const {
    for (int j = 0; j < n_; ++j) {
      std::vector<double> a;
      for (size_t r = 0; r < data_.size(); ++r)
        for (size_t i = 0; i < data_[r].use.size(); ++i)
          if (data_[r].use[i] && corrected[r][i].size() == n_) a.push_back(corrected[r][i][j]);
      if (a.empty()) break;
      const auto mid = a.begin() + static_cast<long>(a.size() / 2);
      std::nth_element(a.begin(), mid, a.end());
      centre[j] = *mid;
      for (double& v : a) v = std::abs(v - centre[j]);
      std::nth_element(a.begin(), mid, a.end());
      sigma[j] = std::max(1e-6, 1.4826 * *mid);
    }
  }

  // An outlier and the samples within skip_after_s of it (a contact's onset and decay, below
  // the cut but not free of it) are set aside; returns how many samples were.
  long dropOutliers(const std::vector<std::vector<JointVector>>& corrected,
                    const Eigen::VectorXd& centre, const Eigen::VectorXd& sigma) {
    long dropped = 0;
    for (size_t r = 0; r < data_.size(); ++r) {
      const auto& samples = data_[r].rec.samples;
      std::vector<char> outlier(samples.size(), 0);
      for (size_t i = 0; i < samples.size(); ++i)
        outlier[i] =
            data_[r].use[i] && corrected[r][i].size() == n_ &&
            !((corrected[r][i] - centre).cwiseAbs().array() <= o_.trim_sigma * sigma.array()).all();
      double last = -1e300;  // forward: after an outlier
      for (size_t i = 0; i < samples.size(); ++i) {
        if (outlier[i]) last = samples[i].t;
        if (data_[r].use[i] && samples[i].t - last < o_.skip_after_s) {
          data_[r].use[i] = 0;
          ++dropped;
        }
      }
      last = 1e300;  // backward: before an outlier
      for (size_t i = samples.size(); i-- > 0;) {
        if (outlier[i]) last = samples[i].t;
        if (data_[r].use[i] && last - samples[i].t < o_.skip_after_s) {
          data_[r].use[i] = 0;
          ++dropped;
        }
      }
    }
    return dropped;
  }

  // Unlabelled data may hold contacts: set aside the samples whose estimate, corrected by the
  // last fit, lies beyond trim_sigma robust deviations from its median on any joint, and fit
  // again. Each round judges every candidate afresh.
  void trim() {
    std::vector<std::vector<char>> candidates;
    for (const auto& p : data_) candidates.push_back(p.use);
    std::vector<std::vector<char>> kept = candidates;
    for (int round = 0; round < o_.trim_rounds; ++round) {
      std::vector<std::vector<JointVector>> corrected(data_.size());
      for (size_t r = 0; r < data_.size(); ++r) {
        data_[r].use = candidates[r];
        corrected[r].resize(data_[r].use.size());
      }
      pass([&](size_t, size_t r, size_t i, const Eigen::MatrixXd& phi) {
        corrected[r][i] = data_[r].tau_ext[i] + phi * theta_;
      });
      Eigen::VectorXd centre(n_), sigma(n_);
      robustSpread(corrected, centre, sigma);
      const long dropped = dropOutliers(corrected, centre, sigma);
      long left = 0;
      for (const auto& p : data_) left += std::count(p.use.begin(), p.use.end(), 1);
      if (left < 200) {  // nothing sensible is left: keep the last fit
        for (size_t r = 0; r < data_.size(); ++r) data_[r].use = kept[r];
        if (progress_)
          progress_("calibrate: round " + std::to_string(round + 1) + " would leave " +
                    std::to_string(left) + " samples; stopping");
        break;
      }
      for (size_t r = 0; r < data_.size(); ++r) kept[r] = data_[r].use;
      if (progress_)
        progress_("calibrate: round " + std::to_string(round + 1) + " sets aside " +
                  std::to_string(dropped) + " samples beyond " + std::to_string(o_.trim_sigma) +
                  " robust deviations");
      solve();
    }
  }

  Calibration result() {
    const std::array<Sums, 2> stats = statistics();
    if (stats[0].count == 0) throw Error("calibrate: every contact-free sample is held out");
    Calibration c;
    c.robot = model_.name();
    c.joints = n_;
    c.estimator = toString(offline_.monitor.estimator);
    c.inertial = o_.inertial && offline_.monitor.estimator == EstimatorKind::kMomentum;
    c.velocity_cutoff_hz = o_.velocity_cutoff_hz;
    c.parameters = theta_;
    c.samples = stats[0].count;
    c.holdout_samples = stats[1].count;
    c.rms_before = (stats[0].before / static_cast<double>(stats[0].count)).cwiseSqrt();
    c.rms_after = (stats[0].after / static_cast<double>(stats[0].count)).cwiseSqrt();
    if (stats[1].count > 0) {
      c.holdout_rms_before = (stats[1].before / static_cast<double>(stats[1].count)).cwiseSqrt();
      c.holdout_rms_after = (stats[1].after / static_cast<double>(stats[1].count)).cwiseSqrt();
    }
    c.data = recordings_;
    return c;
  }

  const RobotModel& model_;
  const std::vector<std::string>& recordings_;
  const OfflineOptions& offline_;
  const CalibrationOptions& o_;
  const std::function<void(const std::string&)>& progress_;
  const int n_, P_;
  const size_t workers_;
  OfflineOptions run_;
  std::vector<Prepared> data_;
  bool labelled_ = true;
  Eigen::VectorXd theta_;
};

}  // namespace

void checkOptions(const CalibrationOptions& o) {
  const char* const who = "calibrate";
  detail::requireIn(who, "skip_after_s", o.skip_after_s, 0.0, 1e4);
  detail::requireIn(who, "ridge", o.ridge, 0.0, 1e6);
  detail::requireIn(who, "trim_rounds", o.trim_rounds, 0.0, 10.0);
  detail::requirePositive(who, "trim_sigma", o.trim_sigma);
  detail::requireIn(who, "holdout_share", o.holdout_share, 0.0, 0.9);
  detail::requirePositive(who, "velocity_cutoff_hz", o.velocity_cutoff_hz);
}

Calibration fitCalibration(const RobotModel& model, const std::vector<std::string>& recordings,
                           const OfflineOptions& offline, const CalibrationOptions& o,
                           const std::function<void(const std::string&)>& progress) {
  checkOptions(o);
  if (recordings.empty()) throw Error("calibrate: no recordings given");
  return CalibrationFit(model, recordings, offline, o, progress).fit();
}

}  // namespace proprio
