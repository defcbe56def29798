// A whole recording through the streaming pipeline: the events, each one's final estimate and
// classes, as a front end that streamed it would have reported them. What "the streaming path
// is canonical" means offline: the same objects, sample by sample. The one thing an offline user
// has that a stream has not is the whole recording's quiet noise (AnalysisNoise).
#pragma once

#include <vector>

#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/pipeline/pipeline.h"

namespace proprio {

/// Where the localizer's τ_ext noise (LocalizerOptions::noise.joint_nm) comes from.
enum class AnalysisNoise {
  /// The RMS over the whole recording's quiet samples (quietTorqueRms: 0.3 s or more from any
  /// event, less the baseline), from a first pass of the monitor alone, held for the whole
  /// recording: what an offline user has.
  kRecording,
  /// Measured while streaming (EventLocalizerOptions::measure_noise), as a live front end does:
  /// the options' own noise until noise_min_s of quiet samples were seen.
  kCausal,
};

struct AnalysisOptions {
  /// A noise given in the options (localizer.localizer.noise.joint_nm) is held for the whole
  /// recording either way; this is where it comes from when none is given.
  AnalysisNoise noise = AnalysisNoise::kRecording;
  /// A time gap longer than this between two samples restarts the pipeline (reset()), s (as
  /// OfflineOptions::reset_gap_s).
  double reset_gap_s = OfflineOptions{}.reset_gap_s;
  /// Keep every sample's τ_ext (RecordingAnalysis::tau_ext).
  bool keep_tau_ext = false;
};

struct RecordingAnalysis {
  /// The monitor's events in order, as they stood when they ended (or at the recording's end).
  std::vector<Event> events;
  /// Per event, its last estimate: at its torque peak once it ended (EventLocalizer's final
  /// estimate), else the last made; invalid when none was (or without localization).
  std::vector<ContactEstimate> estimates;
  /// Per event, its classes as last told (learned, or the rise's hardness).
  std::vector<EventClasses> classes;
  /// Per sample with keep_tau_ext (zeros where rejected), N·m.
  std::vector<JointVector> tau_ext;
  /// The noise held for the whole recording, N·m: the options' own, else with kRecording the
  /// quiet RMS; empty where it was measured while streaming (kCausal, or too few quiet samples).
  JointVector joint_noise_nm;
  long resets = 0;             ///< restarts across time gaps
  double us_per_sample = 0.0;  ///< the pipeline's mean cost per sample
};

/// Streams a recording through one CollisionPipeline.
/// @param model the robot
/// @param rec the recording
/// @param options the pipeline's options
/// @param analysis the restarts and what to keep
/// @return the events, their estimates and classes
/// @throws proprio::Error when the pipeline refuses its options
RecordingAnalysis analyzeRecording(const RobotModel& model, const Recording& rec,
                                   const PipelineOptions& options = {},
                                   const AnalysisOptions& analysis = {});

}  // namespace proprio
