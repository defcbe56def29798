// proprio evaluate: a model set and the threshold method scored on a split of labelled
// recordings (evaluateDetectors, proprio/train/learning.h).
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "learned/features.h"
#include "learned/model_set.h"
#include "proprio/core/error.h"
#include "proprio/core/parallel.h"
#include "proprio/core/results.h"
#include "proprio/train/evaluation.h"
#include "proprio/train/learning.h"
#include "proprio/train/paper.h"
#include "train/learn/learners.h"
#include "train/learn/training_data.h"

namespace proprio {
namespace fs = std::filesystem;
using nlohmann::json;

namespace learn {

namespace {

// `proprio evaluate` over one model set in its stages: the options the set was trained with,
// the split's samples, then each table's rows (detection, isolation, hard/soft, event classes,
// point).
class SetEvaluation {
 public:
  SetEvaluation(const RobotModel& model, const std::vector<std::string>& dirs,
                const std::string& models_dir,
                const std::function<void(const std::string&)>& progress, bool all_test,
                const Calibration* calibration, bool validation)
      : model_(model), models_dir_(models_dir), progress_(progress) {
    configure(dirs, all_test, calibration, validation);
  }

  std::vector<ResultRow> run() {
    detection();
    isolation();
    hardness();
    eventClasses();
    points();
    return std::move(rows_);
  }

 private:
  void configure(const std::vector<std::string>& dirs, bool all_test,
                 const Calibration* calibration, bool validation) {
    const auto& model = model_;
    const auto& models_dir = models_dir_;
    const auto& progress = progress_;
    meta_ = learn::ModelSetMeta::read(models_dir, model);
    const learn::ModelSetMeta& meta = meta_;
    LearningOptions o;
    o.seed = meta.seed;
    o.train_share = meta.train_share;
    o.validation_share = meta.validation_share;
    o.window_s = meta.window_s;
    if (all_test) o.train_share = o.validation_share = 0.0;
    o.estimator = parseEstimatorKind(meta.estimator);
    if (calibration)
      o.calibration = *calibration;
    else if (meta.calibration.is_object())
      o.calibration = Calibration::fromJson(meta.calibration.dump(),
                                            (fs::path(models_dir) / "model.json").string(), model);
    split_ = validation && !all_test ? 1 : 2;
    split_name_ = all_test ? "all" : split_ == 1 ? "validation" : "test";
    scaler_.mean = meta.mean;
    scaler_.scale = meta.scale;
    data_ = prepareAll(model, dirs, o, progress);

    view_ = splitView(data_, split_, &model);
    if (view_.rec.samples.empty()) throw Error("evaluate: the test split is empty");
    Xn_ = scaler_.apply(view_.X);
  }

  // The detection rows of one method's per-sample decisions (Table 1 and the event figures).
  void report(const std::string& method, const std::vector<char>& frame, double us) {
    const Recording& test = view_.rec;
    const double hours = view_.hours;
    auto events = [&](const std::vector<char>& f, std::vector<char>& state) {
      return frameEvents(test, f, state);
    };
    std::vector<char> state;
    const std::vector<Event> ev = events(frame, state);
    DetectionMetrics m = evaluateDetection(test, ev, state);
    const long n = static_cast<long>(frame.size());
    auto add = [&](const char* metric, double v, std::optional<double> p, long count) {
      rows_.push_back({"detection", method, metric, v, p, "", count, split_name_});
    };
    add("accuracy", frameAccuracy(test, frame), paper::figure("detection", method), n);
    // Without the samples "in contact" whose force is below 1 N (the obstacle within a
    // millimetre of the surface, or a sliding touch that does not press): no torque to see.
    long bearing = 0, bearing_ok = 0;
    const bool forces = std::any_of(test.truth.begin(), test.truth.end(),
                                    [](const TruthSample& t) { return t.contact && t.has_force; });
    for (size_t i = 0; i < frame.size() && forces; ++i) {
      const TruthSample& t = test.truth[i];
      if (t.contact && (!t.has_force || t.force.norm() < 1.0)) continue;
      ++bearing;
      bearing_ok += (frame[i] != 0) == t.contact;
    }
    if (forces)  // recordings without force labels (the real ones) have no such figure
      add("accuracy_1n", static_cast<double>(bearing_ok) / std::max(1L, bearing), std::nullopt,
          bearing);
    add("event_recall", m.event_recall, std::nullopt, m.truth_events);
    add("missed_events", m.missed_events, std::nullopt, m.truth_events);
    add("false_alarms_per_hour", m.false_alarms / hours, std::nullopt, m.detected_events);
    add("delay_ms_median", m.delay_ms_median, std::nullopt, m.detected_truth_events);
    add("delay_ms_p95", m.delay_ms_p95, std::nullopt, m.detected_truth_events);
    // How early: the share of true events detected within T of their onset.
    for (double T : kHorizons) {
      const long within = std::count_if(m.delays_ms.begin(), m.delays_ms.end(),
                                        [&](double d) { return d <= 1000.0 * T + 1e-9; });
      add(("recall_within_" + horizonName(T)).c_str(),
          m.truth_events ? static_cast<double>(within) / m.truth_events : std::nan(""),
          std::nullopt, m.truth_events);
    }
    rows_.push_back({"timing", method, "us_per_sample", us, std::nullopt, "", n, split_name_});
  }

