#include "proprio/learned/learned.h"

#include <opencv2/ml.hpp>

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <vector>

#include "core/util/option_check.h"
#include "learned/features.h"
#include "learned/model_set.h"
#include "proprio/core/error.h"

namespace proprio {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::array<const char*, 4> kClasses = {"hardness", "motion", "intent", "link"};
const std::array<std::array<const char*, 2>, 3> kClassNames = {
    {{"soft", "hard"}, {"static", "dynamic"}, {"accidental", "intended"}}};

std::string existing(const std::string& dir, const std::string& name) {
  for (const char* ext : {"", ".yml", ".yml.gz"}) {
    const fs::path p = fs::path(dir) / (name + ext);
    if (fs::is_regular_file(p)) return p.string();
  }
  return "";
}

// One past sample, for the feature window and for replaying an event's first samples.
struct Past {
  double t = 0.0;
  JointVector q, tau, dq;
  bool has_dq = false;
};

}  // namespace

DetectorOptions voteDetectorOptions(const LearnedOptions& o) {
  DetectorOptions d;
  d.thresholds = JointVector::Constant(1, 0.5);
  d.min_duration_s = o.min_duration_s;
  d.announce_evidence_s = 0.0;
  d.release_hold_s = o.release_hold_s;
  return d;
}

struct LearnedModels::Impl {
  RobotModel model;  // a copy of the shared handle
  LearnedOptions o;
  std::string dir;
  int n = 0;
  JointVector th;
  learn::Scaler scaler;
  double window_s = 0.02;
  cv::Ptr<cv::ml::StatModel> detector;
  // A two-class RBF SVM evaluated here, allocation-free: Σ α_i exp(−γ‖x − sv_i‖²) − ρ.
  bool fast_svm = false;
  Eigen::MatrixXf sv;  // support vectors, one per row
  Eigen::VectorXf alpha, dist, sv_sq;
  Eigen::VectorXf x;
  float gamma = 0.f, rho = 0.f;
  bool positive_is_contact = true;
  std::array<cv::Ptr<cv::ml::RTrees>, 4> forests;  // hardness, motion, intent, link
  cv::Mat row, prediction, event_row, event_prediction, knn_neighbours, knn_dist;
  std::vector<Past> ring;
  size_t head = 0, size = 0;  // ring: newest at head - 1
  ThresholdDetector events;
  struct Pending {
    bool active = false;
    int id = 0;
    double t_start = 0.0;
    learn::EventSummary summary;
  } pending;
  LearnedOutput out;
  JointVector one;
  SurfaceLocalizer fits;  // the per-link part of the event features
  std::string estimator;  // the estimate the set was trained on
  Calibration calibration;

  // The options' class horizon by name, checked: one model.json lists when it lists any (else
  // the classes would be silently absent); the message names the horizons whose files are there.
  std::string classHorizon(const learn::ModelSetMeta& meta) const {
    detail::requireIn("learned", "class_horizon_s", o.class_horizon_s, 0.0, 3600.0, true);
    const std::string h = learn::horizonName(o.class_horizon_s);
    std::set<std::string> held;
    for (const auto& [cls, by_horizon] : meta.event_classes)
      for (const auto& [name, entry] : by_horizon) {
        if (name == h) return h;  // listed: loaded, or refused as missing, below
        if (!existing(dir, entry.file).empty()) held.insert(name);
      }
    if (held.empty()) return h;  // a set without event classes
    std::string list;
    for (const std::string& name : held) list += (list.empty() ? "" : ", ") + name;
    throw Error((fs::path(dir) / "model.json").string() + ": no event classes at class_horizon_s " +
                detail::shown(o.class_horizon_s) + " s (" + h + "); the set holds " + list);
  }

