// A model set's model.json, read and checked against the robot and this build's features: one
// reader for `proprio evaluate` and for the streaming LearnedModels.
#pragma once

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "learn/features.h"
#include "proprio/error.h"
#include "proprio/robot_model.h"

namespace proprio::learn {

inline constexpr const char* kFeatureName = "tau_ext, its change over the window, max |tau_ext|/th";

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
  return meta;
}

}  // namespace proprio::learn
