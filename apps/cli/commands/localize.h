// `proprio localize` in two files: what its stages (localize_stages.cpp: detect a recording,
// localize its events in batch or through the stream) share with the command (localize.cpp:
// held-out selections, result rows, options). Private to the CLI.
#pragma once

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>
#include "common.h"
#include "proprio/core/atomic_file.h"
#include "proprio/core/calibration.h"
#include "proprio/core/dynamics.h"
#include "proprio/core/error.h"
#include "proprio/core/offline.h"
#include "proprio/core/parallel.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"
#include "proprio/core/skeleton.h"
#include "proprio/localization/events_json.h"
#include "proprio/localization/localization.h"
#include "proprio/pipeline/analysis.h"
#include "proprio/train/evaluation.h"
#include "proprio/train/paper.h"

namespace proprio::cli::localizing {
namespace fs = std::filesystem;

struct LocalizeArgs {
  std::vector<std::string> data;
  std::string robot;
  std::string method = "surface";  // paper, surface, both
  std::string events_file;
  bool json = false;
  bool track = false;
  // Surface and paper methods: each event localized over its recorded samples (localizeEvents)
  // in place of the streaming pipeline.
  bool batch = false;
  bool causal_noise = false;  // the stream's noise measured causally, not the recording's
  double friction = LocalizerOptions{}.surface.friction;
  double tangential_penalty = LocalizerOptions{}.surface.tangential_penalty;
  double distal_floor_nm = LocalizerOptions{}.link_choice.distal_floor_nm;
  double link_tolerance = LocalizerOptions{}.link_choice.tolerance;
  double posterior_temperature = LocalizerOptions{}.surface.posterior_temperature;
  double min_joint_noise = LocalizerOptions{}.noise.min_joint_nm;
  std::vector<double> joint_noise;  // LocalizerOptions::noise.joint_nm; empty: the default
  bool oracle_torque = false;       // localize from the labels' exact J(p)^T F (a diagnostic bound)
  // tau_ext averaged over +-this around the torque peak: the stream's window, in ms
  double average_ms = 1000.0 * EventLocalizerOptions{}.average_s;
  // The mean tau_ext over baseline_ms before an event, ending baseline_gap_ms before its start,
  // is subtracted.
  double baseline_ms = 1000.0 * TorqueBaseline{}.window_s;
  double baseline_gap_ms = 1000.0 * TorqueBaseline{}.gap_s;
  double rise_window_ms = 1000.0 * RiseOptions{}.window_s;    // the rise's peak within this
  double hard_rise_ms = 1000.0 * RiseOptions{}.hard_below_s;  // hard: a faster rise
  double relative_noise = LocalizerOptions{}.noise.relative;
  double link_temperature = LocalizerOptions{}.link_choice.temperature;
  double link_set_mass = LocalizerOptions{}.link_choice.link_set_mass;
  double track_temperature = ContactTrackerOptions{}.temperature;
  double track_temperature_rate = ContactTrackerOptions{}.temperature_rate;
  double track_set_mass = ContactTrackerOptions{}.link_set_mass;
  double track_friction = ContactTrackerOptions{}.friction;
  double track_occam = ContactTrackerOptions{}.occam_nats;
  int max_contacts = SeveralContactsOptions{}.max_contacts;
  double several_rate = SeveralContactsOptions{}.max_chi2_rate;
  double force_scale = LocalizerOptions{}.surface.force_scale_n;
  bool calibrate_held_out = false;  // each recording with a calibration fitted on the others
  // Each recording with the relative noise of these chosen on the others (empty: relative_noise).
  std::vector<double> relative_noise_held_out;
  CommonDetectOptions common;
};

// The paper's Table 3: analytical method, RMSE of the contact point along the robot.
inline const double kPaperRmseCm = *paper::figure("point_rmse_cm", "analytical");

// One recording localized: per method its run, the events as JSON Lines (from the first
// method), and the stderr summary.
struct LocalizedRecording {
  std::string scenario;
  bool labelled = false;
  std::vector<LocalizationRun> runs;  // per method, in the order asked
  std::string lines, summary;
};

// One recording loaded and its events detected, with what localizing them needs: the first
// stage of localizeRecording. The localizer's options (the relative noise among them) change
// only the second, so a recording localized with several of them is detected once.
struct DetectedRecording {
  std::string dir;
  Recording rec;
  RobotModel model;
  OfflineOptions options;
  OfflineResult det;
  EventTorqueOptions torque;
  JointVector quiet_rms;   // τ_ext's noise per joint on the quiet samples (before --oracle-torque)
  JointVector thresholds;  // the monitor's, to find each event's torque peak
};

std::vector<LocalizationMethod> localizeMethods(const std::string& method);
std::string runSummaryLine(LocalizationMethod method, const LocalizationRun& run, bool labelled);
DetectedRecording detectRecording(const LocalizeArgs& a, const std::string& dir, bool show_progress,
                                  const Calibration* held_out, const char* need_labels = nullptr);
LocalizedRecording localizeDetected(const LocalizeArgs& a, const DetectedRecording& d,
                                    bool show_progress, bool tag_events, double relative_noise);
LocalizedRecording localizeRecording(const LocalizeArgs& a, const std::string& dir,
                                     bool show_progress, bool tag_events,
                                     const Calibration* held_out = nullptr);

}  // namespace proprio::cli::localizing
