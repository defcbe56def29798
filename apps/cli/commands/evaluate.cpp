// proprio evaluate: the learned models and the threshold method on the test split.
#include <cmath>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "proprio/core/calibration.h"
#include "proprio/core/results.h"
#include "proprio/core/robot_model.h"
#include "proprio/train/evaluation.h"
#include "proprio/train/learning.h"

namespace proprio::cli {
namespace {

// evaluate's rows by "task/method" and metric, and the keys in their first order.
struct EvaluationTable {
  std::map<std::string, std::map<std::string, ResultRow>> by;
  std::vector<std::string> order;
  explicit EvaluationTable(const std::vector<ResultRow>& rows) {
    for (const auto& r : rows) {
      const std::string key = r.task + "/" + r.method;
      if (!by.count(key)) order.push_back(key);
      by[key][r.metric] = r;
    }
  }
};

std::string methodOf(const std::string& key) { return key.substr(key.find('/') + 1); }

std::string taskOf(const std::string& key) { return key.substr(0, key.find('/')); }

// Table 1 and how early the events are found.
void printDetectionTables(EvaluationTable& t, bool all_test) {
  auto& by = t.by;
  const auto& order = t.order;
  std::cout << (all_test ? "Table 1, detection on every sample (--all-test)\n"
                         : "Table 1, detection on the test split (by trajectory)\n");
  std::cout << "| method | frame accuracy | paper | without contacts under 1 N | event recall | "
               "false alarms / h | delay median / p95 (ms) | us per sample |\n";
  std::cout << "|---|---|---|---|---|---|---|---|\n";
  for (const auto& key : order) {
    auto& r = by[key];
    if (!r.count("accuracy") || !r.count("event_recall")) continue;
    std::cout << "| " << methodOf(key)
              << (r.count("vote_share") ? " (vote share " + fmt("%.1f", r["vote_share"].value) + ")"
                                        : std::string())
              << " | " << fmt("%.3f", r["accuracy"].value) << " | "
              << (r["accuracy"].paper ? fmt("%.3f", *r["accuracy"].paper) : std::string("—"))
              << " | "
              << (r.count("accuracy_1n") ? fmt("%.3f", r["accuracy_1n"].value) : std::string("—"))
              << " | " << fmt("%.3f", r["event_recall"].value) << " | "
              << fmt("%.1f", r["false_alarms_per_hour"].value) << " | "
              << fmt("%.0f", r["delay_ms_median"].value) << " / "
              << fmt("%.0f", r["delay_ms_p95"].value) << " | "
              << fmt("%.2f", by["timing/" + methodOf(key)]["us_per_sample"].value) << " |\n";
  }
  std::cout << "\nHow early: share of the test split's true events detected within T of onset\n"
               "| method | 20 ms | 50 ms | 100 ms | 200 ms | 1 s |\n|---|---|---|---|---|---|\n";
  for (const auto& key : order) {
    auto& r = by[key];
    if (!r.count("recall_within_20ms")) continue;
    std::cout << "| " << methodOf(key);
    for (const char* h : {"20ms", "50ms", "100ms", "200ms", "1000ms"})
      std::cout << " | " << fmt("%.3f", r[std::string("recall_within_") + h].value);
    std::cout << " |\n";
  }
}

// Table 2 and Fig. 8.
void printIsolationAndHardness(EvaluationTable& t) {
  auto& by = t.by;
  const auto& order = t.order;
  std::cout << "\nTable 2, link isolation on the test samples in contact\n"
               "| method | link accuracy | paper | samples with force >= 10 N |\n"
               "|---|---|---|---|\n";
  for (const auto& key : order) {
    if (taskOf(key) != "isolation" || !by[key].count("link_accuracy")) continue;
    auto& r = by[key];
    const ResultRow& row = r["link_accuracy"];
    std::cout << "| " << methodOf(key) << " | " << fmt("%.3f", row.value) << " | "
              << (row.paper ? fmt("%.3f", *row.paper) : std::string("—")) << " | "
              << (r.count("link_accuracy_10n") && std::isfinite(r["link_accuracy_10n"].value)
                      ? fmt("%.3f", r["link_accuracy_10n"].value)
                      : std::string("—"))
              << " |\n";
  }
  std::cout << "(event_rf@T: per detected event, from its first T; the others per sample)\n";
  std::cout << "\nFig. 8, hard vs soft on the test split's detected events (1 s of tau_ext, "
               "256-point FFT, MLP 896-100-2; * = the window chosen on validation; accuracy "
               "(balanced accuracy))\n"
               "| window | accuracy | paper | hard as hard | hard as soft | soft as soft | soft "
               "as hard |\n|---|---|---|---|---|---|---|\n";
  for (const auto& key : order) {
    auto& r = by[key];
    if (!r.count("hard_as_hard") || methodOf(key).rfind("fft_mlp", 0) != 0) continue;
    std::cout << "| " << methodOf(key) << " | " << fmt("%.3f", r["accuracy"].value) << " ("
              << fmt("%.3f", r["balanced_accuracy"].value) << ") | "
              << fmt("%.3f", *r["accuracy"].paper) << " | " << fmt("%.0f", r["hard_as_hard"].value)
              << " | " << fmt("%.0f", r["hard_as_soft"].value) << " | "
              << fmt("%.0f", r["soft_as_soft"].value) << " | "
              << fmt("%.0f", r["soft_as_hard"].value) << " |\n";
  }
}

// Fig. 7's classes and the duration class.
void printClassTables(EvaluationTable& t) {
  auto& by = t.by;
  const auto& order = t.order;
  std::cout << "\nFig. 7's classes against the time T since the event's start (random forests "
               "on tau_ext and dq over [t_start, t_start + T]; test split's detected events; "
               "accuracy (balanced accuracy: the mean of the two classes' recalls))\n"
               "| class | 20 ms | 50 ms | 100 ms | 200 ms | 1 s | events | paper |\n"
               "|---|---|---|---|---|---|---|---|\n";
  for (const char* cls : {"hardness", "motion", "intent"}) {
    std::string line = std::string("| ") + cls;
    long n = 0;
    bool any = false;
    for (const char* h : {"20ms", "50ms", "100ms", "200ms", "1000ms"}) {
      const std::string key = std::string(cls) + "/event_rf@" + h;
      if (by.count(key) && by[key].count("accuracy")) {
        line += " | " + fmt("%.3f", by[key]["accuracy"].value) + " (" +
                fmt("%.3f", by[key]["balanced_accuracy"].value) + ")";
        n = *by[key]["accuracy"].n;
        any = true;
      } else {
        line += " | -";
      }
    }
    if (!any) {
      std::cout << "| " << cls << " | not trained (one class only in the training data) |||||||\n";
      continue;
    }
    std::cout << line << " | " << n << " | "
              << (std::string(cls) == "hardness" ? "0.895 (FFT, 1 s)" : "not evaluated") << " |\n";
  }
  const std::string rise = "hardness/rise@200ms";
  if (by.count(rise) && by[rise].count("accuracy"))
    std::cout << "\nHard/soft by the rise, no learning (hard when the event's torque rises 10-90 % "
                 "in under 40 ms, measured in its first 200 ms; the events of the hardness row): "
              << fmt("%.3f", by[rise]["accuracy"].value) << " ("
              << fmt("%.3f", by[rise]["balanced_accuracy"].value) << ") over "
              << *by[rise]["accuracy"].n << " events; hard as hard "
              << fmt("%.0f", by[rise]["hard_as_hard"].value) << ", soft as soft "
              << fmt("%.0f", by[rise]["soft_as_soft"].value) << "\n";
  for (const auto& key : order)
    if (taskOf(key) == "duration")
      std::cout << "\nDuration class (single / continuous, 1 s) of the threshold detector's events "
                   "against the truth: "
                << fmt("%.3f", by[key]["accuracy"].value) << " over " << *by[key]["accuracy"].n
                << " test events\n";
}

// Table 3.
void printLocalizationTable(const std::vector<ResultRow>& rows) {
  std::cout << "\nTable 3, contact point along the robot, RMSE of l = s*L, test samples in "
               "contact\n| method | RMSE (cm) | paper (cm) |\n|---|---|---|\n";
  for (const auto& row : rows)
    if (row.task == "localization" && row.metric == "rmse_l_cm")
      std::cout << "| " << row.method << (row.method == "surface" ? " (where it estimates)" : "")
                << " | " << fmt("%.2f", row.value) << " | "
                << (row.paper ? fmt("%.2f", *row.paper) : std::string("—")) << " |\n";
  for (const auto& row : rows)
    if (row.task == "localization" && row.metric == "rmse_l_cm_surface_samples")
      std::cout << "| " << row.method << ", on the surface method's samples | "
                << fmt("%.2f", row.value) << " | |\n";
}

int runEvaluate(const LearnArgs& a) {
  const RobotModel model = learnRobot(a);
  noteAbsentModels(a.models);
  Calibration calibration;
  if (!a.calibration.empty()) calibration = Calibration::load(a.calibration, model);
  const std::vector<ResultRow> rows = evaluateDetectors(
      model, a.data, a.models, a.json ? std::function<void(const std::string&)>{} : say, a.all_test,
      a.calibration.empty() ? nullptr : &calibration, a.validation);
  if (a.json) {
    writeResults(std::cout, rows);
    return 0;
  }
  if (a.validation && !a.all_test)
    std::cout << "(--validation: every \"test\" below is the validation split)\n\n";
  EvaluationTable table(rows);
  printDetectionTables(table, a.all_test);
  printIsolationAndHardness(table);
  printClassTables(table);
  printLocalizationTable(rows);
  return 0;
}

}  // namespace

void addEvaluate(CLI::App& app, Commands& commands) {
  auto eval = std::make_shared<LearnArgs>();
  auto* c_eval = app.add_subcommand(
      "evaluate",
      "Evaluate the learned detectors and the threshold method on the test split (by "
      "trajectory): the paper's Table 1 with its numbers beside ours, and event figures.");
  c_eval->add_option("--data", eval->data, "Labelled recording directories")->required();
  c_eval->add_option("--models", eval->models, "Model directory from proprio train")->required();
  c_eval->add_option("--robot", eval->robot, "Robot model (default: the first recording's)");
  c_eval->add_flag("--json", eval->json, "stdout carries only the results object");
  c_eval->add_option("--calibration", eval->calibration,
                     "Model-error calibration for these recordings (default: the one the set was "
                     "trained with, if any)");
  c_eval->add_flag("--all-test", eval->all_test,
                   "Every sample is test data: for recordings the models never saw (real ones)");
  c_eval->add_flag("--validation", eval->validation,
                   "The validation split instead of the test split: to choose between variants "
                   "of the models without looking at the test split");
  commands.push_back({c_eval, [eval] { return runEvaluate(*eval); }});
}

}  // namespace proprio::cli
