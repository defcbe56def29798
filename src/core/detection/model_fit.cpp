// Whether a robot model fits the samples: the model's τ_ext against its thresholds, and the
// joints against its position limits.
#include "proprio/core/model_fit.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace proprio {
namespace {

// The monitor the check runs: the momentum observer on the model's dynamics (the robot's own
// estimate says nothing of the model), the calibration where it was fitted for it, and the
// fixed thresholds (the units of the test; adaptive ones would follow the misfit).
MonitorOptions checkOptions(const RobotModel& model, const MonitorOptions& given) {
  MonitorOptions o = given;
  o.estimator = EstimatorKind::kMomentum;
  if (!o.calibration.empty() && o.calibration.estimator != toString(EstimatorKind::kMomentum))
    o.calibration = Calibration{};
  o.detector = withModelDefaults(model, given.detector);
  o.detector.adaptive.enabled = false;
  return o;
}

std::string joints(const std::vector<std::pair<int, double>>& list, const char* unit) {
  std::string s;
  for (size_t i = 0; i < list.size(); ++i) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s%d (%.*f%s)", i ? ", " : "", list[i].first + 1,
                  list[i].second < 10 ? 1 : 0, list[i].second, unit);
    s += buf;
  }
  return s;
}

}  // namespace

ModelFitCheck::ModelFitCheck(const RobotModel& model, const MonitorOptions& options)
    : model_(model) {
  monitor_ = std::make_unique<CollisionMonitor>(model, checkOptions(model, options));
  inv_thresholds_ = monitor_->options().detector.thresholds.cwiseInverse();
  histogram_.assign(static_cast<size_t>(model.dof()) * (kBins + 1), 0);
  beyond_.assign(static_cast<size_t>(model.dof()), 0);
}

ModelFitCheck::~ModelFitCheck() = default;

void ModelFitCheck::add(const Sample& sample) {
  const MonitorOutput& out = monitor_->update(sample);
  if (out.status != Status::kOk) return;
  ++samples_;
  const int dof = model_.dof();
  const JointVector& lo = model_.positionLower();
  const JointVector& hi = model_.positionUpper();
  for (int j = 0; j < dof; ++j) {
    const double r = std::abs(out.tau_ext[j]) * inv_thresholds_[j];
    const long bin = std::min<long>(kBins, static_cast<long>(r / kBinWidth));
    ++histogram_[static_cast<size_t>(j) * (kBins + 1) + static_cast<size_t>(bin)];
    const double q = sample.q[j];
    if (q < lo[j] - kLimitMargin || q > hi[j] + kLimitMargin) ++beyond_[static_cast<size_t>(j)];
  }
}

ModelFit ModelFitCheck::result() const {
  ModelFit f;
  f.samples = samples_;
  if (samples_ == 0) return f;
  const int dof = model_.dof();
  f.median_ratio.resize(dof);
  f.beyond_limits.resize(dof);
  std::vector<std::pair<int, double>> over, beyond;
  for (int j = 0; j < dof; ++j) {
    // The median: the bin holding the middle sample, at its upper edge (an overflow: its lower).
    const long* h = &histogram_[static_cast<size_t>(j) * (kBins + 1)];
    long seen = 0;
    int bin = 0;
    for (; bin < kBins; ++bin) {
      seen += h[bin];
      if (2 * seen >= samples_) break;
    }
    f.median_ratio[j] = (bin + (bin < kBins ? 1 : 0)) * kBinWidth;
    f.beyond_limits[j] = static_cast<double>(beyond_[static_cast<size_t>(j)]) / samples_;
    if (f.median_ratio[j] > kMaxMedianRatio) over.emplace_back(j, f.median_ratio[j]);
    if (f.beyond_limits[j] > kMaxBeyondLimits) beyond.emplace_back(j, 100.0 * f.beyond_limits[j]);
  }
  f.judged = samples_ >= kMinSamples;
  if (!f.judged) return f;
  f.joints_fit = beyond.empty();
  f.dynamics_fit = over.empty();
  f.fits = f.joints_fit && f.dynamics_fit;
  if (f.fits) return f;
  f.warning = "the " + model_.name() + " model does not fit these samples:";
  if (!f.joints_fit)
    f.warning += " the joints leave its position limits at joint" +
                 std::string(beyond.size() > 1 ? "s " : " ") + joints(beyond, " % of samples") +
                 " (is this recording of another robot?)";
  if (!f.joints_fit && !f.dynamics_fit) f.warning += ";";
  if (!f.dynamics_fit)
    f.warning += " its tau_ext is over the fixed threshold on most samples at joint" +
                 std::string(over.size() > 1 ? "s " : " ") + joints(over, " x the threshold") +
                 " (the model lacks a load, such as a hand or a tool, or is another robot's: "
                 "proprio calibrate fits the difference)";
  return f;
}

ModelFit checkModelFit(const RobotModel& model, const std::vector<Sample>& samples,
                       const MonitorOptions& options, double seconds) {
  ModelFitCheck check(model, options);
  if (samples.empty()) return check.result();
  const double until = samples.front().t + seconds;
  for (const Sample& s : samples) {
    if (s.t > until) break;
    check.add(s);
  }
  return check.result();
}

}  // namespace proprio
