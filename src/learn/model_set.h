// A model set's model.json, read and checked against the robot and this build's features: one
// reader for `proprio evaluate` and for the streaming LearnedModels.
#pragma once

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "learn/features.h"
#include "proprio/error.h"
#include "proprio/robot_model.h"

namespace proprio::learn {

inline constexpr const char* kFeatureName = "tau_ext, its change over the window, max |tau_ext|/th";

/// A feature scaler of model.json: `mean` and `scale` arrays of `count` finite numbers, every
/// scale non-zero. Throws proprio::Error naming the file and the key otherwise.
inline void checkScaler(const nlohmann::json& meta, const char* mean, const char* scale, int count,
                        const std::string& path) {
  for (const char* key : {mean, scale}) {
    if (!meta.contains(key) || !meta[key].is_array())
      throw Error(path + ": '" + key + "' must be an array of " + std::to_string(count) +
                  " numbers");
    const nlohmann::json& a = meta[key];
    if (static_cast<long long>(a.size()) != count)
      throw Error(path + ": '" + key + "' has " + std::to_string(a.size()) +
                  " entries, the features have " + std::to_string(count));
    for (size_t i = 0; i < a.size(); ++i) {
      const bool ok = a[i].is_number() && std::isfinite(a[i].get<double>()) &&
                      (key != scale || a[i].get<double>() != 0.0);
      if (!ok)
        throw Error(path + ": '" + key + "'[" + std::to_string(i) + "] = " + a[i].dump() +
                    (key == scale ? " is not a finite non-zero number" : " is not finite"));
    }
  }
}

/// The checks of readModelSet on parsed metadata; `path` names the file in errors.
inline void checkModelSetMeta(const nlohmann::json& meta, const std::string& path_text,
                              const RobotModel& model) {
  const std::filesystem::path path(path_text);
  if (meta.value("format", "") != "proprio-detection-models")
    throw Error(path.string() + ": not a proprio detection model set");
  if (meta.value("robot", "") != model.name() || meta.value("joints", 0) != model.dof())
    throw Error(path.string() + ": trained for robot '" + meta.value("robot", std::string("?")) +
                "' (" + std::to_string(meta.value("joints", 0)) + " joints), not '" + model.name() +
                "'");
  if (meta.value("features", "") != kFeatureName)
    throw Error(path.string() + ": trained on features '" +
                meta.value("features", std::string("?")) + "', this build computes '" +
                kFeatureName + "'");
  if (meta.contains("event_classes") && !meta["event_classes"].empty() &&
      meta.value("event_features", "") != kEventFeatureName)
    throw Error(path.string() + ": event classes trained on features '" +
                meta.value("event_features", std::string("?")) + "', this build computes '" +
                kEventFeatureName + "' (train again)");
  checkScaler(meta, "mean", "scale", 2 * model.dof() + 1, path.string());
  if (meta.contains("isolation_mean")) {
    const nlohmann::json& c = meta.contains("isolation_feature_count")
                                  ? meta["isolation_feature_count"]
                                  : nlohmann::json();
    if (!c.is_number_integer() || c.get<long long>() < 1 || c.get<long long>() > 100000)
      throw Error(path.string() + ": 'isolation_feature_count' must be a positive integer, got " +
                  c.dump());
    checkScaler(meta, "isolation_mean", "isolation_scale", c.get<int>(), path.string());
  }
  const nlohmann::json& w = meta.contains("window_s") ? meta["window_s"] : nlohmann::json(0.02);
  if (!w.is_number() || !(w.get<double>() > 0.0) || !(w.get<double>() <= 10.0))
    throw Error(path.string() + ": 'window_s' must be a number in (0, 10] s, got " + w.dump());
  for (const char* key : {"seed", "train_share", "validation_share", "estimator"})
    if (meta.contains(key) &&
        (meta[key].is_null() || meta[key].is_object() || meta[key].is_array()))
      throw Error(path.string() + ": '" + key + "' has the wrong type, got " + meta[key].dump());
}

/// Throws proprio::Error naming the file when it is missing, malformed, not a model set, or
/// trained for another robot or feature set.
inline nlohmann::json readModelSet(const std::string& dir, const RobotModel& model) {
  const std::filesystem::path path = std::filesystem::path(dir) / "model.json";
  std::ifstream in(path);
  if (!in) throw Error(path.string() + ": cannot open (a model set from proprio train)");
  nlohmann::json meta;
  try {
    meta = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path.string() + ": " + e.what());
  }
  if (!meta.is_object()) throw Error(path.string() + ": top level must be a JSON object");
  try {
    checkModelSetMeta(meta, path.string(), model);
  } catch (const nlohmann::json::exception& e) {  // a key of the wrong type
    throw Error(path.string() + ": " + e.what());
  }
  return meta;
}

}  // namespace proprio::learn
