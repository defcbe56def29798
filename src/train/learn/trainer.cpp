// proprio train: a model set from labelled recordings, written beside its place and moved in
// once complete (trainDetectors, proprio/train/learning.h).
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>

#include "learned/features.h"
#include "learned/model_set.h"
#include "proprio/core/atomic_file.h"
#include "proprio/core/error.h"
#include "proprio/core/parallel.h"
#include "proprio/train/evaluation.h"
#include "proprio/train/learning.h"
#include "train/learn/learners.h"
#include "train/learn/training_data.h"

namespace proprio {
namespace fs = std::filesystem;
using nlohmann::json;

namespace learn {

namespace {

// The SVM's C and γ are chosen among those with no more false alarms per hour on the validation
// split than the default's, or this many if that is more.
constexpr double kMaxValidationFalseAlarms = 1.0;

// `proprio train` in its stages: the training split's features (and their scalers), every
// per-sample model a job trained on both cores (detectors, isolation, point, the SVM grid), the
// SVM chosen on validation, the hard/soft networks, the event-class forests, and model.json.
class Trainer {
 public:
  Trainer(const RobotModel& model, const std::vector<std::string>& dirs, const std::string& out_dir,
          const LearningOptions& o, const std::function<void(const std::string&)>& progress)
      : model_(model),
        dirs_(dirs),
        out_dir_(out_dir),
        o_(o),
        progress_(progress),
        ext_(o.compress ? ".yml.gz" : ".yml") {}

  void run() {
    data_ = prepareAll(model_, dirs_, o_, progress_);
    detectionSet();
    fs::create_directories(out_dir_);
    addDetectionJobs();
    addIsolationJobs();
    addPointJobs();
    addSvmGrid();
    runJobs();
    ModelSetMeta meta;
    meta.svm_selection = selectSvm();
    selectForestShare(meta);
    meta.hardness = trainHardness();
    meta.hardness_default = best_placement_;
    meta.event_classes = trainEventClasses();
    writeMeta(meta);
  }

 private:
  // Every model a job: its learner, features and responses, trained in parallel (both cores).
  struct Job {
    std::string name;
    cv::Ptr<cv::ml::StatModel> model;
    cv::Mat X, responses;
    bool save = true;  // false: an SVM candidate, saved only if validation chooses it
  };
  // The SVM's C and γ, chosen on the validation split by event figures.
  struct SvmCandidate {
    double C, gamma;
    size_t job;
  };

  void detectionSet() {
    cv::Mat yf, ysf;
    gather(data_, 0, o_.max_train_samples, kAll, kContact, X_, yf);
    gather(data_, 0, o_.max_train_samples_knn_svm, kAll, kContact, Xs_, ysf);
    yf.convertTo(y_, CV_32S);
    ysf.convertTo(ys_, CV_32S);
    if (X_.rows < 100)
      throw Error("train: the training split has only " + std::to_string(X_.rows) + " samples");
    scaler_.fit(X_);
    Xn_ = scaler_.apply(X_);
    Xsn_ = scaler_.apply(Xs_);
  }

  void addDetectionJobs() {
    for (const std::string& name : detectionLearners()) {
      const bool small = name == "knn" || name == "svm";
      const cv::Mat& labels = small ? ys_ : y_;
      cv::Mat responses;
      if (name == "lr")
        labels.convertTo(responses, CV_32F);
      else if (name == "mlp")
        responses = oneHot(labels, 2, 0);
      else
        responses = labels;
      todo_.push_back({name, makeLearner(name), small ? Xsn_ : Xn_, responses});
    }
  }

