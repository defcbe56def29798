// Features of the learned models, shared by training (batch, detection_learning.cpp) and the
// streaming path (learned.cpp), so that both compute exactly the same numbers.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <type_traits>

#include "proprio/core/error.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "proprio/core/types.h"
#include "proprio/localization/localization.h"

namespace proprio::learn {

/// Per-sample detection features (2n + 1): τ_ext, its change over the window, max |τ_ext,i|/th_i.
inline void detectionFeatures(const JointVector& tau, const JointVector& old,
                              const JointVector& thresholds, float* row) {
  const int n = static_cast<int>(tau.size());
  double ratio = 0.0;
  for (int j = 0; j < n; ++j) {
    row[j] = static_cast<float>(tau[j]);
    row[n + j] = static_cast<float>(tau[j] - old[j]);
    ratio = std::max(ratio, std::abs(tau[j]) / thresholds[j]);
  }
  row[2 * n] = static_cast<float>(ratio);
}

/// The isolation models' features (4n + 1): the detection features, then per link
/// k = 1..n how well a normal push on link k alone explains τ_ext at this configuration (the
/// relative squared residual of the best point of a coarse surface grid, 1 when none fits) and
/// that point's s. These carry the configuration through the Jacobians, which the torque alone
/// does not (and q itself lets the learners memorise trajectories: docs/design/learning.md).
inline constexpr const char* kIsolationFeatureName =
    "detection features; per link the best normal push's relative residual and s (3 cm grid), "
    "and the best push's residual in a friction cone (mu 0.3)";
inline constexpr double kIsolationGridM = 0.03;

/// The localizer (grid kIsolationGridM) whose linkFits are the per-link features: plain least
/// squares, without the force prior (the features the shipped models were trained on).
inline LocalizerOptions linkFitOptions() {
  LocalizerOptions o;
  o.surface.grid_spacing_m = kIsolationGridM;
  o.surface.force_scale_n = 0.0;
  return o;
}

/// The per-link fits at (q, τ_ext) as 2n features: the n residuals, then the n values of s.
/// Allocation-free.
inline void linkFitFeatures(SurfaceLocalizer& fits, const JointVector& q, const JointVector& tau,
                            float* out) {
  const int n = static_cast<int>(q.size());
  std::array<double, kMaxDof> residual{}, s{};
  fits.linkFits(q, tau, residual.data(), s.data());
  for (int k = 0; k < n; ++k) {
    out[k] = static_cast<float>(residual[static_cast<size_t>(k)]);
    out[n + k] = static_cast<float>(s[static_cast<size_t>(k)]);
  }
}

class IsolationFeatures {
 public:
  explicit IsolationFeatures(const RobotModel& model)
      : n_(model.dof()), loc_(model, linkFitOptions()) {}
  static int featureCount(int dof) { return 5 * dof + 1; }
  /// Allocation-free.
  void row(const JointVector& q, const JointVector& tau, const JointVector& old,
           const JointVector& thresholds, float* r) {
    detectionFeatures(tau, old, thresholds, r);
    linkFitFeatures(loc_, q, tau, r + 2 * n_ + 1);
    std::array<double, kMaxDof> cone{}, s{};
    loc_.linkFits(q, tau, cone.data(), s.data(), 0.3);
    for (int k = 0; k < n_; ++k)
      r[4 * n_ + 1 + k] = static_cast<float>(cone[static_cast<size_t>(k)]);
  }

