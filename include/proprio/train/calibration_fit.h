// Fitting a model-error calibration (proprio/core/calibration.h) on contact-free recordings: the
// offline, training side of the correction the monitor applies at run time.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "proprio/core/calibration.h"
#include "proprio/core/robot_model.h"

namespace proprio {

struct OfflineOptions;

struct CalibrationOptions {
  /// Seconds after a contact (or a monitor reset) whose samples are not used: the estimate
  /// decays and the observer warms up.
  double skip_after_s = 0.3;
  /// Ridge weight, relative to the mean diagonal of ΦᵀΦ: keeps unobservable parameters at 0.
  double ridge = 1e-6;
  /// Recordings without labels: rounds of setting aside the samples whose corrected τ_ext,i
  /// lies beyond trim_sigma robust deviations from its median (contacts), with skip_after_s
  /// before and after each, then refitting. Labels, or free motion, are much better (measured in
  /// tests/train/calibration, N·m left on free motion: 0.52 with labels, 2.8 trimmed without, 10.2
  /// untrimmed, 9.1 uncorrected).
  int trim_rounds = 3;
  double trim_sigma = 3.0;
  /// Share of each recording's trajectories held out to report the residual on unseen motion.
  double holdout_share = 0.2;
  std::uint64_t seed = 1;
  /// Fit the momentum terms δM(q) q̇ too (momentum estimator only), with q̇ low-passed at
  /// velocity_cutoff_hz (Calibration::velocity_cutoff_hz).
  bool inertial = true;
  double velocity_cutoff_hz = 5.0;
};

/// Checks a CalibrationOptions (fitCalibration calls it): skip_after_s in [0, 1e4] s, ridge in
/// [0, 1e6], trim_rounds in [0, 10], holdout_share in [0, 0.9], trim_sigma and
/// velocity_cutoff_hz positive.
/// @param options the options
/// @throws proprio::Error naming the field, the rule and the value
void checkOptions(const CalibrationOptions& options);

/// Fits a calibration on the contact-free samples of recordings (labelled: truth contact = 0;
/// unlabelled: every sample, with trimming). For the momentum observer the regressor columns go
/// through the observer's own filter, sample by sample.
/// @param model the robot
/// @param recordings recording directories of free motion (or with labelled contacts)
/// @param offline the monitor settings: its estimator and estimator options (any calibration in
///   it is ignored)
/// @param options held-out share, ridge, trimming, inertial terms
/// @param progress if given, called with a message after each pass
/// @return the calibration with its fit figures
/// @throws proprio::Error naming the recording on bad input, and when too few samples remain
Calibration fitCalibration(const RobotModel& model, const std::vector<std::string>& recordings,
                           const OfflineOptions& offline, const CalibrationOptions& options = {},
                           const std::function<void(const std::string&)>& progress = {});

}  // namespace proprio