  // Link isolation (Table 2) on samples in contact, on the isolation features (their own
  // scaler).
  void addIsolationJobs() {
    iso_features_ = learn::IsolationFeatures::featureCount(model_.dof());
    cv::Mat Xi, yi, Xk, yk, tmp;
    gather(data_, 0, o_.max_train_samples, kInContact, kLink, Xi, tmp, &Prepared::Xi);
    tmp.convertTo(yi, CV_32S);
    gather(data_, 0, o_.max_train_samples_knn_svm, kInContact, kLink, Xk, tmp, &Prepared::Xi);
    tmp.convertTo(yk, CV_32S);
    if (Xi.rows < 50) return;
    const int n = model_.dof();
    iso_scaler_.fit(Xi);
    todo_.push_back({"iso_dtree", makeLearner("dtree"), iso_scaler_.apply(Xi), yi});
    todo_.push_back({"iso_knn", makeLearner("knn"), iso_scaler_.apply(Xk), yk});
    todo_.push_back({"iso_rf", makeLearner("rf"), iso_scaler_.apply(Xi), yi});
    auto mlp = makeLearner("mlp").dynamicCast<cv::ml::ANN_MLP>();
    cv::Mat layers = (cv::Mat_<int>(1, 4) << iso_features_, 64, 32, n);
    mlp->setLayerSizes(layers);
    mlp->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 1.0, 1.0);  // after the layers
    // Back-propagation with a small rate and momentum: RPROP on seven outputs stalls at one
    // class (measured: below chance).
    mlp->setTrainMethod(cv::ml::ANN_MLP::BACKPROP, 0.01, 0.1);
    mlp->setTermCriteria(
        cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 500, 1e-6));
    todo_.push_back({"iso_mlp", mlp, iso_scaler_.apply(Xk), oneHot(yk, n, 1)});
  }