  void detection() {
    const std::vector<char>& threshold_frame = view_.threshold_frame;
    double threshold_us = 0.0;
    for (const auto& p : data_)
      threshold_us += p.det.us_per_sample / static_cast<double>(data_.size());
    report("threshold", threshold_frame, threshold_us);
    for (const std::string& name : detectionLearners()) {
      const std::string file = modelFile(models_dir_, name);
      if (file.empty()) continue;  // a partial set (the shipped defaults hold the best only)
      const auto m = loadLearner(name, file, Xn_.cols);
      const auto t0 = std::chrono::steady_clock::now();
      const std::vector<char> frame = predict(name, m, Xn_, meta_.forest_share);
      const double us = static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::steady_clock::now() - t0)
                                                .count()) /
                        1000.0 / static_cast<double>(Xn_.rows);
      report(name, frame, us);
      if (name == "rf")  // the vote share the set's forest calls contact above
        rows_.push_back({"detection", name, "vote_share", meta_.forest_share, std::nullopt, "",
                         std::nullopt, split_name_});
      if (progress_) progress_("evaluated " + name);
    }
  }

  void isolation() {
    const Recording& test = view_.rec;
    const cv::Mat& Xi_test = view_.Xi;
    const std::vector<int>& threshold_link = view_.threshold_link;
    // Link isolation (Table 2) and point regression (Table 3) on the test samples in contact.
    std::vector<int> contact_rows, s_rows;
    for (size_t i = 0; i < test.truth.size(); ++i) {
      if (test.truth[i].contact && test.truth[i].link > 0)
        contact_rows.push_back(static_cast<int>(i));
      if (test.truth[i].contact && test.truth[i].has_s) s_rows.push_back(static_cast<int>(i));
    }
    // The isolation and point models' own features and scaler (sets from before them refused).
    Scaler iso_scaler;
    if (meta_.isolation_feature_count > 0) {  // their features checked on load
      iso_scaler.mean = meta_.isolation_mean;
      iso_scaler.scale = meta_.isolation_scale;
    }
    Xin_ = iso_scaler.mean.empty() ? cv::Mat() : iso_scaler.apply(Xi_test);
    auto subset = [&](const std::vector<int>& idx) {
      for (const char* name : kIsolationModels)
        if (Xin_.empty() && !modelFile(models_dir_, name).empty())
          throw Error(
              (fs::path(models_dir_) / "model.json").string() + ": " + name +
              " has no isolation feature scaler (a set from an older proprio: train again)");
      cv::Mat out;
      for (int i : idx) out.push_back(Xin_.row(i));
      return out;
    };
    if (!contact_rows.empty()) {
      long right = 0;
      for (int i : contact_rows)
        right += threshold_link[static_cast<size_t>(i)] == test.truth[static_cast<size_t>(i)].link;
      rows_.push_back({"isolation", "threshold", "link_accuracy",
                       static_cast<double>(right) / contact_rows.size(),
                       paper::figure("isolation", "threshold"), "",
                       static_cast<long>(contact_rows.size()), split_name_});
      long strong = 0, strong_ok = 0;
      for (int i : contact_rows) {
        const TruthSample& t = test.truth[static_cast<size_t>(i)];
        if (!t.has_force || t.force.norm() < kStrongForceN) continue;
        ++strong;
        strong_ok += threshold_link[static_cast<size_t>(i)] == t.link;
      }
      rows_.push_back({"isolation", "threshold", "link_accuracy_10n",
                       strong ? static_cast<double>(strong_ok) / strong : std::nan(""),
                       std::nullopt, "", strong, split_name_});
      // The surface localizer on the same samples (beyond the paper's table: the analytical
      // method of the localization issue, per sample, warm-started).
      long surf_ok = 0, surf_strong = 0, surf_strong_ok = 0;
      for (int i : contact_rows) {
        const TruthSample& t = test.truth[static_cast<size_t>(i)];
        const bool ok = view_.surface_link[static_cast<size_t>(i)] == t.link;
        surf_ok += ok;
        if (!t.has_force || t.force.norm() < kStrongForceN) continue;
        ++surf_strong;
        surf_strong_ok += ok;
      }
      rows_.push_back({"isolation", "surface", "link_accuracy",
                       static_cast<double>(surf_ok) / contact_rows.size(), std::nullopt, "",
                       static_cast<long>(contact_rows.size()), split_name_});
      rows_.push_back(
          {"isolation", "surface", "link_accuracy_10n",
           surf_strong ? static_cast<double>(surf_strong_ok) / surf_strong : std::nan(""),
           std::nullopt, "", surf_strong, split_name_});
      const cv::Mat Xc = subset(contact_rows);
      for (const std::string name : kIsolationModels) {
        const std::string file = modelFile(models_dir_, name);
        if (file.empty()) continue;
        const std::string kind = name.substr(4);
        const auto m = loadLearner(kind, file, Xc.cols);
        cv::Mat out;
        if (kind == "knn")
          m.dynamicCast<cv::ml::KNearest>()->findNearest(Xc, 7, out);
        else
          m->predict(Xc, out);
        long ok = 0, strong = 0, strong_ok = 0;
        for (int r = 0; r < Xc.rows; ++r) {
          const TruthSample& t =
              test.truth[static_cast<size_t>(contact_rows[static_cast<size_t>(r)])];
          int link;
          if (kind == "mlp") {
            cv::Point maxp;
            cv::minMaxLoc(out.row(r), nullptr, nullptr, nullptr, &maxp);
            link = maxp.x + 1;
          } else {
            link = static_cast<int>(std::lround(out.at<float>(r, 0)));
          }
          ok += link == t.link;
          if (t.has_force && t.force.norm() >= kStrongForceN) {
            ++strong;
            strong_ok += link == t.link;
          }
        }
        rows_.push_back({"isolation", name, "link_accuracy", static_cast<double>(ok) / Xc.rows,
                         paper::figure("isolation", name), "", Xc.rows, split_name_});
        rows_.push_back({"isolation", name, "link_accuracy_10n",
                         strong ? static_cast<double>(strong_ok) / strong : std::nan(""),
                         std::nullopt, "", strong, split_name_});
      }
    }
  }

