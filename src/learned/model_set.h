// A model set's model.json, typed: one reader and one writer for `proprio train`, `proprio
// evaluate` and the streaming LearnedModels, every value checked on load against the robot and
// this build's features.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "learned/features.h"
#include "proprio/core/robot_model.h"

namespace proprio::learn {

inline constexpr const char* kFeatureName = "tau_ext, its change over the window, max |tau_ext|/th";

/// Integer versions of the feature definitions a set's models were trained on (format 2 on).
/// Bump one when its features change: sets with another are refused ("train again"). Format-1
/// sets name their features only by the sentences kFeatureName, kIsolationFeatureName and
/// kEventFeatureName; those that match this build's sentences load with these versions.
inline constexpr int kFeatureVersion = 1;
inline constexpr int kIsolationFeatureVersion = 1;
inline constexpr int kEventFeatureVersion = 1;

/// The hard/soft network of one window placement: its input scaler and validation figures.
struct HardnessEntry {
  std::vector<float> mean, scale;  // kFftBins * dof each
  nlohmann::json stats;            // train_events, validation_accuracy, validation_events
};

/// One event-class forest (a class at a horizon): its file in the set and horizon.
struct EventClassEntry {
  std::string file;
  double horizon_s = 0.0;
  nlohmann::json stats;  // train_events, validation_accuracy, validation_events
};

/// model.json. Written by train (format kFormatVersion); format 1 (sets from before the typed
/// metadata, such as the shipped ones) still loads.
struct ModelSetMeta {
  /// 2: typed, integer feature versions; 1: the sentences only.
  static constexpr int kFormatVersion = 2;
  int version = kFormatVersion;
  std::string robot;
  int joints = 0;
  int feature_version = kFeatureVersion;
  int feature_count = 0;  // the per-sample features: 2 dof + 1
  std::vector<float> mean, scale;
  double window_s = 0.02;
  std::string estimator = "momentum";
  nlohmann::json calibration;  // null: none; else a calibration file's object
  unsigned long long seed = 1;
  double train_share = 0.6, validation_share = 0.2;
  long long train_samples = 0, train_samples_knn_svm = 0;
  std::vector<std::string> learners, data;
  nlohmann::json svm_selection = nlohmann::json::array();
  /// The detection forest calls contact where more than this share of its trees vote contact
  /// (chosen on the validation split; absent in older sets: the majority, 0.5); the candidates'
  /// validation figures.
  double forest_share = 0.5;
  nlohmann::json forest_selection = nlohmann::json::array();
  // The isolation and point models (absent: isolation_feature_count 0).
  int isolation_feature_version = kIsolationFeatureVersion;
  int isolation_feature_count = 0;
  std::vector<float> isolation_mean, isolation_scale;
  // The hard/soft networks by placement, the default placement.
  std::map<std::string, HardnessEntry> hardness;
  std::string hardness_default;
  // The event forests by class and horizon name ("200ms").
  int event_feature_version = kEventFeatureVersion;
  bool event_classes_listed = true;  // the key is there (evaluate's duration row goes with it)
  std::map<std::string, std::map<std::string, EventClassEntry>> event_classes;

  /// The metadata of parsed model.json; throws proprio::Error naming `path` and the key when a
  /// value is missing, of the wrong type or out of range, or the set was trained for another
  /// robot, another estimator name, other input sizes or other features.
  static ModelSetMeta fromJson(const nlohmann::json& j, const std::string& path,
                               const RobotModel& model);
  /// dir/model.json read and checked (fromJson); missing or malformed files named.
  static ModelSetMeta read(const std::string& dir, const RobotModel& model);
  /// model.json's object (format kFormatVersion; the feature sentences kept for older readers).
  nlohmann::json toJson() const;
  /// The event forest of a class at a horizon, or null.
  const EventClassEntry* eventClass(const std::string& cls, const std::string& horizon) const;
};

/// A feature scaler of model.json: `mean` and `scale` arrays of `count` finite numbers, every
/// scale non-zero. Throws proprio::Error naming the file and the key otherwise.
void checkScaler(const nlohmann::json& meta, const char* mean, const char* scale, int count,
                 const std::string& path);

}  // namespace proprio::learn
