// The noise of τ_ext over a recording's quiet samples, as the localizer's link choice needs it
// (LocalizerOptions::noise.joint_nm), and the baseline that the noise is measured against.
#pragma once

#include <vector>

#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/localization/localization.h"

namespace proprio {

/// The mean τ_ext over the TorqueBaseline window before a time (localization.h).
/// @param rec the recording
/// @param tau_ext τ_ext per sample of rec, N·m
/// @param t the time the window ends at (less the gap), s
/// @param not_before no sample of the window is earlier than this, s
/// @param baseline the window and the gap
/// @param fallback what to return when no sample lies in the window (an event that starts right
///   after the previous one ended: that event's baseline); null: zero
/// @return the mean, N·m; zero when window_s is 0
JointVector baselineBefore(const Recording& rec, const std::vector<JointVector>& tau_ext, double t,
                           double not_before, const TorqueBaseline& baseline,
                           const JointVector* fallback = nullptr);

/// Per joint, the RMS of τ_ext over the quiet samples of a recording: the noise of the estimate
/// as the localizer's link choice needs it (LocalizerOptions::noise.joint_nm).
/// @param rec the recording
/// @param detection from runOffline with keep_tau_ext
/// @param margin_s quiet samples are at least this far from every detected event, s
/// @param min_samples fewer quiet samples than this give an empty result
/// @param baseline with window_s > 0, the RMS of τ_ext minus its baseline at each quiet sample
///   (the baseline's window quiet too): the noise of what the localizer is given then
/// @return the RMS per joint, N·m, or empty
JointVector quietTorqueRms(const Recording& rec, const OfflineResult& detection,
                           double margin_s = 0.3, long min_samples = 200,
                           const TorqueBaseline& baseline = {0.0, 0.0});

}  // namespace proprio
