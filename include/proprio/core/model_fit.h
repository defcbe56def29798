// Does the robot model fit the robot whose samples these are? A recording declared as the
// wrong robot (a Panda's as the iiwa 14's: both have 7 joints) runs without an error and gives
// meaningless events; this check says so. Two tests, neither tuned on data:
//  - torque: the model's own external torque (the momentum observer with the monitor's
//    calibration, whatever estimator the monitor runs) against the model's fixed thresholds.
//    With a model that fits, contacts hold τ_ext over a threshold for a minority of the time;
//    a joint whose median |τ_ext| / threshold is above kMaxMedianRatio (1: over its threshold
//    more often than not) says the model's dynamics do not fit: another robot's, or the robot
//    carries a load (a hand, a tool) the model lacks; a fixed-threshold detector is then in
//    contact most of the time.
//  - limits: a joint beyond the model's position limits by more than kLimitMargin on more than
//    kMaxBeyondLimits of the samples says the model's joints are not these.
// Allocation-free per sample (a fixed histogram per joint); constructed once.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "proprio/core/monitor.h"

namespace proprio {

/// What the check found.
struct ModelFit {
  long samples = 0;  ///< samples judged (accepted by the monitor, past its warm-up)
  /// Per joint, the median of |τ_ext| / threshold over the samples (empty before any).
  JointVector median_ratio;
  /// Per joint, the share of samples beyond the position limits by more than kLimitMargin.
  JointVector beyond_limits;
  /// Enough samples were judged (ModelFitCheck::kMinSamples) to say anything.
  bool judged = false;
  /// Judged, and the joints stayed within the model's limits (the limits test).
  bool joints_fit = true;
  /// Judged, and τ_ext was under the thresholds on most samples (the torque test).
  bool dynamics_fit = true;
  /// Both tests passed (or too few samples to judge).
  bool fits = true;
  /// When it does not fit: one sentence naming the robot, the joints and the size, e.g.
  /// "the iiwa14 model does not fit these samples: the joints leave its position limits at
  /// joint 6 (50 % of samples) (is this recording of another robot?); its tau_ext is over the
  /// fixed threshold on most samples at joints 2 (4.3 x the threshold), 4 (2.4 x the
  /// threshold) (the model lacks a load ...)" (the medians).
  std::string warning;
};

class ModelFitCheck {
 public:
  static constexpr double kMaxMedianRatio = 1.0;
  static constexpr double kLimitMargin = 0.05;      ///< rad
  static constexpr double kMaxBeyondLimits = 0.01;  ///< share of the samples
  static constexpr long kMinSamples = 500;
  static constexpr int kBins = 400;          ///< of the ratio's histogram
  static constexpr double kBinWidth = 0.05;  ///< ratio per bin: 0 … 20, then overflow

  /// @param model the robot model to check
  /// @param options the monitor's options (its calibration is used when it was fitted for the
  ///   momentum observer; its thresholds, else the model's defaults, are the units)
  /// @throws proprio::Error when the monitor refuses the options
  ModelFitCheck(const RobotModel& model, const MonitorOptions& options = {});
  ~ModelFitCheck();
  /// One sample. Allocation-free; a rejected sample is not counted.
  /// @param sample the sample
  void add(const Sample& sample);
  /// @return what was found so far (allocates the warning's text)
  ModelFit result() const;
  /// @return the samples judged so far
  long samples() const { return samples_; }

 private:
  RobotModel model_;
  std::unique_ptr<CollisionMonitor> monitor_;
  JointVector inv_thresholds_;
  std::vector<long> histogram_;  // dof × (kBins + 1)
  std::vector<long> beyond_;     // per joint
  long samples_ = 0;
};

/// The check over a recording's first seconds (what the CLI and Python warn with).
/// @param model the robot model
/// @param samples the recording's samples
/// @param options the monitor's options
/// @param seconds the samples within this of the first are checked (enough to judge, and a
///   bounded cost on a long recording), s
/// @return what the check found
ModelFit checkModelFit(const RobotModel& model, const std::vector<Sample>& samples,
                       const MonitorOptions& options = {}, double seconds = 120.0);

}  // namespace proprio