  Impl(const RobotModel& m, const std::string& d, const LearnedOptions& opt)
      : model(m),
        o(opt),
        dir(d),
        events(voteDetectorOptions(opt)),
        fits(m, learn::linkFitOptions()) {
    const learn::ModelSetMeta meta = learn::ModelSetMeta::read(dir, model);
    estimator = meta.estimator;
    if (meta.calibration.is_object())
      calibration = Calibration::fromJson(meta.calibration.dump(),
                                          (fs::path(dir) / "model.json").string(), model);
    n = model.dof();
    th = model.defaults().thresholds;
    window_s = meta.window_s;
    scaler.mean = meta.mean;
    scaler.scale = meta.scale;
    const std::string file = existing(dir, o.detector);
    if (file.empty())
      throw Error((fs::path(dir) / (o.detector + ".yml")).string() +
                  ": no such model in the set (train it, or choose another detector)");
    detector = learn::loadDetector(o.detector, file, 2 * n + 1);
    const std::string h = classHorizon(meta);
    for (size_t c = 0; c < kClasses.size(); ++c) {
      const learn::EventClassEntry* entry = meta.eventClass(kClasses[c], h);
      if (!entry) continue;
      const std::string& listed = entry->file;
      const std::string f = existing(dir, listed);
      if (f.empty())  // model.json names it: the set is incomplete, not partial by design
        throw Error((fs::path(dir) / listed).string() + ": listed in model.json for the " +
                    kClasses[c] + " class at " + h + ", but not in the set");
      forests[c] = learn::loadModel<cv::ml::RTrees>(f, learn::EventSummary::featureCount(n));
    }
    row.create(1, 2 * n + 1, CV_32F);
    if (o.detector == "svm") prepareFastSvm();
    event_row.create(1, learn::EventSummary::featureCount(n), CV_32F);
    ring.resize(1024);
    for (Past& p : ring) {
      p.q.setZero(n);
      p.tau.setZero(n);
      p.dq.setZero(n);
    }
    pending.summary.reset(n);
    one.setZero(1);
  }

  void prepareFastSvm() {
    const auto svm = detector.dynamicCast<cv::ml::SVM>();
    if (!svm || svm->getKernelType() != cv::ml::SVM::RBF || svm->getType() != cv::ml::SVM::C_SVC)
      return;
    cv::Mat a, idx;
    rho = static_cast<float>(svm->getDecisionFunction(0, a, idx));
    const cv::Mat vectors = svm->getSupportVectors();
    if (vectors.type() != CV_32F || vectors.cols != 2 * n + 1) return;
    sv.resize(idx.rows * idx.cols, vectors.cols);
    alpha.resize(sv.rows());
    for (int k = 0; k < sv.rows(); ++k) {
      const int i = idx.at<int>(k);
      for (int c = 0; c < vectors.cols; ++c) sv(k, c) = vectors.at<float>(i, c);
      alpha[k] = static_cast<float>(a.type() == CV_64F ? a.at<double>(k) : a.at<float>(k));
    }
    gamma = static_cast<float>(svm->getGamma());
    dist.resize(sv.rows());
    x.resize(sv.cols());
    sv_sq = sv.rowwise().squaredNorm();
    // The sign convention, and that both paths agree: checked on points around the data.
    cv::RNG rng(1);
    int agree = 0, positive_contact = 0, trials = 200;
    for (int t = 0; t < trials; ++t) {
      cv::Mat r(1, vectors.cols, CV_32F);
      rng.fill(r, cv::RNG::NORMAL, 0.0, 2.0);
      cv::Mat y;
      svm->predict(r, y);
      const bool contact = y.at<float>(0, 0) > 0.5f;
      const bool positive = decision(r.ptr<float>(0)) > 0.f;
      positive_contact += positive == contact;
    }
    positive_is_contact = positive_contact * 2 >= trials;
    for (int t = 0; t < trials; ++t) {
      cv::Mat r(1, vectors.cols, CV_32F);
      rng.fill(r, cv::RNG::NORMAL, 0.0, 2.0);
      cv::Mat y;
      svm->predict(r, y);
      agree +=
          (y.at<float>(0, 0) > 0.5f) == ((decision(r.ptr<float>(0)) > 0.f) == positive_is_contact);
    }
    fast_svm = agree >= trials - 2;  // ties at the boundary aside
  }

  float decision(const float* features) {
    // ‖x − s‖² = ‖s‖² − 2 sᵀx + ‖x‖²: one matrix-vector product, then the kernel.
    x = Eigen::Map<const Eigen::VectorXf>(features, sv.cols());
    dist.noalias() = sv * x;
    dist = (sv_sq - 2.f * dist).array() + x.squaredNorm();
    dist = (-gamma * dist.array().max(0.f)).exp();
    return alpha.dot(dist) - rho;
  }

  const Past& at(size_t back) const { return ring[(head + ring.size() - 1 - back) % ring.size()]; }

  bool predictContact() {
    if (fast_svm) return (decision(row.ptr<float>(0)) > 0.f) == positive_is_contact;
    if (o.detector == "knn") {
      detector.dynamicCast<cv::ml::KNearest>()->findNearest(row, 7, prediction, knn_neighbours,
                                                            knn_dist);
    } else {
      detector->predict(row, prediction);
    }
    if (o.detector == "mlp") return prediction.at<float>(0, 1) > prediction.at<float>(0, 0);
    if (prediction.type() == CV_32S) return prediction.at<int>(0, 0) > 0;
    return prediction.at<float>(0, 0) > 0.5f;
  }