  // Hard vs soft on the test split's detected events (Fig. 8: 89.5 %, over windows there).
  void hardness() {
    for (const std::string& placement : kPlacements) {
      const auto entry = meta_.hardness.find(placement);
      if (entry == meta_.hardness.end()) continue;
      const std::string file = modelFile(models_dir_, "hardness_" + placement);
      if (file.empty()) continue;
      const auto net = learn::loadModel<cv::ml::ANN_MLP>(file);
      Scaler hs;
      hs.mean = entry->second.mean;
      hs.scale = entry->second.scale;
      const HardnessSet h = hardnessSet(data_, placement, model_.dof());
      std::vector<int> labels;
      const cv::Mat X = rowsOf(h, split_, &labels);
      if (X.rows == 0) continue;
      const std::vector<int> pred = hardnessPredict(net, hs.apply(X));
      const bool chosen = meta_.hardness_default == placement;
      classRows("hardness", "fft_mlp_" + placement + (chosen ? "*" : ""), pred, labels,
                paper::figure("hardness", "fft_mlp"));
    }
  }

  void eventClasses() {
    const int split = split_;
    // Event classes against the time since the event's start; the duration class of the detector.
    if (meta_.event_classes_listed) {
      for (double h : kHorizons) {
        const EventSet es = eventSet(data_, h, model_);
        if (h == kHorizons.back()) {
          long ok = 0, n = 0;
          for (size_t k = 0; k < es.split.size(); ++k) {
            if (es.split[k] != split) continue;
            ++n;
            ok += es.truth_continuous[k] == es.detected_continuous[k];
          }
          if (n > 0)
            rows_.push_back({"duration", "threshold_events", "accuracy",
                             static_cast<double>(ok) / n, std::nullopt, "", n, split_name_});
        }
        for (size_t c = 0; c < kEventClasses.size(); ++c) {
          const std::string& cls = kEventClasses[c];
          const learn::EventClassEntry* entry = meta_.eventClass(cls, horizonName(h));
          if (!entry) continue;
          const fs::path file = fs::path(models_dir_) / entry->file;
          if (!fs::exists(file)) continue;
          std::vector<int> labels;
          const cv::Mat X = eventRows(es, split, static_cast<int>(c), &labels);
          if (X.rows == 0) continue;
          const auto forest = learn::loadModel<cv::ml::RTrees>(file.string(), X.cols);
          const std::vector<int> pred = forestPredict(forest, X);
          const std::string method = "event_rf@" + horizonName(h);
          if (c == kLinkClass) {  // event-level isolation: which link, from the event's start
            rows_.push_back({"isolation", method, "link_accuracy", agreement(pred, labels),
                             std::nullopt, "", X.rows, split_name_});
            // The surface localizer at the same window's peak, on the same events.
            long right = 0, n = 0;
            for (size_t k = 0; k < es.split.size(); ++k) {
              if (es.split[k] != split || es.label[k][kLinkClass] < 0) continue;
              ++n;
              right += es.surface_link[k] == es.label[k][kLinkClass] ? 1 : 0;
            }
            if (n > 0)
              rows_.push_back({"isolation", "surface@" + horizonName(h), "link_accuracy",
                               static_cast<double>(right) / n, std::nullopt, "", n, split_name_});
            continue;
          }
          const std::optional<double> paper =
              cls == "hardness" && h == 1.0 ? paper::figure("hardness", "fft_mlp") : std::nullopt;
          classRows(cls, method, pred, labels, paper);
        }
        if (h == RiseOptions{}.window_s) hardnessByRise(es, split);
      }
    }
  }

