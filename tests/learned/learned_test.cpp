// The shipped learned models in the streaming path: they load, detect the collisions of a
// simulated stream, decide each collision's classes once, T after its start, and refuse
// another robot or a missing set by name.
#include "proprio/learned/learned.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>

#include "proprio/core/error.h"
#include "proprio/sim/simulator.h"
#include "proprio/train/evaluation.h"
#include "support/alloc_counter.h"

namespace proprio {
namespace {

TEST(LearnedModels, ShippedSetDetectsAndClassifiesAStream) {
  const RobotModel model = RobotModel::load("iiwa14");
  const std::string dir = LearnedModels::defaultDirectory(model);
  ASSERT_FALSE(dir.empty()) << "models/iiwa14/learned is missing (scripts/train-default-models.sh)";
  LearnedModels learned(model, dir);
  EXPECT_NE(learned.describe().find("svm"), std::string::npos) << learned.describe();
  EXPECT_TRUE(learned.classifiesHardness());  // its hardness is decided below
  SimulationOptions so;
  so.scenario = "mixed";
  so.duration_s = 120.0;
  so.output_rate_hz = 100.0;  // the rate the defaults were trained at
  so.seed = 77;
  const Recording rec = simulate(model, "iiwa14", so);
  CollisionMonitor monitor(model);
  std::vector<Event> events;
  std::vector<char> state;
  std::map<int, double> started, classified_at;
  int classified = 0;
  for (const Sample& s : rec.samples) {
    const MonitorOutput& out = monitor.update(s);
    if (out.detection.transition == Transition::kStarted)
      started[out.event->id] = out.event->t_start;
    const LearnedOutput& lo = learned.update(s, out);
    state.push_back(lo.detection.in_collision);
    if (lo.detection.transition == Transition::kStarted) events.push_back(*lo.event);
    if (lo.detection.transition == Transition::kEnded) events.back() = *lo.event;
    if (!lo.classified) continue;
    ++classified;
    EXPECT_EQ(classified_at.count(lo.classified_event), 0u) << "classified twice";
    classified_at[lo.classified_event] = s.t;
    ASSERT_NE(lo.hardness, nullptr);
    ASSERT_NE(lo.motion, nullptr);
    ASSERT_NE(lo.intent, nullptr);
    EXPECT_TRUE(std::string(lo.hardness) == "hard" || std::string(lo.hardness) == "soft");
    EXPECT_GE(lo.link, 1);
    EXPECT_LE(lo.link, 7);
  }
  ASSERT_GE(started.size(), 5u);
  // Every threshold event but possibly the last is classified, 200 ms (one sample more) after
  // its start.
  EXPECT_GE(classified, static_cast<int>(started.size()) - 1);
  for (const auto& [id, t] : classified_at) {
    EXPECT_GT(t, started[id] + 0.2) << id;
    EXPECT_LE(t, started[id] + 0.2 + 0.011) << id;
  }
  // The SVM's events against the truth: most contacts, few false alarms.
  const DetectionMetrics m = evaluateDetection(rec, events, state);
  EXPECT_GE(m.event_recall, 0.6) << m.detected_truth_events << "/" << m.truth_events;
  EXPECT_LE(m.false_alarms, 2);
}

// The learned detector's per-sample step does not allocate (the RBF SVM is evaluated in
// Eigen); only the rare sample that decides an event's classes runs OpenCV's forests, which do.
TEST(LearnedModels, PerSampleDetectionDoesNotAllocate) {
  const RobotModel model = RobotModel::load("iiwa14");
  const std::string dir = LearnedModels::defaultDirectory(model);
  ASSERT_FALSE(dir.empty());
  LearnedModels learned(model, dir);
  ASSERT_NE(learned.describe().find("allocation-free"), std::string::npos) << learned.describe();
  SimulationOptions so;
  so.scenario = "mixed";
  so.duration_s = 30.0;
  so.output_rate_hz = 100.0;
  so.seed = 5;
  const Recording rec = simulate(model, "iiwa14", so);
  CollisionMonitor monitor(model);
  long samples = 0, classifying = 0;
  for (const Sample& s : rec.samples) {
    const MonitorOutput& out = monitor.update(s);
    std::size_t n = 0;
    bool classified = false;
    {
      test::CountAllocations count;
      classified = learned.update(s, out).classified;
      n = count.count();
    }
    ++samples;
    if (classified) {
      ++classifying;
      continue;
    }
    ASSERT_EQ(n, 0u) << "allocation at t = " << s.t;
  }
  EXPECT_GT(samples, 2000);
  EXPECT_GT(classifying, 0);
}

TEST(LearnedModels, RefusesAnotherRobotAndAMissingSet) {
  const RobotModel iiwa = RobotModel::load("iiwa14");
  const RobotModel panda = RobotModel::load("panda");
  const std::string dir = LearnedModels::defaultDirectory(iiwa);
  ASSERT_FALSE(dir.empty());
  try {
    LearnedModels m(panda, dir);
    ADD_FAILURE() << "loaded iiwa14's models for the panda";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("trained for robot 'iiwa14'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(LearnedModels(iiwa, "/nonexistent/models"), Error);
  LearnedOptions o;
  o.detector = "knn";  // not in the shipped set
  try {
    LearnedModels m(iiwa, dir, o);
    ADD_FAILURE() << "no error for a missing model";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("knn.yml: no such model"), std::string::npos) << e.what();
  }
  EXPECT_EQ(LearnedModels::defaultDirectory(panda), "");
}

// A set whose model.json names a file it lacks, or holds another learner's file in its place,
// is refused with the file named (it ran silently without classes, or crashed).
TEST(LearnedModels, RefusesAnIncompleteOrSwappedSet) {
  namespace fs = std::filesystem;
  const RobotModel model = RobotModel::load("iiwa14");
  const fs::path set =
      fs::temp_directory_path() / ("proprio_learned_set_" + std::to_string(::getpid()));
  fs::remove_all(set);
  fs::copy(LearnedModels::defaultDirectory(model), set, fs::copy_options::recursive);
  EXPECT_NO_THROW(LearnedModels(model, set.string()));
  fs::remove(set / "event_intent_200ms.yml.gz");
  try {
    LearnedModels m(model, set.string());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("event_intent_200ms.yml.gz: listed in model.json"),
              std::string::npos)
        << e.what();
  }
  fs::copy_file(set / "iso_dtree.yml.gz", set / "event_intent_200ms.yml.gz");
  try {
    LearnedModels m(model, set.string());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("holds a model 'opencv_ml_dtree'"), std::string::npos)
        << e.what();
  }
  fs::remove_all(set);
}

// model.json is typed metadata with an integer format version: the shipped set (format 1, the
// feature sentences only) loads; a set of format 2 names its features by integer versions; every
// value that does not fit the robot, the estimator names or this build's features is refused
// with the file and the key named.
TEST(LearnedModels, ModelSetMetadataIsCheckedOnLoad) {
  namespace fs = std::filesystem;
  using nlohmann::json;
  const RobotModel model = RobotModel::load("iiwa14");
  const fs::path set =
      fs::temp_directory_path() / ("proprio_learned_meta_" + std::to_string(::getpid()));
  fs::remove_all(set);
  fs::copy(LearnedModels::defaultDirectory(model), set, fs::copy_options::recursive);
  const json shipped = json::parse(std::ifstream(set / "model.json"));
  ASSERT_EQ(shipped.value("version", 0), 1);  // the shipped set predates format 2
  EXPECT_NO_THROW(LearnedModels(model, set.string()));
  const auto refusal = [&](const std::function<void(json&)>& edit) -> std::string {
    json j = shipped;
    edit(j);
    std::ofstream(set / "model.json") << j.dump(1);
    try {
      LearnedModels m(model, set.string());
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  const auto refusedWith = [&](const std::function<void(json&)>& edit, const std::string& what) {
    const std::string e = refusal(edit);
    EXPECT_NE(e.find((set / "model.json").string()), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << "expected '" << what << "' in: " << e;
  };
  // Format 2: the integer versions, not the sentences, decide.
  EXPECT_EQ(refusal([](json& j) {
              j["version"] = 2;
              j["features"] = "renamed";
              j["feature_version"] = 1;
              j["isolation_feature_version"] = 1;
              j["event_feature_version"] = 1;
            }),
            "");
  refusedWith([](json& j) { j["version"] = 3; }, "format version 3, written by a newer proprio");
  refusedWith([](json& j) { j["version"] = "1"; }, "'version' must be an integer");
  refusedWith(
      [](json& j) {
        j["version"] = 2;
        j["feature_version"] = 2;
      },
      "trained on feature version 2, this build computes version 1 (train again)");
  refusedWith(
      [](json& j) {
        j["version"] = 2;
        j["feature_version"] = 1;
        j.erase("isolation_feature_version");
      },
      "isolation models trained on feature version -1");
  refusedWith([](json& j) { j["features"] = "q only"; }, "trained on features 'q only'");
  refusedWith([](json& j) { j["joints"] = 6; }, "trained for robot 'iiwa14' (6 joints)");
  refusedWith([](json& j) { j["estimator"] = "kalman"; }, "'estimator': ");
  refusedWith([](json& j) { j["feature_count"] = 14; },
              "'feature_count' must be an integer in [15, 15]");
  refusedWith([](json& j) { j["isolation_feature_count"] = 35; },
              "'isolation_feature_count' must be 36 for 7 joints, got 35");
  refusedWith([](json& j) { j["hardness"]["after"]["mean"].erase(0); },
              "'hardness.after': 'mean' has 895");
  refusedWith([](json& j) { j["hardness_default"] = "late"; }, "'hardness_default' names 'late'");
  refusedWith([](json& j) { j["event_classes"]["intent"]["200ms"]["file"] = "../svm.yml.gz"; },
              "must name a file of the set, got '../svm.yml.gz'");
  refusedWith([](json& j) { j["train_share"] = 0.9; },
              "'train_share' + 'validation_share' exceed 1");
  refusedWith([](json& j) { j["window_s"] = 0; }, "'window_s' must be a number in (0, 10] s");
  refusedWith([](json& j) { j["calibration"] = "none"; }, "'calibration' must be null or");
  fs::remove_all(set);
}

}  // namespace
}  // namespace proprio
