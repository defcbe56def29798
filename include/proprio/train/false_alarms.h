// The detector's false-alarm rate by design: the tail of its detection statistic on contact-free
// motion, fitted on some recordings and checked on others.
#pragma once

#include <vector>

#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"

namespace proprio {

/// A Gumbel law for a per-block statistic of contact-free motion: the largest detection ratio
/// r = max_i |τ_ext,i − offset_i| / th_i, or the alarm scale (QuietRatios::alarm_scales), whose
/// rate over 1 is the detector's false-alarm rate.
struct RatioTail {
  double block_s = 1.0;   ///< the blocks' length, s
  long blocks = 0;        ///< the blocks it was fitted on
  double location = 0.0;  ///< μ
  double scale = 0.0;     ///< β (0: no fit)
  /// @param level a value of r
  /// @return P(a block's largest r exceeds level) = 1 − exp(−exp(−(level − μ)/β))
  double probabilityOver(double level) const;
  /// @param level a value of r
  /// @return the expected number of blocks per hour whose largest r exceeds level
  double perHour(double level) const;
};

/// Fits a Gumbel law to block maxima by probability-weighted moments (β = l₂ / ln 2,
/// μ = l₁ − γ β; Hosking 1985): stable for the few thousand blocks an hour holds.
/// @param maxima the blocks' largest r (at least two)
/// @param block_s the blocks' length, s
/// @return the fit; scale 0 when fewer than two maxima, or all equal
RatioTail fitRatioTail(const std::vector<double>& maxima, double block_s);

/// The contact-free stretches of one recording, with the detector's statistic over them.
struct QuietRatios {
  std::vector<double> maxima;  ///< per whole block of contact-free samples, its largest r
  /// Per block, its alarm scale: the largest factor c such that the detector's announcement rule
  /// (a stretch of r / c over 1 that lasts min_duration_s, or whose ∫(r / c − 1)dt reaches
  /// announce_evidence_s) fires in it. A false alarm at the thresholds in use is a block with
  /// c > 1 (0: the rule fires at no scale). The detector's own release and re-arming are not
  /// replayed: stretches within one block are taken on their own.
  std::vector<double> alarm_scales;
  double hours = 0.0;  ///< the blocks' time, h
  int alarms = 0;      ///< events the detector started on a contact-free sample
};

/// Runs the monitor over a labelled recording and takes r per accepted sample, in blocks of
/// block_s that hold no labelled contact and start skip_after_s or more after one (and 0.5 s
/// after the recording's start, as noContactQuantile); the thresholds and offset are the ones the
/// detector compared with at each sample (adaptive ones included).
/// @param model the robot
/// @param rec a labelled recording
/// @param options the monitor's options
/// @param block_s the blocks' length, s
/// @param skip_after_s how long after a contact its aftermath lasts, s
/// @return the block maxima and alarm scales, their hours and the alarms among them
/// @throws proprio::Error when the recording is not labelled
QuietRatios quietRatios(const RobotModel& model, const Recording& rec,
                        const OfflineOptions& options, double block_s = 1.0,
                        double skip_after_s = 0.3);

}  // namespace proprio