  void classify() {
    pending.summary.row(fits, event_row.ptr<float>(0));
    out.classified = true;
    out.classified_event = pending.id;
    const char** slots[3] = {&out.hardness, &out.motion, &out.intent};
    for (size_t c = 0; c < forests.size(); ++c) {
      if (!forests[c]) continue;
      forests[c]->predict(event_row, event_prediction);
      const float v = event_prediction.at<float>(0, 0);
      if (c == 3)
        out.link = static_cast<int>(std::lround(v));
      else
        *slots[c] = kClassNames[c][v > 0.5f ? 1 : 0];
    }
    pending.active = false;
  }

  const LearnedOutput& update(const Sample& s, const MonitorOutput& m) {
    out.classified = false;
    out.detection.transition = Transition::kNone;
    if (m.status != Status::kOk && m.status != Status::kWarmingUp) return out;
    // The window: the newest past sample at least window_s old, else the oldest held.
    Past& slot = ring[head];
    slot.t = s.t;
    slot.q = s.q;
    slot.tau = m.tau_ext;
    slot.has_dq = s.has_dq;
    if (s.has_dq) slot.dq = s.dq;
    head = (head + 1) % ring.size();
    size = std::min(size + 1, ring.size());
    size_t back = size - 1;
    for (size_t k = 1; k < size; ++k)
      if (s.t - at(k).t >= window_s) {
        back = k;
        break;
      }
    learn::detectionFeatures(m.tau_ext, at(back).tau, th, row.ptr<float>(0));
    scaler.applyInPlace(row.ptr<float>(0), row.cols);
    out.contact = predictContact();
    one[0] = out.contact ? 1.0 : 0.0;
    if (m.status == Status::kOk) out.detection = events.update(s.t, one);
    const Event& e = events.event();
    out.event = (e.ongoing() || out.detection.transition == Transition::kEnded) ? &e : nullptr;

    // Classes of the monitor's events, from [t_start, t_start + T].
    const double end = pending.t_start + o.class_horizon_s + 1e-9;
    if (pending.active) {
      if (s.t > end)
        classify();
      else
        pending.summary.add(s.t, s.q, m.tau_ext, s.dq, s.has_dq, th);
    }
    if (m.detection.transition == Transition::kStarted && m.event != nullptr) {
      if (pending.active) classify();  // a new event before the last was decided
      pending.active = true;
      pending.id = m.event->id;
      pending.t_start = m.event->t_start;
      pending.summary.reset(n);
      // Replay what came since the start (the event is announced after its minimum duration).
      size_t k = 0;
      while (k + 1 < size && at(k + 1).t >= pending.t_start) ++k;
      for (size_t b = k + 1; b-- > 0;) {
        const Past& p = at(b);
        if (p.t >= pending.t_start && p.t <= pending.t_start + o.class_horizon_s + 1e-9)
          pending.summary.add(p.t, p.q, p.tau, p.dq, p.has_dq, th);
      }
    }
    return out;
  }
};

LearnedModels::LearnedModels(const RobotModel& model, const std::string& dir,
                             const LearnedOptions& options) try
    : impl_(std::make_unique<Impl>(model, dir, options)) {
} catch (const nlohmann::json::exception& e) {  // a key of the wrong type in model.json
  throw Error((fs::path(dir) / "model.json").string() + ": " + e.what());
}
LearnedModels::~LearnedModels() = default;

std::string LearnedModels::defaultDirectory(const RobotModel& model) {
  const fs::path d = fs::path(RobotModel::modelsDirectory()) / model.name() / "learned";
  return fs::exists(d / "model.json") ? d.string() : "";
}

const LearnedOutput& LearnedModels::update(const Sample& sample, const MonitorOutput& monitor) {
  return impl_->update(sample, monitor);
}

void LearnedModels::reset() {
  impl_->events.reset();
  impl_->size = 0;
  impl_->pending.active = false;
}

const std::string& LearnedModels::directory() const { return impl_->dir; }
const std::string& LearnedModels::estimator() const { return impl_->estimator; }
const Calibration& LearnedModels::calibration() const { return impl_->calibration; }
bool LearnedModels::classifiesHardness() const { return static_cast<bool>(impl_->forests[0]); }

std::string LearnedModels::describe() const {
  std::string classes;
  for (size_t c = 0; c < kClasses.size(); ++c)
    if (impl_->forests[c]) classes += (classes.empty() ? "" : ", ") + std::string(kClasses[c]);
  const std::string how = impl_->fast_svm ? " (RBF on " + std::to_string(impl_->sv.rows()) +
                                                " support vectors, evaluated allocation-free)"
                                          : "";
  return impl_->o.detector + " detector" + how +
         (classes.empty()
              ? std::string()
              : "; " + classes + " at " + learn::horizonName(impl_->o.class_horizon_s)) +
         " (" + impl_->dir + ")";
}

}  // namespace proprio