  // Hard/soft by the rise (no learning: hard when the event's torque rises 10-90 % in under
  // RiseOptions::hard_below_s, measured within its first RiseOptions::window_s), on the events
  // of the forests' hardness rows.
  void hardnessByRise(const EventSet& es, int split) {
    std::vector<int> pred, labels;
    for (size_t k = 0; k < es.split.size(); ++k) {
      const char* called = riseHardness(es.rise_s[k], RiseOptions{});
      if (es.split[k] != split || es.label[k][0] < 0 || called == nullptr) continue;
      labels.push_back(es.label[k][0]);
      pred.push_back(std::string(called) == "hard" ? 1 : 0);
    }
    if (!pred.empty())
      classRows("hardness", "rise@" + horizonName(RiseOptions{}.window_s), pred, labels,
                std::nullopt);
  }

  // A two-class decision's rows: accuracy, balanced accuracy and the confusion counts.
  void classRows(const std::string& cls, const std::string& method, const std::vector<int>& pred,
                 const std::vector<int>& labels, std::optional<double> paper) {
    const long n = static_cast<long>(pred.size());
    long cm[2][2] = {{0, 0}, {0, 0}};
    for (size_t i = 0; i < pred.size(); ++i) ++cm[labels[i]][pred[i]];
    rows_.push_back({cls, method, "accuracy", agreement(pred, labels), paper, "", n, split_name_});
    const auto recall_of = [&](int c) {
      const long total = cm[c][0] + cm[c][1];
      return total ? static_cast<double>(cm[c][c]) / total : std::nan("");
    };
    rows_.push_back({cls, method, "balanced_accuracy", 0.5 * (recall_of(0) + recall_of(1)),
                     std::nullopt, "", n, split_name_});
    const char* names[2] = {cls == "hardness" ? "soft"
                            : cls == "motion" ? "static"
                                              : "accidental",
                            cls == "hardness" ? "hard"
                            : cls == "motion" ? "dynamic"
                                              : "intended"};
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        rows_.push_back({cls, method, std::string(names[a]) + "_as_" + names[b],
                         static_cast<double>(cm[a][b]), std::nullopt, "", n, split_name_});
  }