 private:
  int n_;
  SurfaceLocalizer loc_;
};

/// Standardisation with the training split's mean and 1/deviation.
struct Scaler {
  std::vector<float> mean, scale;
  void fit(const cv::Mat& X) {
    mean.assign(static_cast<size_t>(X.cols), 0.f);
    scale.assign(static_cast<size_t>(X.cols), 1.f);
    for (int c = 0; c < X.cols; ++c) {
      cv::Scalar m, s;
      cv::meanStdDev(X.col(c), m, s);
      mean[static_cast<size_t>(c)] = static_cast<float>(m[0]);
      scale[static_cast<size_t>(c)] = s[0] > 1e-9 ? static_cast<float>(1.0 / s[0]) : 1.f;
    }
  }
  void applyInPlace(float* row, int cols) const {
    for (int c = 0; c < cols; ++c)
      row[c] = (row[c] - mean[static_cast<size_t>(c)]) * scale[static_cast<size_t>(c)];
  }
  cv::Mat apply(const cv::Mat& X) const {
    cv::Mat out = X.clone();
    for (int r = 0; r < out.rows; ++r) applyInPlace(out.ptr<float>(r), out.cols);
    return out;
  }
};

/// A model file of a set, checked before OpenCV reads it: the file must hold a model of class
/// T (its top-level node, e.g. "opencv_ml_svm"), trained, and taking `inputs` features (when
/// inputs >= 0). Throws proprio::Error naming the file otherwise: OpenCV reads another
/// learner's file as T without complaint and crashes on the first prediction.
template <typename T>
cv::Ptr<T> loadModel(const std::string& path, int inputs = -1) {
  const std::string expected = T::create()->getDefaultName();
  std::string node;
  cv::Ptr<T> m;
  try {
    cv::FileStorage fs(path, cv::FileStorage::READ);
    if (!fs.isOpened()) throw Error(path + ": cannot open the model file");
    node = fs.getFirstTopLevelNode().name();
    if (node != expected)
      throw Error(path + ": holds a model '" + node + "', expected '" + expected +
                  "' (a file of another learner or task in its place)");
    m = cv::Algorithm::load<T>(path);
  } catch (const cv::Exception& e) {
    throw Error(path + ": not a readable OpenCV model: " + e.msg);
  }
  if (!m || !m->isTrained()) throw Error(path + ": cannot load the model");
  // OpenCV's logistic regression counts its bias as one more variable.
  const int vars = m->getVarCount() - (std::is_same_v<T, cv::ml::LogisticRegression> ? 1 : 0);
  if (inputs >= 0 && vars != inputs)
    throw Error(path + ": the model takes " + std::to_string(vars) +
                " inputs, the set's features have " + std::to_string(inputs) +
                " (a file of another task in its place)");
  return m;
}

/// A per-sample learner of a set by its name (lr, dtree, knn, svm, mlp, rf), from its file,
/// checked as loadModel does. Throws proprio::Error for an unknown name or a bad file.
inline cv::Ptr<cv::ml::StatModel> loadDetector(const std::string& name, const std::string& path,
                                               int inputs = -1) {
  using namespace cv::ml;
  if (name == "lr") return loadModel<LogisticRegression>(path, inputs);
  if (name == "dtree") return loadModel<DTrees>(path, inputs);
  if (name == "knn") return loadModel<KNearest>(path, inputs);
  if (name == "svm") return loadModel<SVM>(path, inputs);
  if (name == "mlp") return loadModel<ANN_MLP>(path, inputs);
  if (name == "rf") return loadModel<RTrees>(path, inputs);
  throw Error("unknown learner '" + name + "' (lr, dtree, knn, svm, mlp, rf)");
}

/// "20ms", "1000ms": a horizon's name in file names and results.
inline std::string horizonName(double h) { return std::to_string(std::lround(h * 1000.0)) + "ms"; }

inline constexpr const char* kEventFeatureName =
    "per joint mean, peak |.|, std and change of tau_ext; peak |tau_ext|, peak |tau_ext|/th, "
    "mean |dq|, mean tau_ext.dq, window length; per link the best normal push's relative "
    "residual and s at the window's peak sample and the mean residual over up to 8 samples "
    "(3 cm grid), and the best push's residual in a friction cone (mu 0.3) at the peak; the "
    "fastest rise of |d tau_ext| over 10 ms steps and the peak's time; over "
    "[t_start, t_start + T]";

/// The event-class features (8n + 7) of the samples of [t_start, t_start + T], accumulated one
/// sample at a time: per joint the mean, peak |·|, deviation and change of τ_ext; the peak
/// ‖τ_ext‖ and max |τ_ext,i|/th_i; the mean ‖q̇‖ and mean τ_ext·q̇; the window's length; then
/// the per-link fits of IsolationFeatures at the window's peak sample (largest |τ_ext,i|/th_i),
/// the mean per-link residual over up to 8 samples spread over the window, and per link the
/// best push's residual in a friction cone (μ = kEventConeFriction) at the peak; the fastest rise
/// of ‖Δτ_ext‖ over steps of 10 ms and the peak's time since the window's start. Fixed memory;
/// row() runs up to 10 fits (once per event).
inline constexpr double kEventConeFriction = 0.3;
class EventSummary {
 public:
  static int featureCount(int dof) { return 8 * dof + 7; }
  void reset(int dof) {
    n_ = dof;
    count_ = 0;
    sum_.setZero(dof);
    sq_.setZero(dof);
    peak_.setZero(dof);
    first_.setZero(dof);
    last_.setZero(dof);
    peak_q_.setZero(dof);
    peak_tau_.setZero(dof);
    kept_ = 0;
    stride_ = 1;
    peak_norm_ = peak_ratio_ = dq_sum_ = power_ = 0.0;
    t_first_ = t_last_ = t_peak_ = 0.0;
    ref_tau_.setZero(dof);
    t_ref_ = 0.0;
    max_rate_ = 0.0;
  }
  void add(double t, const JointVector& q, const JointVector& tau, const JointVector& dq,
           bool has_dq, const JointVector& thresholds) {
    if (count_ == 0) {
      first_ = tau;
      t_first_ = t;
      ref_tau_ = tau;
      t_ref_ = t;
    }
    // The fastest rise of ‖Δτ_ext‖ over steps of at least kRateStepS (the same at any rate).
    if (t - t_ref_ >= kRateStepS) {
      max_rate_ = std::max(max_rate_, (tau - ref_tau_).norm() / (t - t_ref_));
      ref_tau_ = tau;
      t_ref_ = t;
    }
    last_ = tau;
    t_last_ = t;
    ++count_;
    peak_norm_ = std::max(peak_norm_, tau.norm());
    const double ratio = tau.cwiseAbs().cwiseQuotient(thresholds).maxCoeff();
    if (count_ == 1 || ratio > peak_ratio_) {
      peak_q_ = q;
      peak_tau_ = tau;
      t_peak_ = t;
    }
    peak_ratio_ = std::max(peak_ratio_, ratio);
    // Up to kKept samples spread evenly over the window: every stride_-th, the stride doubling
    // (and every other kept sample dropped) when the buffer fills.
    if ((count_ - 1) % stride_ == 0) {
      if (kept_ == kKept) {
        for (int i = 0; i < kKept / 2; ++i) {
          kept_q_[static_cast<size_t>(i)] = kept_q_[static_cast<size_t>(2 * i)];
          kept_tau_[static_cast<size_t>(i)] = kept_tau_[static_cast<size_t>(2 * i)];
        }
        kept_ = kKept / 2;
        stride_ *= 2;
      }
      if ((count_ - 1) % stride_ == 0) {
        kept_q_[static_cast<size_t>(kept_)] = q;
        kept_tau_[static_cast<size_t>(kept_)] = tau;
        ++kept_;
      }
    }
    if (has_dq) {
      dq_sum_ += dq.norm();
      power_ += tau.dot(dq);
    }
    for (int j = 0; j < n_; ++j) {
      sum_[j] += tau[j];
      sq_[j] += tau[j] * tau[j];
      peak_[j] = std::max(peak_[j], std::abs(tau[j]));
    }
  }
  long count() const { return count_; }
  /// The window's peak sample (largest |τ_ext,i| / th_i).
  const JointVector& peakQ() const { return peak_q_; }
  const JointVector& peakTau() const { return peak_tau_; }
  /// The row; `fits` computes the per-link part (allocation-free).
  void row(SurfaceLocalizer& fits, float* r) const {
    const double c = std::max<long>(1, count_);
    for (int j = 0; j < n_; ++j) {
      const double mean = sum_[j] / c;
      r[j] = static_cast<float>(mean);
      r[n_ + j] = static_cast<float>(peak_[j]);
      r[2 * n_ + j] = static_cast<float>(std::sqrt(std::max(0.0, sq_[j] / c - mean * mean)));
      r[3 * n_ + j] = static_cast<float>(last_[j] - first_[j]);
    }
    r[4 * n_] = static_cast<float>(peak_norm_);
    r[4 * n_ + 1] = static_cast<float>(peak_ratio_);
    r[4 * n_ + 2] = static_cast<float>(dq_sum_ / c);
    r[4 * n_ + 3] = static_cast<float>(power_ / c);
    r[4 * n_ + 4] = static_cast<float>(t_last_ - t_first_);
    linkFitFeatures(fits, peak_q_, peak_tau_, r + 4 * n_ + 5);
    // The mean per-link residual over the kept samples.
    std::array<float, 2 * kMaxDof> one{};
    for (int k = 0; k < n_; ++k) r[6 * n_ + 5 + k] = 0.f;
    for (int i = 0; i < kept_; ++i) {
      linkFitFeatures(fits, kept_q_[static_cast<size_t>(i)], kept_tau_[static_cast<size_t>(i)],
                      one.data());
      for (int k = 0; k < n_; ++k) r[6 * n_ + 5 + k] += one[static_cast<size_t>(k)] / kept_;
    }
    if (kept_ == 0)
      for (int k = 0; k < n_; ++k) r[6 * n_ + 5 + k] = 1.f;
    // The cone's per-link residual at the peak.
    std::array<double, kMaxDof> cone{}, cone_s{};
    fits.linkFits(peak_q_, peak_tau_, cone.data(), cone_s.data(), kEventConeFriction);
    for (int k = 0; k < n_; ++k)
      r[7 * n_ + 5 + k] = static_cast<float>(cone[static_cast<size_t>(k)]);
    // How sharp the onset is: the fastest rise, and when the peak came.
    r[8 * n_ + 5] = static_cast<float>(max_rate_);
    r[8 * n_ + 6] = static_cast<float>(t_peak_ - t_first_);
  }

 private:
  int n_ = 0;
  long count_ = 0;
  JointVector sum_, sq_, peak_, first_, last_, peak_q_, peak_tau_;
  static constexpr int kKept = 8;
  std::array<JointVector, kKept> kept_q_, kept_tau_;
  int kept_ = 0;
  long stride_ = 1;
  double peak_norm_ = 0.0, peak_ratio_ = 0.0, dq_sum_ = 0.0, power_ = 0.0;
  double t_first_ = 0.0, t_last_ = 0.0, t_peak_ = 0.0;
  static constexpr double kRateStepS = 0.01;
  JointVector ref_tau_;
  double t_ref_ = 0.0, max_rate_ = 0.0;
};

/// The hard/soft features (Fig. 8): 1 s of tau_ext of every joint, a kFftPoints-point FFT,
/// the log magnitudes of its first kFftBins bins per joint.
inline constexpr int kFftPoints = 256;
inline constexpr int kFftBins = 128;

}  // namespace proprio::learn
