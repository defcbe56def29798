// The visual report: one self-contained HTML file (no network, no CDN) with, per recording,
// τ_ext per joint over time with its thresholds, the detected events shaded and the ground
// truth beside them (zoom and pan); per event, link, point and force on a 3-D view of the arm's
// capsules at the event's torque peak, with its classes and alternatives; and summary tables
// (detection, isolation, localization, classification, confusion matrices, the delay
// distribution, the paper's figures beside ours). `proprio report` and `proprio demo` write it.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"
#include "proprio/localization/event_localizer.h"
#include "proprio/train/evaluation.h"

namespace proprio {

struct ReportOptions {
  /// Detection as `proprio detect` runs it (keep_tau_ext is set by the report).
  OfflineOptions offline;
  /// The localizer at each event's torque peak, as `proprio localize` runs it: the noise per
  /// joint measured on each recording's quiet samples unless joint_noise_nm is set.
  LocalizerOptions localizer;
  /// Its method: the surface method, or the contact tracker (which also reports two contacts at
  /// once).
  LocalizationMethod method = LocalizationMethod::kSurface;
  /// Each event's torque: averaged over the stream's window (EventLocalizerOptions::average_s).
  EventTorqueOptions torque{EventLocalizerOptions{}.average_s, TorqueBaseline{}, false,
                            RiseOptions{}};
  /// A learned model set for each event's classes: "" the robot's shipped set (none when it has
  /// none), "none" no classes.
  std::string models_dir;
  /// Events to show instead of those detected here (JSON Lines of docs/guide/formats.md, e.g. from
  /// `proprio localize` or the ROS node): "" none. With several recordings each line names its
  /// recording (`recording`, as `proprio localize` writes it); with one, every line is its.
  std::string events_file;
  /// Per recording and joint, at most about this many points of τ_ext (the minimum and maximum
  /// of each stretch of samples: peaks stay visible).
  int max_points = 4000;
  std::string title = "proprio report";
};

struct ReportRecording {
  std::string name;  ///< shown, and matched against the events' `recording`
  const Recording* recording = nullptr;
  RobotModel model;
};

/// The report's HTML: one self-contained page (docs/guide/report.md).
/// @param recordings the recordings, each with its model and detection
/// @param options title, events file, models, point budget
/// @param progress if given, called with a message after each stage
/// @return the page
/// @throws proprio::Error on bad input (an events file's line, a model set)
std::string makeReport(const std::vector<ReportRecording>& recordings, const ReportOptions& options,
                       const std::function<void(const std::string&)>& progress = {});

}  // namespace proprio
