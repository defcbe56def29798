// A whole recording through the streaming pipeline: the events, each one's final estimate and
// classes, as a front end that streamed it would have reported them. What "the streaming path
// is canonical" means offline: the same objects, sample by sample, no look at the future.
#pragma once

#include <vector>

#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/pipeline/pipeline.h"

namespace proprio {

struct AnalysisOptions {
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