  // Point regression (Table 3) on the test samples in contact with a labelled s.
  void points() {
    const Recording& test = view_.rec;
    std::vector<int> s_rows;
    for (size_t i = 0; i < test.truth.size(); ++i)
      if (test.truth[i].contact && test.truth[i].has_s) s_rows.push_back(static_cast<int>(i));
    if (!s_rows.empty()) {
      const double L = Skeleton(model_).length();
      cv::Mat Xs;
      for (int i : s_rows) Xs.push_back(Xn_.row(i));
      cv::Mat Xsi;  // the isolation features of the same samples (point_rf)
      if (!Xin_.empty())
        for (int i : s_rows) Xsi.push_back(Xin_.row(i));
      for (const std::string name : {"point_nn1", "point_nn2", "point_rf"}) {
        const std::string file = modelFile(models_dir_, name);
        if (file.empty()) continue;
        const bool forest = name == "point_rf";
        if (forest && Xsi.empty()) continue;
        const auto m = loadLearner(forest ? "rf" : "mlp", file, forest ? Xsi.cols : Xs.cols);
        cv::Mat out;
        m->predict(forest ? Xsi : Xs, out);
        double sum = 0.0, sum_where = 0.0;
        long where = 0;  // on the samples the surface localizer estimates too
        for (int r = 0; r < Xs.rows; ++r) {
          const size_t i = static_cast<size_t>(s_rows[static_cast<size_t>(r)]);
          const double e = (out.at<float>(r, 0) - test.truth[i].s) * L;
          sum += e * e;
          if (!std::isfinite(view_.surface_s[i])) continue;
          sum_where += e * e;
          ++where;
        }
        rows_.push_back({"localization", name, "rmse_l_cm", 100.0 * std::sqrt(sum / Xs.rows),
                         paper::figure("point_rmse_cm", name), "", Xs.rows, split_name_});
        if (where > 0)
          rows_.push_back({"localization", name, "rmse_l_cm_surface_samples",
                           100.0 * std::sqrt(sum_where / where), std::nullopt, "", where,
                           split_name_});
      }
      // The surface localizer on the same samples, where it makes an estimate (beside it the
      // paper's analytical 5.37 cm).
      double sum = 0.0;
      long count = 0;
      for (int i : s_rows) {
        const double s_est = view_.surface_s[static_cast<size_t>(i)];
        if (!std::isfinite(s_est)) continue;
        const double e = (s_est - test.truth[static_cast<size_t>(i)].s) * L;
        sum += e * e;
        ++count;
      }
      if (count > 0)
        rows_.push_back({"localization", "surface", "rmse_l_cm", 100.0 * std::sqrt(sum / count),
                         paper::figure("point_rmse_cm", "analytical"), "", count, split_name_});
    }
  }

  const RobotModel& model_;
  const std::string& models_dir_;
  const std::function<void(const std::string&)>& progress_;
  learn::ModelSetMeta meta_;
  int split_ = 2;
  std::string split_name_;
  Scaler scaler_;
  std::vector<Prepared> data_;
  SplitView view_;
  cv::Mat Xn_, Xin_;
  std::vector<ResultRow> rows_;
};

std::vector<ResultRow> evaluateSet(const RobotModel& model, const std::vector<std::string>& dirs,
                                   const std::string& models_dir,
                                   const std::function<void(const std::string&)>& progress,
                                   bool all_test, const Calibration* calibration, bool validation) {
  return SetEvaluation(model, dirs, models_dir, progress, all_test, calibration, validation).run();
}

}  // namespace
}  // namespace learn

std::vector<ResultRow> evaluateDetectors(const RobotModel& model,
                                         const std::vector<std::string>& dirs,
                                         const std::string& models_dir,
                                         const std::function<void(const std::string&)>& progress,
                                         bool all_test, const Calibration* calibration,
                                         bool validation) {
  try {
    return learn::evaluateSet(model, dirs, models_dir, progress, all_test, calibration, validation);
  } catch (const json::exception& e) {  // a key of the wrong type in model.json
    throw Error((fs::path(models_dir) / "model.json").string() + ": " + e.what());
  }
}

}  // namespace proprio
