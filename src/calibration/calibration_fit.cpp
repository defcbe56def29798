// fitCalibration: the model-error calibration's least-squares fit on contact-free samples
// (the apply side, Calibration and CalibrationModel, is calibration.cpp in proprio::core).
#include <Eigen/Cholesky>
#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "estimation/observer_step.h"
#include "eval/split.h"
#include "proprio/calibration.h"
#include "proprio/error.h"
#include "proprio/offline.h"
#include "proprio/parallel.h"
#include "proprio/recording.h"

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
  slicesOnAllCores(recordings.size(), [&](size_t, size_t a, size_t b) {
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
  const size_t workers = workerCount();
  auto pass = [&](const auto& fn) {
    slicesOnAllCores(data.size(), [&](size_t w, size_t a, size_t b) {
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