  // Point regression (Table 3): s on samples in contact, NN 1 (28, 14) and NN 2 (56, 28, 14).
  void addPointJobs() {
    cv::Mat Xp, sp;
    // On the detection features: the per-link fits made the point worse (20.7 against 19.8 cm).
    gather(data_, 0, o_.max_train_samples, kWithS, kS, Xp, sp);
    if (Xp.rows >= 50) {
      const int f = 2 * model_.dof() + 1;
      auto nn1 = makeLearner("mlp").dynamicCast<cv::ml::ANN_MLP>();
      cv::Mat l1 = (cv::Mat_<int>(1, 4) << f, 28, 14, 1);
      nn1->setLayerSizes(l1);
      nn1->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 1.0, 1.0);
      auto nn2 = makeLearner("mlp").dynamicCast<cv::ml::ANN_MLP>();
      cv::Mat l2 = (cv::Mat_<int>(1, 5) << f, 56, 28, 14, 1);
      nn2->setLayerSizes(l2);
      nn2->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 1.0, 1.0);
      const cv::Mat Xpn = scaler_.apply(Xp);
      todo_.push_back({"point_nn1", nn1, Xpn, sp});
      todo_.push_back({"point_nn2", nn2, Xpn, sp});
    }
    // Beyond the paper: a regression forest on the isolation features (the per-link fits).
    cv::Mat Xq, sq;
    gather(data_, 0, o_.max_train_samples, kWithS, kS, Xq, sq, &Prepared::Xi);
    if (Xq.rows >= 50 && !iso_scaler_.mean.empty())
      todo_.push_back({"point_rf", makeLearner("rf"), iso_scaler_.apply(Xq), sq});
  }

  // The default (C = 10, γ = 1/15) is the "svm" job, the other candidates train beside it.
  void addSvmGrid() {
    for (size_t k = 0; k < todo_.size(); ++k)
      if (todo_[k].name == "svm") svm_grid_.push_back({10.0, 1.0 / 15.0, k});
    if (svm_grid_.empty() || !o_.select_svm) return;
    const cv::Mat X_svm = todo_[svm_grid_.front().job].X,
                  y_svm = todo_[svm_grid_.front().job].responses;
    for (const auto& [C, gamma] : std::vector<std::pair<double, double>>{{10.0, 1.0 / 30.0},
                                                                         {30.0, 1.0 / 15.0},
                                                                         {30.0, 1.0 / 30.0},
                                                                         {100.0, 1.0 / 15.0},
                                                                         {100.0, 1.0 / 30.0}}) {
      auto m = makeLearner("svm").dynamicCast<cv::ml::SVM>();
      m->setC(C);
      m->setGamma(gamma);
      todo_.push_back({"svm (C " + std::to_string(C) + ", gamma " + std::to_string(gamma) + ")", m,
                       X_svm, y_svm, false});
      svm_grid_.push_back({C, gamma, todo_.size() - 1});
    }
  }

  void runJobs() {
    std::mutex log;
    parallelFor(todo_.size(), [&](size_t k) {
      Job& job = todo_[k];
      const auto t0 = std::chrono::steady_clock::now();
      // Each job seeds OpenCV's (per-thread) generator itself: the same models whichever
      // worker trains them, in whatever order.
      cv::setRNGSeed(static_cast<int>(o_.seed * 1000 + k));
      job.model->train(cv::ml::TrainData::create(job.X, cv::ml::ROW_SAMPLE, job.responses));
      if (job.save) job.model->save((fs::path(out_dir_) / (job.name + ext_)).string());
      std::lock_guard<std::mutex> lock(log);
      if (progress_)
        progress_("trained " + job.name + " on " + std::to_string(job.X.rows) + " samples in " +
                  std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                                     std::chrono::steady_clock::now() - t0)
                                     .count()) +
                  " ms");
    });
  }

  // The validation split and its scaled features, made on first use.
  const SplitView& validation() {
    if (!val_) {
      val_ = std::make_unique<SplitView>(splitView(data_, 1));
      if (!val_->rec.samples.empty()) Xv_ = scaler_.apply(val_->X);
    }
    return *val_;
  }
  // A detector's per-sample decisions on the validation split, through the event logic: event
  // recall, false alarms per hour, frame accuracy.
  std::array<double, 3> validationFigures(const std::vector<char>& frame) {
    const SplitView& val = validation();
    std::vector<char> state;
    const std::vector<Event> ev = frameEvents(val.rec, frame, state);
    const DetectionMetrics m = evaluateDetection(val.rec, ev, state);
    return {m.event_recall, val.hours > 0.0 ? m.false_alarms / val.hours : 0.0,
            frameAccuracy(val.rec, frame)};
  }

  // The SVM of the grid with the most validation events found among those with no more
  // validation false alarms than the default (or kMaxValidationFalseAlarms per hour, if more);
  // ties: frame accuracy.
  json selectSvm() {
    json svm_selection = json::array();
    if (svm_grid_.size() < 2 || validation().rec.samples.empty()) return svm_selection;
    size_t chosen = 0;
    double best_recall = -1.0, best_accuracy = -1.0, cap = kMaxValidationFalseAlarms;
    std::vector<std::array<double, 3>> figures;
    for (size_t c = 0; c < svm_grid_.size(); ++c) {
      figures.push_back(validationFigures(predict("svm", todo_[svm_grid_[c].job].model, Xv_)));
      const auto [recall, fa, acc] = figures.back();
      if (c == 0) cap = std::max(cap, fa + 1e-9);  // the default comes first
      const bool better = recall > best_recall + 1e-12 ||
                          (std::abs(recall - best_recall) <= 1e-12 && acc > best_accuracy);
      if (fa <= cap && better) {
        chosen = c;
        best_recall = recall;
        best_accuracy = acc;
      }
    }
    for (size_t c = 0; c < svm_grid_.size(); ++c)
      svm_selection.push_back({{"C", svm_grid_[c].C},
                               {"gamma", svm_grid_[c].gamma},
                               {"validation_event_recall", figures[c][0]},
                               {"validation_false_alarms_per_hour", figures[c][1]},
                               {"validation_accuracy", figures[c][2]},
                               {"chosen", c == chosen}});
    if (chosen != 0)
      todo_[svm_grid_[chosen].job].model->save((fs::path(out_dir_) / ("svm" + ext_)).string());
    if (progress_)
      progress_("chose the SVM with C " + std::to_string(svm_grid_[chosen].C) + ", gamma " +
                std::to_string(svm_grid_[chosen].gamma) +
                " on the validation split (event recall " + std::to_string(figures[chosen][0]) +
                ", " + std::to_string(figures[chosen][1]) + " false alarms/h)");
    return svm_selection;
  }

  // Validation figures (event recall, false alarms per hour, accuracy) a better than b for the
  // forest's share: no false alarm first; then the fewest false alarms; then the most events
  // found; then accuracy.
  static bool forestBetter(const std::array<double, 3>& a, const std::array<double, 3>& b) {
    const bool a_none = a[1] <= 1e-12, b_none = b[1] <= 1e-12;
    if (a_none != b_none) return a_none;
    if (std::abs(a[1] - b[1]) > 1e-12) return a[1] < b[1];
    if (std::abs(a[0] - b[0]) > 1e-12) return a[0] > b[0];
    return a[2] > b[2];
  }

  // The detection forest's vote share (kForestShares): the one that finds the most validation
  // events with no validation false alarm (ties: frame accuracy); if every share raises one,
  // the fewest false alarms (ties: events found). The majority vote without a validation split.
  void selectForestShare(ModelSetMeta& meta) {
    const auto job =
        std::find_if(todo_.begin(), todo_.end(), [](const Job& j) { return j.name == "rf"; });
    if (job == todo_.end() || validation().rec.samples.empty()) return;
    size_t chosen = 0;
    std::vector<std::array<double, 3>> figures;
    for (size_t c = 0; c < kForestShares.size(); ++c) {
      figures.push_back(validationFigures(predict("rf", job->model, Xv_, kForestShares[c])));
      if (forestBetter(figures.back(), figures[chosen])) chosen = c;
    }
    meta.forest_share = kForestShares[chosen];
    meta.forest_selection = json::array();
    for (size_t c = 0; c < kForestShares.size(); ++c)
      meta.forest_selection.push_back({{"share", kForestShares[c]},
                                       {"validation_event_recall", figures[c][0]},
                                       {"validation_false_alarms_per_hour", figures[c][1]},
                                       {"validation_accuracy", figures[c][2]},
                                       {"chosen", c == chosen}});
    if (progress_)
      progress_("chose the detection forest's vote share " + std::to_string(meta.forest_share) +
                " on the validation split (event recall " + std::to_string(figures[chosen][0]) +
                ", " + std::to_string(figures[chosen][1]) + " false alarms/h)");
  }

  // Hard vs soft, one network per window placement; the default is the best on validation.
  std::map<std::string, HardnessEntry> trainHardness() {
    std::map<std::string, HardnessEntry> hardness;
    std::string best_placement;
    double best_validation = -1.0;
    for (const std::string& placement : kPlacements) {
      const HardnessSet h = hardnessSet(data_, placement, model_.dof());
      std::vector<int> train_labels, val_labels;
      const cv::Mat Xtr = rowsOf(h, 0, &train_labels), Xval = rowsOf(h, 1, &val_labels);
      if (Xtr.rows < 20 || std::set<int>(train_labels.begin(), train_labels.end()).size() < 2)
        continue;
      Scaler hs;
      hs.fit(Xtr);
      cv::Mat responses = cv::Mat::zeros(Xtr.rows, 2, CV_32F);
      for (int r = 0; r < Xtr.rows; ++r)
        responses.at<float>(r, train_labels[static_cast<size_t>(r)]) = 1.f;
      auto net = hardnessNetwork(Xtr.cols);
      cv::setRNGSeed(static_cast<int>(o_.seed * 1000 + 500 + hardness.size()));
      net->train(cv::ml::TrainData::create(hs.apply(Xtr), cv::ml::ROW_SAMPLE, responses));
      net->save((fs::path(out_dir_) / ("hardness_" + placement + ext_)).string());
      const double val =
          Xval.rows ? agreement(hardnessPredict(net, hs.apply(Xval)), val_labels) : std::nan("");
      hardness[placement] = {
          hs.mean,
          hs.scale,
          {{"train_events", Xtr.rows},
           {"validation_events", Xval.rows},
           {"validation_accuracy", std::isfinite(val) ? json(val) : json(nullptr)}}};
      if (std::isfinite(val) && val > best_validation) {
        best_validation = val;
        best_placement = placement;
      }
      if (progress_)
        progress_("trained hardness (" + placement + ") on " + std::to_string(Xtr.rows) +
                  " events, validation accuracy " + std::to_string(val));
    }
    best_placement_ = best_placement;
    return hardness;
  }

  // Event classes at each horizon (random forests, small and fast; both cores).
  std::map<std::string, std::map<std::string, EventClassEntry>> trainEventClasses() {
    std::map<std::string, std::map<std::string, EventClassEntry>> event_classes;
    {
      struct EventJob {
        std::string cls, file;
        double horizon;
        cv::Mat X, y, Xval;
        std::vector<int> val;
        double val_accuracy = std::nan("");
        cv::Ptr<cv::ml::RTrees> forest;
      };
      std::vector<EventJob> ejobs;
      for (double h : kHorizons) {
        const EventSet es = eventSet(data_, h, model_);
        for (size_t c = 0; c < kEventClasses.size(); ++c) {
          std::vector<int> tr, val;
          const cv::Mat Xtr = eventRows(es, 0, static_cast<int>(c), &tr);
          const cv::Mat Xval = eventRows(es, 1, static_cast<int>(c), &val);
          if (Xtr.rows < 10 || std::set<int>(tr.begin(), tr.end()).size() < 2) {
            if (progress_ && h == kHorizons.front())
              progress_("event class " + kEventClasses[c] + ": the training split has " +
                        std::to_string(Xtr.rows) + " labelled events with " +
                        std::to_string(std::set<int>(tr.begin(), tr.end()).size()) +
                        " class(es); not trained (add recordings with both classes, e.g. "
                        "simulate --scenario guided for intent)");
            continue;
          }
          cv::Mat y(static_cast<int>(tr.size()), 1, CV_32S);
          for (size_t k = 0; k < tr.size(); ++k) y.at<int>(static_cast<int>(k), 0) = tr[k];
          // Binary classes weighted by their inverse frequency: intended contacts are rare.
          auto forest = eventForest();
          if (c != kLinkClass) {
            const double ones = static_cast<double>(std::count(tr.begin(), tr.end(), 1));
            forest->setPriors((cv::Mat_<float>(1, 2) << static_cast<float>(ones / tr.size()),
                               static_cast<float>(1.0 - ones / tr.size())));
          }
          ejobs.push_back({kEventClasses[c],
                           "event_" + kEventClasses[c] + "_" + horizonName(h) + ext_, h, Xtr, y,
                           Xval, val, std::nan(""), forest});
        }
      }
      parallelFor(ejobs.size(), [&](size_t k) {
        EventJob& j = ejobs[k];
        cv::setRNGSeed(static_cast<int>(o_.seed * 1000 + 600 + k));
        j.forest->train(cv::ml::TrainData::create(j.X, cv::ml::ROW_SAMPLE, j.y));
        j.forest->save((fs::path(out_dir_) / j.file).string());
        if (j.Xval.rows) j.val_accuracy = agreement(forestPredict(j.forest, j.Xval), j.val);
      });
      for (const EventJob& j : ejobs) {
        event_classes[j.cls][horizonName(j.horizon)] = {
            j.file,
            j.horizon,
            {{"train_events", j.X.rows},
             {"validation_events", j.Xval.rows},
             {"validation_accuracy",
              std::isfinite(j.val_accuracy) ? json(j.val_accuracy) : json(nullptr)}}};
      }
      if (progress_)
        progress_("trained " + std::to_string(ejobs.size()) +
                  " event-class forests (hardness, motion, intent at " +
                  std::to_string(kHorizons.size()) + " horizons)");
    }
    return event_classes;
  }

  // model.json: the set's metadata (learn::ModelSetMeta), the rest of `meta` filled here.
  void writeMeta(ModelSetMeta& meta) {
    meta.robot = model_.name();
    meta.joints = model_.dof();
    meta.feature_count = 2 * model_.dof() + 1;
    meta.mean = scaler_.mean;
    meta.scale = scaler_.scale;
    meta.window_s = o_.window_s;
    meta.estimator = toString(o_.estimator);
    meta.calibration =
        o_.calibration.empty() ? json(nullptr) : json::parse(o_.calibration.toJson());
    meta.seed = o_.seed;
    meta.train_share = o_.train_share;
    meta.validation_share = o_.validation_share;
    meta.train_samples = X_.rows;
    meta.train_samples_knn_svm = Xs_.rows;
    meta.learners = detectionLearners();
    meta.data = dirs_;
    meta.isolation_feature_count = iso_features_;
    meta.isolation_mean = iso_scaler_.mean;
    meta.isolation_scale = iso_scaler_.scale;
    writeFileAtomically((fs::path(out_dir_) / "model.json").string(), meta.toJson().dump(2) + "\n");
  }

  const RobotModel& model_;
  const std::vector<std::string>& dirs_;
  const std::string& out_dir_;
  const LearningOptions& o_;
  const std::function<void(const std::string&)>& progress_;
  const std::string ext_;
  std::vector<Prepared> data_;
  cv::Mat X_, y_, Xs_, ys_, Xn_, Xsn_;
  Scaler scaler_, iso_scaler_;
  int iso_features_ = 0;
  std::vector<Job> todo_;
  std::vector<SvmCandidate> svm_grid_;
  std::unique_ptr<SplitView> val_;  // validation(): the validation split
  cv::Mat Xv_;                      // its scaled per-sample features
  std::string best_placement_;
};

