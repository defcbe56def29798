// Learned detectors on small simulated recordings: they train, persist, load, beat chance, and
// refuse inputs they were not trained for.
#include "proprio/train/learning.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "proprio/core/error.h"
#include "proprio/core/monitor.h"
#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/core/results.h"
#include "proprio/core/rise.h"
#include "proprio/sim/simulator.h"
#include "proprio/train/evaluation.h"

namespace proprio {
namespace {
namespace fs = std::filesystem;

class Learning : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("proprio_learn_" + std::to_string(::getpid()));
    const RobotModel model = RobotModel::load("iiwa14");
    int seed = 1;
    for (const char* scenario : {"mixed", "mixed", "hard_static", "hard_static", "soft_dynamic",
                                 "soft_dynamic", "hard_dynamic", "free"}) {
      SimulationOptions o;
      o.scenario = scenario;
      o.duration_s = 60.0;
      o.output_rate_hz = 100.0;
      o.seed = static_cast<std::uint64_t>(seed++);
      const fs::path dir = root_ / (std::string(scenario) + "_" + std::to_string(seed));
      simulate(model, "iiwa14", o).save(dir.string());
      dirs_.push_back(dir.string());
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }
  static fs::path root_;
  static std::vector<std::string> dirs_;
};
fs::path Learning::root_;
std::vector<std::string> Learning::dirs_;

TEST_F(Learning, TrainsPersistsAndEvaluatesEveryLearner) {
  const RobotModel model = RobotModel::load("iiwa14");
  const std::string models = (root_ / "models").string();
  LearningOptions o;
  o.max_train_samples = 8000;  // enough for the test, quick to train
  o.max_train_samples_knn_svm = 3000;
  trainDetectors(model, dirs_, models, o);
  for (const auto& name : detectionLearners())
    EXPECT_TRUE(fs::exists(fs::path(models) / (name + ".yml"))) << name;
  ASSERT_TRUE(fs::exists(fs::path(models) / "model.json"));
  const auto rows = evaluateDetectors(model, dirs_, models);
  std::map<std::string, double> accuracy;
  for (const auto& r : rows) {
    EXPECT_EQ(r.split, "test");
    if (r.task == "detection" && r.metric == "accuracy") accuracy[r.method] = r.value;
  }
  ASSERT_EQ(accuracy.size(), detectionLearners().size() + 1);  // + the threshold method
  // Contact is a minority class: a learner must do better than "never in contact".
  for (const char* m : {"dtree", "mlp", "rf", "threshold"}) EXPECT_GT(accuracy[m], 0.85) << m;
  // The paper's figure stands beside its learners only; the forest is beyond its table.
  for (const auto& r : rows)
    if (r.task == "detection" && r.metric == "accuracy")
      EXPECT_EQ(r.paper.has_value(), r.method != "rf") << r.method;
  // Link isolation and point regression rows, finite, for every model trained.
  std::map<std::string, double> isolation, point;
  for (const auto& r : rows) {
    if (r.task == "isolation") isolation[r.method] = r.value;
    if (r.task == "localization" && r.metric == "rmse_l_cm") point[r.method] = r.value;
  }
  for (const char* m : {"threshold", "iso_dtree", "iso_knn", "iso_mlp", "iso_rf"}) {
    ASSERT_TRUE(isolation.count(m)) << m;
    EXPECT_TRUE(std::isfinite(isolation[m])) << m;
  }
  // (Four minutes of data leave a handful of test trajectories: their quality is measured on the
  // paper corpus by `proprio evaluate`, docs/design/learning.md; here the models must be usable: a
  // network whose training diverged predicts NaN.)
  // Hard vs soft: a confusion matrix per window placement that adds up to its events.
  std::map<std::string, std::map<std::string, ResultRow>> hardness;
  for (const auto& r : rows)
    if (r.task == "hardness") hardness[r.method][r.metric] = r;
  ASSERT_FALSE(hardness.empty());
  int chosen = 0;
  for (auto& [method, m] : hardness) {
    chosen += method.back() == '*' ? 1 : 0;
    const double sum = m["hard_as_hard"].value + m["hard_as_soft"].value + m["soft_as_soft"].value +
                       m["soft_as_hard"].value;
    EXPECT_EQ(sum, static_cast<double>(*m["accuracy"].n)) << method;
    EXPECT_NEAR(m["accuracy"].value, (m["hard_as_hard"].value + m["soft_as_soft"].value) / sum,
                1e-12);
    // Every method, the FFT networks too, gives the mean of the two classes' recalls.
    ASSERT_TRUE(m.count("balanced_accuracy")) << method;
    const double hard = m["hard_as_hard"].value + m["hard_as_soft"].value;
    const double soft = m["soft_as_soft"].value + m["soft_as_hard"].value;
    if (hard > 0 && soft > 0)
      EXPECT_NEAR(m["balanced_accuracy"].value,
                  0.5 * (m["hard_as_hard"].value / hard + m["soft_as_soft"].value / soft), 1e-12)
          << method;
  }
  EXPECT_EQ(chosen, 1);  // one default, chosen on the validation split
  for (const char* m : {"point_nn1", "point_nn2", "point_rf", "surface"}) {
    ASSERT_TRUE(point.count(m)) << m;
    EXPECT_TRUE(std::isfinite(point[m])) << m;
  }
  // The surface method beside the networks: on the samples where it estimates (no more than
  // the networks'), and the networks again on exactly those.
  std::map<std::string, long> point_n;
  for (const auto& r : rows)
    if (r.task == "localization") point_n[r.method + "/" + r.metric] = r.n.value_or(-1);
  const long surface_n = point_n["surface/rmse_l_cm"];
  EXPECT_GT(surface_n, 0);
  EXPECT_LE(surface_n, point_n["point_nn1/rmse_l_cm"]);
  EXPECT_EQ(point_n["point_nn1/rmse_l_cm_surface_samples"], surface_n);
  // How early: detection recall within T never falls as T grows, and ends at most the recall.
  std::map<std::string, std::map<std::string, double>> det;
  for (const auto& r : rows)
    if (r.task == "detection") det[r.method][r.metric] = r.value;
  for (auto& [method, m] : det) {
    double prev = 0.0;
    for (const char* h : {"20ms", "50ms", "100ms", "200ms", "1000ms"}) {
      const std::string key = std::string("recall_within_") + h;
      ASSERT_TRUE(m.count(key)) << method << " " << key;
      EXPECT_GE(m[key], prev) << method << " " << key;
      prev = m[key];
    }
    EXPECT_LE(prev, m["event_recall"] + 1e-12) << method;
  }
  // Event classes: hardness and motion at every horizon, confusion matrices that add up; no
  // intent model without intended contacts in the training data; the duration class.
  std::map<std::string, int> horizons;
  bool duration = false;
  for (const auto& r : rows) {
    if ((r.task == "hardness" || r.task == "motion" || r.task == "intent") &&
        r.method.rfind("event_rf@", 0) == 0 && r.metric == "accuracy") {
      ++horizons[r.task];
      EXPECT_GE(r.value, 0.0);
      EXPECT_LE(r.value, 1.0);
    }
    duration |= r.task == "duration" && r.metric == "accuracy";
  }
  int event_isolation = 0;
  for (const auto& r : rows)
    event_isolation += r.task == "isolation" && r.method.rfind("event_rf@", 0) == 0;
  EXPECT_EQ(event_isolation, 5);
  EXPECT_EQ(horizons["hardness"], 5);
  EXPECT_EQ(horizons["motion"], 5);
  EXPECT_EQ(horizons.count("intent"), 0u);
  EXPECT_TRUE(duration);
  // The detection forest's vote share, chosen on the validation split: one candidate chosen,
  // by the rule (a share without validation false alarms first, then the most events).
  const fs::path meta_path = fs::path(models) / "model.json";
  nlohmann::json meta = nlohmann::json::parse(std::ifstream(meta_path));
  const auto& candidates = meta.at("forest_selection");
  ASSERT_EQ(candidates.size(), 5u);
  const nlohmann::json* picked = nullptr;
  for (const auto& c : candidates)
    if (c.at("chosen").get<bool>()) {
      EXPECT_EQ(picked, nullptr);
      picked = &c;
    }
  ASSERT_NE(picked, nullptr);
  EXPECT_EQ(picked->at("share"), meta.at("forest_share"));
  for (const auto& c : candidates)
    if (c.at("validation_false_alarms_per_hour").get<double>() == 0.0) {
      EXPECT_EQ(picked->at("validation_false_alarms_per_hour").get<double>(), 0.0);
      EXPECT_GE(picked->at("validation_event_recall").get<double>(),
                c.at("validation_event_recall").get<double>());
    }
  // Evaluation applies the set's share: at 1 (more than every tree) the forest never calls
  // contact.
  meta["forest_share"] = 1.0;
  std::ofstream(meta_path) << meta.dump();
  double never_recall = -1.0, share = -1.0;
  for (const auto& r : evaluateDetectors(model, dirs_, models)) {
    if (r.task == "detection" && r.method == "rf" && r.metric == "event_recall")
      never_recall = r.value;
    if (r.task == "detection" && r.method == "rf" && r.metric == "vote_share") share = r.value;
  }
  EXPECT_EQ(never_recall, 0.0);
  EXPECT_EQ(share, 1.0);  // and says so
  EXPECT_GT(det["rf"]["event_recall"], 0.0);
  // Hard/soft by the rise beside the forests: on every recording (all test), the events that
  // overlap a labelled contact, each called by the rise `proprio localize` measures (the
  // threshold method's τ_ext, its baseline, the observer's lag removed), against the label of
  // its first contact sample.
  long rise_cm[2][2] = {{0, 0}, {0, 0}};
  for (const std::string& dir : dirs_) {
    const Recording rec = Recording::load(dir);
    OfflineOptions oo;
    oo.keep_tau_ext = true;
    const OfflineResult det = runOffline(model, rec, oo);
    EventTorqueOptions torque;
    torque.rise.observer_gain = observerLagGain(oo.monitor);
    const std::vector<double> rises = eventRises(rec, det, model.defaults().thresholds, torque);
    const std::vector<EventSpan> spans = eventSpans(rec, det, torque.baseline);
    ASSERT_EQ(rises.size(), det.events.size());
    for (size_t k = 0; k < spans.size(); ++k) {
      size_t i = spans[k].first;
      while (i < spans[k].last && !(rec.truth[i].contact && rec.truth[i].event > 0)) ++i;
      const char* called = riseHardness(rises[k], RiseOptions{});
      if (i == spans[k].last || rec.truth[i].hardness.empty() || !called) continue;
      ++rise_cm[rec.truth[i].hardness == "hard"][std::string(called) == "hard"];
    }
  }
  std::map<std::string, double> by_rise;
  for (const auto& r : evaluateDetectors(model, dirs_, models, {}, true))
    if (r.task == "hardness" && r.method == "rise@200ms") by_rise[r.metric] = r.value;
  ASSERT_TRUE(by_rise.count("accuracy"));
  EXPECT_EQ(by_rise["hard_as_hard"], rise_cm[1][1]);
  EXPECT_EQ(by_rise["hard_as_soft"], rise_cm[1][0]);
  EXPECT_EQ(by_rise["soft_as_soft"], rise_cm[0][0]);
  EXPECT_EQ(by_rise["soft_as_hard"], rise_cm[0][1]);
  EXPECT_GT(rise_cm[1][1] + rise_cm[0][0], 0);
  // The validation split instead: other samples (the split is by trajectory), said so.
  const auto val = evaluateDetectors(model, dirs_, models, {}, false, nullptr, true);
  long test_n = 0, val_n = 0;
  for (const auto& r : rows)
    if (r.task == "detection" && r.method == "threshold" && r.metric == "accuracy") test_n = *r.n;
  for (const auto& r : val) {
    EXPECT_EQ(r.split, "validation");
    if (r.task == "detection" && r.method == "threshold" && r.metric == "accuracy") val_n = *r.n;
  }
  EXPECT_GT(val_n, 0);
  EXPECT_NE(val_n, test_n);
}

TEST_F(Learning, RefusesModelsForAnotherRobotOrAMissingSet) {
  const RobotModel model = RobotModel::load("iiwa14");
  const std::string models = (root_ / "models_refuse").string();
  LearningOptions o;
  o.max_train_samples = 3000;
  o.max_train_samples_knn_svm = 1000;
  trainDetectors(model, {dirs_[0]}, models, o);
  const RobotModel panda = RobotModel::load("panda");
  try {
    evaluateDetectors(panda, {dirs_[0]}, models);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("trained for robot 'iiwa14'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(evaluateDetectors(model, {dirs_[0]}, (root_ / "nothing").string()), Error);
  std::ofstream(fs::path(models) / "model.json") << "{\"format\": \"something else\"}";
  EXPECT_THROW(evaluateDetectors(model, {dirs_[0]}, models), Error);
}

}  // namespace
}  // namespace proprio

namespace proprio {
namespace {

// Fixed seeds: training twice on the same data writes the same model files, whichever worker
// thread trains which model.
TEST_F(Learning, SameSeedGivesTheSameModels) {
  const RobotModel model = RobotModel::load("iiwa14");
  LearningOptions o;
  o.max_train_samples = 3000;
  o.max_train_samples_knn_svm = 1000;
  const std::vector<std::string> some(dirs_.begin(), dirs_.begin() + 4);
  const fs::path a = root_ / "seed_a", b = root_ / "seed_b";
  trainDetectors(model, some, a.string(), o);
  trainDetectors(model, some, b.string(), o);
  int compared = 0;
  for (const auto& entry : fs::directory_iterator(a)) {
    if (entry.path().extension() != ".yml") continue;
    std::ifstream fa(entry.path()), fb(b / entry.path().filename());
    const std::string sa((std::istreambuf_iterator<char>(fa)), {}),
        sb((std::istreambuf_iterator<char>(fb)), {});
    EXPECT_EQ(sa, sb) << entry.path().filename();
    ++compared;
  }
  EXPECT_GE(compared, 10);
}

}  // namespace
}  // namespace proprio