void trainInto(const RobotModel& model, const std::vector<std::string>& dirs,
               const std::string& out_dir, const LearningOptions& o,
               const std::function<void(const std::string&)>& progress) {
  Trainer(model, dirs, out_dir, o, progress).run();
}

// A directory beside `out` to train into: `out` changes only once the whole set is written.
fs::path stagingDirectory(const fs::path& out) {
  const fs::path parent = out.has_parent_path() ? out.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  std::string tmpl = (parent / ("." + out.filename().string() + ".train.XXXXXX")).string();
  if (!::mkdtemp(tmpl.data()))
    throw Error(out.string() + ": cannot create a directory beside it: " + std::strerror(errno));
  return tmpl;
}

// What train wrote must load: model.json as evaluate reads it, each per-sample detector with the
// set's feature count.
void checkWrittenSet(const RobotModel& model, const std::string& dir) {
  ModelSetMeta::read(dir, model);
  for (const std::string& name : detectionLearners()) {
    const std::string file = modelFile(dir, name);
    if (!file.empty()) learn::loadDetector(name, file, 2 * model.dof() + 1);
  }
}

// Puts the finished set `staged` in the place of `out` (a former set is removed only after).
void replaceDirectory(const fs::path& staged, const fs::path& out) {
  std::error_code ec;
  fs::path old;
  if (fs::exists(out, ec)) {
    old = staged.string() + ".old";
    fs::rename(out, old, ec);
    if (ec) throw Error(out.string() + ": cannot move the former set aside: " + ec.message());
  }
  fs::rename(staged, out, ec);
  if (ec) {
    if (!old.empty()) fs::rename(old, out);
    throw Error(out.string() + ": cannot put the new set in place: " + ec.message());
  }
  if (!old.empty()) fs::remove_all(old, ec);
}

}  // namespace
}  // namespace learn

void trainDetectors(const RobotModel& model, const std::vector<std::string>& dirs,
                    const std::string& out_dir, const LearningOptions& o,
                    const std::function<void(const std::string&)>& progress) {
  if (dirs.empty()) throw Error("train: no recordings given");
  const fs::path out(out_dir);
  std::error_code ec;
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec))
      throw Error(out_dir + ": exists and is not a directory (a model set is a directory)");
    if (!fs::is_empty(out, ec) && !fs::exists(out / "model.json", ec))
      throw Error(out_dir +
                  ": a non-empty directory that is not a model set (no model.json); "
                  "train into a new or empty directory");
  }
  const fs::path staged = learn::stagingDirectory(out);
  try {
    learn::trainInto(model, dirs, staged.string(), o, progress);
    learn::checkWrittenSet(model, staged.string());
    learn::replaceDirectory(staged, out);
  } catch (...) {
    fs::remove_all(staged, ec);
    throw;
  }
}

}  // namespace proprio
