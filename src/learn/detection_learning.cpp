#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>

#include "eval/split.h"
#include "learn/features.h"
#include "learn/model_set.h"
#include "proprio/error.h"
#include "proprio/evaluation.h"
#include "proprio/learning.h"

#include "proprio/atomic_file.h"
#include "proprio/monitor.h"
#include "proprio/offline.h"
#include "proprio/paper.h"
#include "proprio/parallel.h"
#include "proprio/skeleton.h"

namespace proprio {
namespace fs = std::filesystem;
using learn::horizonName;
using learn::Scaler;
using nlohmann::json;

namespace {

using learn::kFeatureName;
// Isolation figures are also given on the samples whose contact force reaches this, N.
constexpr double kStrongForceN = 10.0;
// The SVM's C and γ are chosen among those with no more false alarms per hour on the validation
// split than the default's, or this many if that is more.
constexpr double kMaxValidationFalseAlarms = 1.0;
constexpr int kFormatVersion = 1;

// 0 train, 1 validation, 2 test: by trajectory of a recording, never by frame.
int splitOf(const std::string& recording, long long traj, const LearningOptions& o) {
  const double u = split::unitOf(recording, traj, o.seed);
  return u < o.train_share ? 0 : u < o.train_share + o.validation_share ? 1 : 2;
}

// One recording, estimated and featurised.
struct Prepared {
  Recording rec;
  OfflineResult det;  // the threshold method's run, with τ_ext kept
  cv::Mat X;          // one float row per sample
  cv::Mat Xi;         // isolation features: rows of the samples in contact (others zero)
  std::vector<int> split;
};

Prepared prepare(const RobotModel& model, const std::string& dir, const LearningOptions& o) {
  Prepared p{Recording::load(dir), {}, {}, {}, {}};
  if (!p.rec.meta.labelled)
    throw Error((fs::path(dir) / "meta.json").string() +
                ": not labelled; learning needs ground truth");
  if (p.rec.meta.joints != model.dof())
    throw Error((fs::path(dir) / "meta.json").string() +
                ": joints = " + std::to_string(p.rec.meta.joints) + " but robot '" + model.name() +
                "' has " + std::to_string(model.dof()));
  OfflineOptions oo;
  oo.monitor.estimator = o.estimator;
  oo.monitor.calibration = o.calibration;
  oo.keep_tau_ext = true;
  p.det = runOffline(model, p.rec, oo);
  const int n = model.dof();
  const JointVector& th = model.defaults().thresholds;
  const size_t count = p.rec.samples.size();
  p.X.create(static_cast<int>(count), 2 * n + 1, CV_32F);
  // The isolation and point models learn and are tested on samples in contact only: their
  // (costlier) features are computed there.
  p.Xi = cv::Mat::zeros(static_cast<int>(count), learn::IsolationFeatures::featureCount(n), CV_32F);
  learn::IsolationFeatures iso(model);
  size_t back = 0;  // index of the sample one window ago
  for (size_t i = 0; i < count; ++i) {
    while (back + 1 < i && p.rec.samples[i].t - p.rec.samples[back + 1].t >= o.window_s) ++back;
    learn::detectionFeatures(p.det.tau_ext[i], p.det.tau_ext[back], th,
                             p.X.ptr<float>(static_cast<int>(i)));
    if (p.rec.truth[i].contact)
      iso.row(p.rec.samples[i].q, p.det.tau_ext[i], p.det.tau_ext[back], th,
              p.Xi.ptr<float>(static_cast<int>(i)));
    p.split.push_back(splitOf(fs::path(dir).filename().string(), p.rec.traj[i], o));
  }
  return p;
}

std::vector<Prepared> prepareAll(const RobotModel& model, const std::vector<std::string>& dirs,
                                 const LearningOptions& o,
                                 const std::function<void(const std::string&)>& progress) {
  std::vector<Prepared> out(dirs.size());
  std::mutex log;
  parallelFor(dirs.size(), [&](size_t i) {
    out[i] = prepare(model, dirs[i], o);
    std::lock_guard<std::mutex> lock(log);
    if (progress) progress("prepared " + dirs[i]);
  });
  return out;
}

// Rows of one split (evenly thinned to at most `limit`), standardised.
// Rows of one split that `keep` selects (evenly thinned to at most `limit`), with the label
// `label` gives, as a float column.
using Keep = std::function<bool(const Prepared&, std::size_t)>;
using Label = std::function<float(const Prepared&, std::size_t)>;
void gather(const std::vector<Prepared>& data, int split, std::size_t limit, const Keep& keep,
            const Label& label, cv::Mat& X, cv::Mat& y,
            cv::Mat Prepared::*features = &Prepared::X) {
  std::size_t total = 0;
  for (const auto& p : data)
    for (std::size_t i = 0; i < p.split.size(); ++i)
      total += p.split[i] == split && keep(p, i) ? 1 : 0;
  const double stride =
      limit > 0 && total > limit ? static_cast<double>(total) / static_cast<double>(limit) : 1.0;
  X.release();
  y.release();
  double next = 0.0;
  std::size_t seen = 0;
  for (const auto& p : data)
    for (std::size_t i = 0; i < p.split.size(); ++i) {
      if (p.split[i] != split || !keep(p, i)) continue;
      if (static_cast<double>(seen++) < next) continue;
      next += stride;
      X.push_back((p.*features).row(static_cast<int>(i)));
      y.push_back(label(p, i));
    }
}

const Keep kAll = [](const Prepared&, std::size_t) { return true; };
const Keep kInContact = [](const Prepared& p, std::size_t i) {
  return p.rec.truth[i].contact && p.rec.truth[i].link > 0;
};
const Keep kWithS = [](const Prepared& p, std::size_t i) {
  return p.rec.truth[i].contact && p.rec.truth[i].has_s;
};
const Label kContact = [](const Prepared& p, std::size_t i) {
  return p.rec.truth[i].contact ? 1.f : 0.f;
};
const Label kLink = [](const Prepared& p, std::size_t i) {
  return static_cast<float>(p.rec.truth[i].link);
};
const Label kS = [](const Prepared& p, std::size_t i) {
  return static_cast<float>(p.rec.truth[i].s);
};

cv::Ptr<cv::ml::StatModel> makeLearner(const std::string& name) {
  using namespace cv::ml;
  if (name == "lr") {
    auto m = LogisticRegression::create();
    m->setLearningRate(0.1);
    m->setIterations(500);
    m->setRegularization(LogisticRegression::REG_L2);
    m->setTrainMethod(LogisticRegression::MINI_BATCH);
    m->setMiniBatchSize(256);
    return m;
  }
  if (name == "dtree") {
    auto m = DTrees::create();
    m->setMaxDepth(12);
    m->setMinSampleCount(20);
    m->setCVFolds(0);
    return m;
  }
  if (name == "knn") {
    auto m = KNearest::create();
    m->setDefaultK(7);
    m->setIsClassifier(true);
    return m;
  }
  if (name == "rf") {  // beyond the paper: a random forest of such trees
    auto m = RTrees::create();
    m->setMaxDepth(16);
    m->setMinSampleCount(10);
    m->setCalculateVarImportance(false);
    m->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, 60, 0.0));
    return m;
  }
  if (name == "svm") {
    auto m = SVM::create();
    m->setType(SVM::C_SVC);
    m->setKernel(SVM::RBF);
    m->setC(10.0);
    m->setGamma(1.0 / 15.0);
    m->setTermCriteria(
        cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 20000, 1e-3));
    return m;
  }
  auto m = ANN_MLP::create();  // "mlp"
  cv::Mat layers = (cv::Mat_<int>(1, 4) << 15, 32, 16, 2);
  m->setLayerSizes(layers);
  m->setActivationFunction(ANN_MLP::SIGMOID_SYM, 1.0, 1.0);
  m->setTrainMethod(ANN_MLP::RPROP);
  m->setTermCriteria(
      cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 300, 1e-5));
  return m;
}

// A model file of a set: NAME.yml or NAME.yml.gz (OpenCV reads and writes both); "" if absent.
std::string modelFile(const std::string& dir, const std::string& name) {
  for (const char* ext : {".yml", ".yml.gz"}) {
    const fs::path p = fs::path(dir) / (name + ext);
    if (fs::exists(p)) return p.string();
  }
  return "";
}

cv::Ptr<cv::ml::StatModel> loadLearner(const std::string& name, const std::string& path,
                                       int inputs) {
  return learn::loadDetector(name, path, inputs);
}

// Class 0/1 per row.
std::vector<char> predict(const std::string& name, const cv::Ptr<cv::ml::StatModel>& m,
                          const cv::Mat& X) {
  cv::Mat out;
  if (name == "knn") {
    cv::Mat res;
    m.dynamicCast<cv::ml::KNearest>()->findNearest(X, 7, res);
    out = res;
  } else {
    m->predict(X, out);
  }
  std::vector<char> cls(static_cast<size_t>(X.rows));
  for (int r = 0; r < X.rows; ++r) {
    if (name == "mlp")
      cls[static_cast<size_t>(r)] = out.at<float>(r, 1) > out.at<float>(r, 0) ? 1 : 0;
    else if (out.type() == CV_32S)
      cls[static_cast<size_t>(r)] = out.at<int>(r, 0) > 0 ? 1 : 0;
    else
      cls[static_cast<size_t>(r)] = out.at<float>(r, 0) > 0.5f ? 1 : 0;
  }
  return cls;
}

// Index of the first sample at or after t.
size_t indexAt(const std::vector<Sample>& samples, double t) {
  return static_cast<size_t>(std::lower_bound(samples.begin(), samples.end(), t,
                                              [](const Sample& s, double v) { return s.t < v; }) -
                             samples.begin());
}

// One split of every recording as one recording (its samples in order, recordings one after
// another, event ids kept distinct), with its feature rows and the threshold method's output:
// what the event figures are computed on.
struct SplitView {
  Recording rec;
  cv::Mat X, Xi;
  std::vector<char> threshold_frame;
  std::vector<int> threshold_link;
  // With `surface`: per sample in labelled contact, the localization issue's surface method
  // (the recording's quiet-sample noise, warm-started while a contact lasts); 0 elsewhere.
  std::vector<int> surface_link;
  std::vector<double> surface_s;  // its s (NaN: no estimate)
  double hours = 0.0;
};

SplitView splitView(const std::vector<Prepared>& data, int split,
                    const RobotModel* surface = nullptr) {
  SplitView v;
  v.rec.meta = data.front().rec.meta;
  v.rec.meta.scenario = split == 2 ? "test split" : split == 1 ? "validation split" : "train split";
  double offset = 0.0;
  for (const auto& p : data) {
    std::unique_ptr<SurfaceLocalizer> loc;
    if (surface) {
      LocalizerOptions lo;
      lo.joint_noise_nm = quietTorqueRms(p.rec, p.det);
      loc = std::make_unique<SurfaceLocalizer>(*surface, lo);
    }
    ContactEstimate previous;
    for (size_t i = 0; i < p.split.size(); ++i) {
      if (p.split[i] != split) continue;
      if (loc) {
        int link = 0;
        double s_est = std::nan("");
        if (p.rec.truth[i].contact && p.rec.truth[i].link > 0) {
          previous = loc->estimate(p.rec.samples[i].q, p.det.tau_ext[i],
                                   previous.valid ? &previous : nullptr);
          link = previous.valid ? previous.link : 0;
          if (previous.valid) s_est = previous.s;
        } else {
          previous = ContactEstimate{};
        }
        v.surface_link.push_back(link);
        v.surface_s.push_back(s_est);
      }
      Sample s = p.rec.samples[i];
      s.t += offset;  // recordings one after another, each trajectory apart by its own gaps
      v.rec.samples.push_back(s);
      TruthSample t = p.rec.truth[i];
      if (t.event > 0) t.event += static_cast<int>(offset);  // distinct ids across recordings
      v.rec.truth.push_back(t);
      v.rec.traj.push_back(p.rec.traj[i]);
      v.X.push_back(p.X.row(static_cast<int>(i)));
      v.Xi.push_back(p.Xi.row(static_cast<int>(i)));
      v.threshold_frame.push_back(p.det.over_threshold[i]);
      v.threshold_link.push_back(p.det.link[i]);
    }
    offset += p.rec.samples.back().t + 10.0;
  }
  v.hours = static_cast<double>(v.rec.samples.size()) / data.front().rec.meta.rate_hz / 3600.0;
  return v;
}

// Per-frame decisions into events, as the threshold detector makes them (a 1-channel detector
// on the 0/1 stream: minimum duration, release hold); `state` gets the online event state.
std::vector<Event> frameEvents(const Recording& rec, const std::vector<char>& frame,
                               std::vector<char>& state) {
  DetectorOptions d;
  d.thresholds = JointVector::Constant(1, 0.5);
  ThresholdDetector det(d);
  std::vector<Event> out;
  state.assign(frame.size(), 0);
  JointVector v(1);
  double prev_t = -1e9;
  for (size_t i = 0; i < frame.size(); ++i) {
    const double t = rec.samples[i].t;
    if (t - prev_t > 0.1) {  // a gap between trajectories of the split
      if (!out.empty() && out.back().ongoing()) out.back().t_end = prev_t;
      det.reset();
    }
    prev_t = t;
    v[0] = frame[i];
    const DetectionState s = det.update(t, v);
    state[i] = s.in_collision;
    if (s.transition == Transition::kStarted) out.push_back(det.event());
    if (s.transition == Transition::kEnded) out.back() = det.event();
  }
  return out;
}

// --- Hard vs soft (Fig. 8): 1 s of tau_ext of all joints, a 256-point FFT, 128 magnitudes each.
constexpr int kFftPoints = 256;
constexpr int kFftBins = 128;
const std::vector<std::string> kPlacements = {"before", "after", "centred"};

struct HardnessSet {
  cv::Mat X;                      // one row per detected event with a labelled hardness
  std::vector<int> label, split;  // label: 1 hard, 0 soft
};

// The window [t0, t0 + 1 s) of a placement: before detection, after onset, centred on detection.
double windowStart(const std::string& placement, const Event& e) {
  if (placement == "before") return e.t_detect - 1.0;
  if (placement == "after") return e.t_start;
  return e.t_detect - 0.5;
}

HardnessSet hardnessSet(const std::vector<Prepared>& data, const std::string& placement, int dof) {
  HardnessSet h;
  for (const auto& p : data) {
    const auto& samples = p.rec.samples;
    auto at = [&](double t) { return indexAt(samples, t); };
    for (const Event& e : p.det.events) {
      // The true hardness: the first labelled contact sample of the event.
      const size_t i_start = at(e.t_start), i_end = at(e.ongoing() ? samples.back().t : e.t_end);
      int label = -1;
      for (size_t i = i_start; i <= i_end && i < p.rec.truth.size() && label < 0; ++i)
        if (p.rec.truth[i].contact && !p.rec.truth[i].hardness.empty())
          label = p.rec.truth[i].hardness == "hard" ? 1 : 0;
      if (label < 0) continue;  // a false alarm or an unlabelled contact
      const double t0 = windowStart(placement, e);
      const size_t a = at(t0), b = at(t0 + 1.0);
      if (b <= a || b > samples.size()) continue;
      // At most 256 samples of the window, evenly (a 1 kHz recording keeps every fourth).
      const size_t step = std::max<size_t>(1, (b - a + kFftPoints - 1) / kFftPoints);
      cv::Mat row(1, dof * kFftBins, CV_32F);
      for (int j = 0; j < dof; ++j) {
        cv::Mat signal = cv::Mat::zeros(1, kFftPoints, CV_32F), spectrum;
        int k = 0;
        for (size_t i = a; i < b && k < kFftPoints; i += step)
          signal.at<float>(0, k++) = static_cast<float>(p.det.tau_ext[i][j]);
        cv::dft(signal, spectrum, cv::DFT_COMPLEX_OUTPUT);
        for (int f = 0; f < kFftBins; ++f) {
          const cv::Vec2f c = spectrum.at<cv::Vec2f>(0, f);
          row.at<float>(0, j * kFftBins + f) = std::log1p(std::hypot(c[0], c[1]));
        }
      }
      h.X.push_back(row);
      h.label.push_back(label);
      h.split.push_back(p.split[std::min(at(e.t_detect), p.split.size() - 1)]);
    }
  }
  return h;
}

cv::Mat rowsOf(const HardnessSet& h, int split, std::vector<int>* labels) {
  cv::Mat out;
  for (int r = 0; r < h.X.rows; ++r)
    if (h.split[static_cast<size_t>(r)] == split) {
      out.push_back(h.X.row(r));
      if (labels) labels->push_back(h.label[static_cast<size_t>(r)]);
    }
  return out;
}

cv::Ptr<cv::ml::ANN_MLP> hardnessNetwork(int inputs) {
  auto m = cv::ml::ANN_MLP::create();
  cv::Mat layers = (cv::Mat_<int>(1, 3) << inputs, 100, 2);  // the paper's: one hidden layer of 100
  m->setLayerSizes(layers);
  m->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 1.0, 1.0);
  m->setTrainMethod(cv::ml::ANN_MLP::RPROP);
  m->setTermCriteria(
      cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 300, 1e-5));
  return m;
}

std::vector<int> hardnessPredict(const cv::Ptr<cv::ml::StatModel>& m, const cv::Mat& X) {
  cv::Mat out;
  m->predict(X, out);
  std::vector<int> cls(static_cast<size_t>(X.rows));
  for (int r = 0; r < X.rows; ++r)
    cls[static_cast<size_t>(r)] = out.at<float>(r, 1) > out.at<float>(r, 0) ? 1 : 0;
  return cls;
}

double agreement(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.empty()) return std::nan("");
  long ok = 0;
  for (size_t i = 0; i < a.size(); ++i) ok += a[i] == b[i];
  return static_cast<double>(ok) / static_cast<double>(a.size());
}

// --- Event classes (Fig. 7's taxonomy): hardness, motion and intent of each detected event,
// from what the first T seconds after its start show, for several T (how early a decision is
// good). Random forests on a small summary of τ_ext and q̇ over [t_start, t_start + T].
const std::vector<double> kHorizons = {0.02, 0.05, 0.1, 0.2, 1.0};
// The binary classes of Fig. 7, then the link (multi-class: event-level isolation).
const std::vector<std::string> kEventClasses = {"hardness", "motion", "intent", "link"};
constexpr size_t kLinkClass = 3;

struct EventSet {
  cv::Mat X;  // one row per detected event that overlaps a labelled contact
  std::vector<std::array<int, 4>> label;  // per class: 1 hard/dynamic/intended, 0 the other,
                                          // -1 unknown; the link 1..n
  std::vector<int> split;
  std::vector<char> truth_continuous, detected_continuous;
  std::vector<int> surface_link;  // the surface localizer's link at the window's peak (0: none)
};

EventSet eventSet(const std::vector<Prepared>& data, double horizon, const RobotModel& model) {
  const int dof = model.dof();
  const JointVector& thresholds = model.defaults().thresholds;
  SurfaceLocalizer fits(model, learn::linkFitOptions());
  EventSet out;
  for (const auto& p : data) {
    // The localization issue's surface method beside the forests, with the recording's noise.
    LocalizerOptions lo;
    lo.joint_noise_nm = quietTorqueRms(p.rec, p.det);
    SurfaceLocalizer surface(model, lo);
    const auto& samples = p.rec.samples;
    auto at = [&](double t) { return indexAt(samples, t); };
    // Span of each ground-truth event id, for its true duration class.
    std::map<int, std::pair<double, double>> span;
    for (size_t i = 0; i < p.rec.truth.size(); ++i) {
      const int id = p.rec.truth[i].event;
      if (id <= 0) continue;
      auto it = span.find(id);
      if (it == span.end())
        span[id] = {samples[i].t, samples[i].t};
      else
        it->second.second = samples[i].t;
    }
    for (const Event& e : p.det.events) {
      const size_t i_start = at(e.t_start), i_end = at(e.ongoing() ? samples.back().t : e.t_end);
      size_t first = samples.size();
      for (size_t i = i_start; i <= i_end && i < p.rec.truth.size(); ++i)
        if (p.rec.truth[i].contact && p.rec.truth[i].event > 0) {
          first = i;
          break;
        }
      if (first == samples.size()) continue;  // a false alarm
      const TruthSample& t = p.rec.truth[first];
      std::array<int, 4> label{-1, -1, -1, t.link > 0 ? t.link : -1};
      if (!t.hardness.empty()) label[0] = t.hardness == "hard";
      if (!t.motion.empty()) label[1] = t.motion == "dynamic";
      if (!t.intent.empty()) label[2] = t.intent == "intended";
      const size_t a = i_start;
      const size_t b = std::max(a + 1, std::min(samples.size(), at(e.t_start + horizon + 1e-9)));
      if (b > p.det.tau_ext.size()) continue;
      learn::EventSummary sum;
      sum.reset(dof);
      for (size_t i = a; i < b; ++i)
        sum.add(samples[i].t, samples[i].q, p.det.tau_ext[i], samples[i].dq, samples[i].has_dq,
                thresholds);
      cv::Mat row(1, learn::EventSummary::featureCount(dof), CV_32F);
      sum.row(fits, row.ptr<float>(0));
      const ContactEstimate est = surface.estimate(sum.peakQ(), sum.peakTau());
      out.surface_link.push_back(est.valid ? est.link : 0);
      out.X.push_back(row);
      out.label.push_back(label);
      out.split.push_back(p.split[std::min(first, p.split.size() - 1)]);
      const auto sp = span.at(t.event);
      out.truth_continuous.push_back(sp.second - sp.first > 1.0);
      out.detected_continuous.push_back(e.duration(samples.back().t) > 1.0);
    }
  }
  return out;
}

cv::Ptr<cv::ml::RTrees> eventForest() {
  auto f = cv::ml::RTrees::create();
  f->setMaxDepth(10);
  f->setMinSampleCount(3);
  f->setCalculateVarImportance(false);
  f->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, 100, 0.0));
  return f;
}

// Rows of `split` whose label for class c is known.
cv::Mat eventRows(const EventSet& s, int split, int c, std::vector<int>* labels) {
  cv::Mat out;
  for (int r = 0; r < s.X.rows; ++r) {
    const auto k = static_cast<size_t>(r);
    if (s.split[k] != split || s.label[k][static_cast<size_t>(c)] < 0) continue;
    out.push_back(s.X.row(r));
    labels->push_back(s.label[k][static_cast<size_t>(c)]);
  }
  return out;
}

std::vector<int> forestPredict(const cv::Ptr<cv::ml::StatModel>& m, const cv::Mat& X) {
  std::vector<int> out(static_cast<size_t>(X.rows));
  if (X.rows == 0) return out;
  cv::Mat y;
  m->predict(X, y);
  for (int r = 0; r < X.rows; ++r)
    out[static_cast<size_t>(r)] = static_cast<int>(std::lround(y.at<float>(r, 0)));
  return out;
}

// The per-sample isolation models of a set (Table 2), the forest beyond the paper's.
const std::array<const char*, 4> kIsolationModels = {"iso_dtree", "iso_knn", "iso_mlp", "iso_rf"};

}  // namespace

std::vector<std::string> detectionLearners() { return {"lr", "dtree", "knn", "svm", "mlp", "rf"}; }

namespace {

cv::Mat oneHot(const cv::Mat& labels, int classes, int offset) {
  cv::Mat r = cv::Mat::zeros(labels.rows, classes, CV_32F);
  for (int i = 0; i < labels.rows; ++i) r.at<float>(i, labels.at<int>(i, 0) - offset) = 1.f;
  return r;
}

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
    const json svm_selection = selectSvm();
    const json hardness = trainHardness();
    const json event_classes = trainEventClasses();
    writeMeta(svm_selection, hardness, event_classes);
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

  // The SVM of the grid with the most validation events found among those with no more
  // validation false alarms than the default (or kMaxValidationFalseAlarms per hour, if more);
  // ties: frame accuracy.
  json selectSvm() {
    const auto& data = data_;
    const auto& svm_grid = svm_grid_;
    auto& todo = todo_;
    const auto& scaler = scaler_;
    const auto& out_dir = out_dir_;
    const auto& ext = ext_;
    const auto& progress = progress_;
    json svm_selection = json::array();
    if (svm_grid.size() > 1) {
      const SplitView val = splitView(data, 1);
      if (!val.rec.samples.empty()) {
        const cv::Mat Xv = scaler.apply(val.X);
        size_t chosen = 0;
        double best_recall = -1.0, best_accuracy = -1.0, cap = kMaxValidationFalseAlarms;
        std::vector<std::array<double, 3>> figures;
        for (size_t c = 0; c < svm_grid.size(); ++c) {
          const std::vector<char> frame = predict("svm", todo[svm_grid[c].job].model, Xv);
          std::vector<char> state;
          const std::vector<Event> ev = frameEvents(val.rec, frame, state);
          const DetectionMetrics m = evaluateDetection(val.rec, ev, state);
          const double fa = val.hours > 0.0 ? m.false_alarms / val.hours : 0.0;
          const double acc = frameAccuracy(val.rec, frame);
          figures.push_back({m.event_recall, fa, acc});
          if (c == 0) cap = std::max(cap, fa + 1e-9);  // the default comes first
          const bool better =
              m.event_recall > best_recall + 1e-12 ||
              (std::abs(m.event_recall - best_recall) <= 1e-12 && acc > best_accuracy);
          if (fa <= cap && better) {
            chosen = c;
            best_recall = m.event_recall;
            best_accuracy = acc;
          }
        }
        for (size_t c = 0; c < svm_grid.size(); ++c)
          svm_selection.push_back({{"C", svm_grid[c].C},
                                   {"gamma", svm_grid[c].gamma},
                                   {"validation_event_recall", figures[c][0]},
                                   {"validation_false_alarms_per_hour", figures[c][1]},
                                   {"validation_accuracy", figures[c][2]},
                                   {"chosen", c == chosen}});
        if (chosen != 0)
          todo[svm_grid[chosen].job].model->save((fs::path(out_dir) / ("svm" + ext)).string());
        if (progress)
          progress("chose the SVM with C " + std::to_string(svm_grid[chosen].C) + ", gamma " +
                   std::to_string(svm_grid[chosen].gamma) +
                   " on the validation split (event recall " + std::to_string(figures[chosen][0]) +
                   ", " + std::to_string(figures[chosen][1]) + " false alarms/h)");
      }
    }
    return svm_selection;
  }

  // Hard vs soft, one network per window placement; the default is the best on validation.
  json trainHardness() {
    const auto& data = data_;
    const auto& model = model_;
    const auto& o = o_;
    const auto& out_dir = out_dir_;
    const auto& ext = ext_;
    const auto& progress = progress_;
    json hardness = json::object();
    std::string best_placement;
    double best_validation = -1.0;
    for (const std::string& placement : kPlacements) {
      const HardnessSet h = hardnessSet(data, placement, model.dof());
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
      cv::setRNGSeed(static_cast<int>(o.seed * 1000 + 500 + hardness.size()));
      net->train(cv::ml::TrainData::create(hs.apply(Xtr), cv::ml::ROW_SAMPLE, responses));
      net->save((fs::path(out_dir) / ("hardness_" + placement + ext)).string());
      const double val =
          Xval.rows ? agreement(hardnessPredict(net, hs.apply(Xval)), val_labels) : std::nan("");
      hardness[placement] = {
          {"mean", hs.mean},
          {"scale", hs.scale},
          {"train_events", Xtr.rows},
          {"validation_events", Xval.rows},
          {"validation_accuracy", std::isfinite(val) ? json(val) : json(nullptr)}};
      if (std::isfinite(val) && val > best_validation) {
        best_validation = val;
        best_placement = placement;
      }
      if (progress)
        progress("trained hardness (" + placement + ") on " + std::to_string(Xtr.rows) +
                 " events, validation accuracy " + std::to_string(val));
    }
    best_placement_ = best_placement;
    return hardness;
  }

  // Event classes at each horizon (random forests, small and fast; both cores).
  json trainEventClasses() {
    const auto& data = data_;
    const auto& model = model_;
    const auto& o = o_;
    const auto& out_dir = out_dir_;
    const auto& ext = ext_;
    const auto& progress = progress_;
    json event_classes = json::object();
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
        const EventSet es = eventSet(data, h, model);
        for (size_t c = 0; c < kEventClasses.size(); ++c) {
          std::vector<int> tr, val;
          const cv::Mat Xtr = eventRows(es, 0, static_cast<int>(c), &tr);
          const cv::Mat Xval = eventRows(es, 1, static_cast<int>(c), &val);
          if (Xtr.rows < 10 || std::set<int>(tr.begin(), tr.end()).size() < 2) {
            if (progress && h == kHorizons.front())
              progress("event class " + kEventClasses[c] + ": the training split has " +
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
                           "event_" + kEventClasses[c] + "_" + horizonName(h) + ext, h, Xtr, y,
                           Xval, val, std::nan(""), forest});
        }
      }
      parallelFor(ejobs.size(), [&](size_t k) {
        EventJob& j = ejobs[k];
        cv::setRNGSeed(static_cast<int>(o.seed * 1000 + 600 + k));
        j.forest->train(cv::ml::TrainData::create(j.X, cv::ml::ROW_SAMPLE, j.y));
        j.forest->save((fs::path(out_dir) / j.file).string());
        if (j.Xval.rows) j.val_accuracy = agreement(forestPredict(j.forest, j.Xval), j.val);
      });
      for (const EventJob& j : ejobs) {
        event_classes[j.cls][horizonName(j.horizon)] = {
            {"file", j.file},
            {"horizon_s", j.horizon},
            {"train_events", j.X.rows},
            {"validation_events", j.Xval.rows},
            {"validation_accuracy",
             std::isfinite(j.val_accuracy) ? json(j.val_accuracy) : json(nullptr)}};
      }
      if (progress)
        progress("trained " + std::to_string(ejobs.size()) +
                 " event-class forests (hardness, motion, intent at " +
                 std::to_string(kHorizons.size()) + " horizons)");
    }
    return event_classes;
  }

  void writeMeta(const json& svm_selection, const json& hardness, const json& event_classes) {
    const auto& model = model_;
    const auto& o = o_;
    const auto& dirs = dirs_;
    const auto& best_placement = best_placement_;
    const auto& X = X_;
    const auto& Xs = Xs_;
    const auto& scaler = scaler_;
    const auto& iso_scaler = iso_scaler_;
    const int iso_features = iso_features_;
    json meta = {{"format", "proprio-detection-models"},
                 {"hardness", hardness},
                 {"hardness_default", best_placement},
                 {"event_classes", event_classes},
                 {"event_features", learn::kEventFeatureName},
                 {"svm_selection", svm_selection},
                 {"version", kFormatVersion},
                 {"robot", model.name()},
                 {"joints", model.dof()},
                 {"features", kFeatureName},
                 {"feature_count", 2 * model.dof() + 1},
                 {"window_s", o.window_s},
                 {"estimator", toString(o.estimator)},
                 {"calibration",
                  o.calibration.empty() ? json(nullptr) : json::parse(o.calibration.toJson())},
                 {"seed", o.seed},
                 {"train_share", o.train_share},
                 {"validation_share", o.validation_share},
                 {"train_samples", X.rows},
                 {"train_samples_knn_svm", Xs.rows},
                 {"learners", detectionLearners()},
                 {"mean", scaler.mean},
                 {"scale", scaler.scale},
                 {"isolation_features", learn::kIsolationFeatureName},
                 {"isolation_feature_count", iso_features},
                 {"isolation_mean", iso_scaler.mean},
                 {"isolation_scale", iso_scaler.scale},
                 {"data", dirs}};
    writeFileAtomically((fs::path(out_dir_) / "model.json").string(), meta.dump(2) + "\n");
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
  learn::readModelSet(dir, model);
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
  const fs::path staged = stagingDirectory(out);
  try {
    trainInto(model, dirs, staged.string(), o, progress);
    checkWrittenSet(model, staged.string());
    replaceDirectory(staged, out);
  } catch (...) {
    fs::remove_all(staged, ec);
    throw;
  }
}

namespace {
std::vector<ResultRow> evaluateSet(const RobotModel& model, const std::vector<std::string>& dirs,
                                   const std::string& models_dir,
                                   const std::function<void(const std::string&)>& progress,
                                   bool all_test, const Calibration* calibration, bool validation);
}  // namespace

std::vector<ResultRow> evaluateDetectors(const RobotModel& model,
                                         const std::vector<std::string>& dirs,
                                         const std::string& models_dir,
                                         const std::function<void(const std::string&)>& progress,
                                         bool all_test, const Calibration* calibration,
                                         bool validation) {
  try {
    return evaluateSet(model, dirs, models_dir, progress, all_test, calibration, validation);
  } catch (const json::exception& e) {  // a key of the wrong type in model.json
    throw Error((fs::path(models_dir) / "model.json").string() + ": " + e.what());
  }
}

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
    meta_ = learn::readModelSet(models_dir, model);
    const json& meta = meta_;
    LearningOptions o;
    o.seed = meta.value("seed", 1ULL);
    o.train_share = meta.value("train_share", 0.6);
    o.validation_share = meta.value("validation_share", 0.2);
    o.window_s = meta.value("window_s", 0.02);
    if (all_test) o.train_share = o.validation_share = 0.0;
    o.estimator = parseEstimatorKind(meta.value("estimator", std::string("momentum")));
    if (calibration)
      o.calibration = *calibration;
    else if (meta.contains("calibration") && meta["calibration"].is_object())
      o.calibration = Calibration::fromJson(meta["calibration"].dump(),
                                            (fs::path(models_dir) / "model.json").string(), model);
    split_ = validation && !all_test ? 1 : 2;
    split_name_ = all_test ? "all" : split_ == 1 ? "validation" : "test";
    scaler_.mean = meta.at("mean").get<std::vector<float>>();
    scaler_.scale = meta.at("scale").get<std::vector<float>>();
    data_ = prepareAll(model, dirs, o, progress);

    view_ = splitView(data_, split_, &model);
    if (view_.rec.samples.empty()) throw Error("evaluate: the test split is empty");
    Xn_ = scaler_.apply(view_.X);
  }

  // The detection rows of one method's per-sample decisions (Table 1 and the event figures).
  void report(const std::string& method, const std::vector<char>& frame, double us) {
    const Recording& test = view_.rec;
    const double hours = view_.hours;
    const std::string& split_name = split_name_;
    std::vector<ResultRow>& rows = rows_;
    auto events = [&](const std::vector<char>& f, std::vector<char>& state) {
      return frameEvents(test, f, state);
    };
    std::vector<char> state;
    const std::vector<Event> ev = events(frame, state);
    DetectionMetrics m = evaluateDetection(test, ev, state);
    const long n = static_cast<long>(frame.size());
    auto add = [&](const char* metric, double v, std::optional<double> p, long count) {
      rows.push_back({"detection", method, metric, v, p, "", count, split_name});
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
    rows.push_back({"timing", method, "us_per_sample", us, std::nullopt, "", n, split_name});
  }

  void detection() {
    const auto& data = data_;
    const auto& models_dir = models_dir_;
    const auto& progress = progress_;
    const cv::Mat& Xn = Xn_;
    const std::vector<char>& threshold_frame = view_.threshold_frame;
    double threshold_us = 0.0;
    for (const auto& p : data)
      threshold_us += p.det.us_per_sample / static_cast<double>(data.size());
    report("threshold", threshold_frame, threshold_us);
    for (const std::string& name : detectionLearners()) {
      const std::string file = modelFile(models_dir, name);
      if (file.empty()) continue;  // a partial set (the shipped defaults hold the best only)
      const auto m = loadLearner(name, file, Xn.cols);
      const auto t0 = std::chrono::steady_clock::now();
      const std::vector<char> frame = predict(name, m, Xn);
      const double us = static_cast<double>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                std::chrono::steady_clock::now() - t0)
                                                .count()) /
                        1000.0 / static_cast<double>(Xn.rows);
      report(name, frame, us);
      if (progress) progress("evaluated " + name);
    }
  }

  void isolation() {
    const Recording& test = view_.rec;
    const json& meta = meta_;
    const auto& models_dir = models_dir_;
    const cv::Mat& Xitest = view_.Xi;
    const std::vector<int>& threshold_link = view_.threshold_link;
    const SplitView& view = view_;
    const std::string& split_name = split_name_;
    std::vector<ResultRow>& rows = rows_;
    // Link isolation (Table 2) and point regression (Table 3) on the test samples in contact.
    std::vector<int> contact_rows, s_rows;
    for (size_t i = 0; i < test.truth.size(); ++i) {
      if (test.truth[i].contact && test.truth[i].link > 0)
        contact_rows.push_back(static_cast<int>(i));
      if (test.truth[i].contact && test.truth[i].has_s) s_rows.push_back(static_cast<int>(i));
    }
    // The isolation and point models' own features and scaler (sets from before them refused).
    Scaler iso_scaler;
    if (meta.contains("isolation_mean")) {
      if (meta.value("isolation_features", "") != learn::kIsolationFeatureName)
        throw Error((fs::path(models_dir) / "model.json").string() +
                    ": isolation models trained on features '" +
                    meta.value("isolation_features", std::string("?")) +
                    "', this build computes '" + learn::kIsolationFeatureName + "' (train again)");
      iso_scaler.mean = meta.at("isolation_mean").get<std::vector<float>>();
      iso_scaler.scale = meta.at("isolation_scale").get<std::vector<float>>();
    }
    Xin_ = iso_scaler.mean.empty() ? cv::Mat() : iso_scaler.apply(Xitest);
    const cv::Mat& Xin = Xin_;
    auto subset = [&](const std::vector<int>& idx) {
      for (const char* name : kIsolationModels)
        if (Xin.empty() && !modelFile(models_dir, name).empty())
          throw Error(
              (fs::path(models_dir) / "model.json").string() + ": " + name +
              " has no isolation feature scaler (a set from an older proprio: train again)");
      cv::Mat out;
      for (int i : idx) out.push_back(Xin.row(i));
      return out;
    };
    if (!contact_rows.empty()) {
      long right = 0;
      for (int i : contact_rows)
        right += threshold_link[static_cast<size_t>(i)] == test.truth[static_cast<size_t>(i)].link;
      rows.push_back({"isolation", "threshold", "link_accuracy",
                      static_cast<double>(right) / contact_rows.size(),
                      paper::figure("isolation", "threshold"), "",
                      static_cast<long>(contact_rows.size()), split_name});
      long strong = 0, strong_ok = 0;
      for (int i : contact_rows) {
        const TruthSample& t = test.truth[static_cast<size_t>(i)];
        if (!t.has_force || t.force.norm() < kStrongForceN) continue;
        ++strong;
        strong_ok += threshold_link[static_cast<size_t>(i)] == t.link;
      }
      rows.push_back({"isolation", "threshold", "link_accuracy_10n",
                      strong ? static_cast<double>(strong_ok) / strong : std::nan(""), std::nullopt,
                      "", strong, split_name});
      // The surface localizer on the same samples (beyond the paper's table: the analytical
      // method of the localization issue, per sample, warm-started).
      long surf_ok = 0, surf_strong = 0, surf_strong_ok = 0;
      for (int i : contact_rows) {
        const TruthSample& t = test.truth[static_cast<size_t>(i)];
        const bool ok = view.surface_link[static_cast<size_t>(i)] == t.link;
        surf_ok += ok;
        if (!t.has_force || t.force.norm() < kStrongForceN) continue;
        ++surf_strong;
        surf_strong_ok += ok;
      }
      rows.push_back({"isolation", "surface", "link_accuracy",
                      static_cast<double>(surf_ok) / contact_rows.size(), std::nullopt, "",
                      static_cast<long>(contact_rows.size()), split_name});
      rows.push_back(
          {"isolation", "surface", "link_accuracy_10n",
           surf_strong ? static_cast<double>(surf_strong_ok) / surf_strong : std::nan(""),
           std::nullopt, "", surf_strong, split_name});
      const cv::Mat Xc = subset(contact_rows);
      for (const std::string name : kIsolationModels) {
        const std::string file = modelFile(models_dir, name);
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
        rows.push_back({"isolation", name, "link_accuracy", static_cast<double>(ok) / Xc.rows,
                        paper::figure("isolation", name), "", Xc.rows, split_name});
        rows.push_back({"isolation", name, "link_accuracy_10n",
                        strong ? static_cast<double>(strong_ok) / strong : std::nan(""),
                        std::nullopt, "", strong, split_name});
      }
    }
  }

  void hardness() {
    const json& meta = meta_;
    const auto& models_dir = models_dir_;
    const auto& data = data_;
    const auto& model = model_;
    const int split = split_;
    const std::string& split_name = split_name_;
    std::vector<ResultRow>& rows = rows_;
    // Hard vs soft on the test split's detected events (Fig. 8: 89.5 %, over windows there).
    if (meta.contains("hardness")) {
      for (const std::string& placement : kPlacements) {
        if (!meta["hardness"].contains(placement)) continue;
        const std::string file = modelFile(models_dir, "hardness_" + placement);
        if (file.empty()) continue;
        const auto net = learn::loadModel<cv::ml::ANN_MLP>(file);
        Scaler hs;
        hs.mean = meta["hardness"][placement].at("mean").get<std::vector<float>>();
        hs.scale = meta["hardness"][placement].at("scale").get<std::vector<float>>();
        const HardnessSet h = hardnessSet(data, placement, model.dof());
        std::vector<int> labels;
        const cv::Mat X = rowsOf(h, split, &labels);
        if (X.rows == 0) continue;
        const std::vector<int> pred = hardnessPredict(net, hs.apply(X));
        long cm[2][2] = {{0, 0}, {0, 0}};  // [true][predicted], 0 soft, 1 hard
        for (size_t i = 0; i < pred.size(); ++i) ++cm[labels[i]][pred[i]];
        const bool chosen = meta.value("hardness_default", std::string()) == placement;
        const std::string method = "fft_mlp_" + placement + (chosen ? "*" : "");
        auto add = [&](const char* metric, double v, std::optional<double> paper) {
          rows.push_back({"hardness", method, metric, v, paper, "", X.rows, split_name});
        };
        add("accuracy", agreement(pred, labels), paper::figure("hardness", "fft_mlp"));
        add("hard_as_hard", static_cast<double>(cm[1][1]), std::nullopt);
        add("hard_as_soft", static_cast<double>(cm[1][0]), std::nullopt);
        add("soft_as_soft", static_cast<double>(cm[0][0]), std::nullopt);
        add("soft_as_hard", static_cast<double>(cm[0][1]), std::nullopt);
      }
    }
  }

  void eventClasses() {
    const json& meta = meta_;
    const auto& models_dir = models_dir_;
    const auto& data = data_;
    const auto& model = model_;
    const int split = split_;
    const std::string& split_name = split_name_;
    std::vector<ResultRow>& rows = rows_;
    // Event classes against the time since the event's start; the duration class of the detector.
    if (meta.contains("event_classes")) {
      for (double h : kHorizons) {
        const EventSet es = eventSet(data, h, model);
        if (h == kHorizons.back()) {
          long ok = 0, n = 0;
          for (size_t k = 0; k < es.split.size(); ++k) {
            if (es.split[k] != split) continue;
            ++n;
            ok += es.truth_continuous[k] == es.detected_continuous[k];
          }
          if (n > 0)
            rows.push_back({"duration", "threshold_events", "accuracy", static_cast<double>(ok) / n,
                            std::nullopt, "", n, split_name});
        }
        for (size_t c = 0; c < kEventClasses.size(); ++c) {
          const std::string& cls = kEventClasses[c];
          if (!meta["event_classes"].contains(cls) ||
              !meta["event_classes"][cls].contains(horizonName(h)))
            continue;
          const fs::path file =
              fs::path(models_dir) / meta["event_classes"][cls][horizonName(h)].at("file");
          if (!fs::exists(file)) continue;
          std::vector<int> labels;
          const cv::Mat X = eventRows(es, split, static_cast<int>(c), &labels);
          if (X.rows == 0) continue;
          const auto forest = learn::loadModel<cv::ml::RTrees>(file.string(), X.cols);
          const std::vector<int> pred = forestPredict(forest, X);
          const std::string method = "event_rf@" + horizonName(h);
          if (c == kLinkClass) {  // event-level isolation: which link, from the event's start
            rows.push_back({"isolation", method, "link_accuracy", agreement(pred, labels),
                            std::nullopt, "", X.rows, split_name});
            // The surface localizer at the same window's peak, on the same events.
            long right = 0, n = 0;
            for (size_t k = 0; k < es.split.size(); ++k) {
              if (es.split[k] != split || es.label[k][kLinkClass] < 0) continue;
              ++n;
              right += es.surface_link[k] == es.label[k][kLinkClass] ? 1 : 0;
            }
            if (n > 0)
              rows.push_back({"isolation", "surface@" + horizonName(h), "link_accuracy",
                              static_cast<double>(right) / n, std::nullopt, "", n, split_name});
            continue;
          }
          long cm[2][2] = {{0, 0}, {0, 0}};
          for (size_t i = 0; i < pred.size(); ++i) ++cm[labels[i]][pred[i]];
          const std::optional<double> paper =
              cls == "hardness" && h == 1.0 ? paper::figure("hardness", "fft_mlp") : std::nullopt;
          rows.push_back(
              {cls, method, "accuracy", agreement(pred, labels), paper, "", X.rows, split_name});
          const auto recallOf = [&](int c) {
            const long total = cm[c][0] + cm[c][1];
            return total ? static_cast<double>(cm[c][c]) / total : std::nan("");
          };
          rows.push_back({cls, method, "balanced_accuracy", 0.5 * (recallOf(0) + recallOf(1)),
                          std::nullopt, "", X.rows, split_name});
          const char* names[2] = {cls == "hardness" ? "soft"
                                  : cls == "motion" ? "static"
                                                    : "accidental",
                                  cls == "hardness" ? "hard"
                                  : cls == "motion" ? "dynamic"
                                                    : "intended"};
          for (int a = 0; a < 2; ++a)
            for (int b = 0; b < 2; ++b)
              rows.push_back({cls, method, std::string(names[a]) + "_as_" + names[b],
                              static_cast<double>(cm[a][b]), std::nullopt, "", X.rows, split_name});
        }
      }
    }
  }

  // Point regression (Table 3) on the test samples in contact with a labelled s.
  void points() {
    const Recording& test = view_.rec;
    const auto& models_dir = models_dir_;
    const auto& model = model_;
    const SplitView& view = view_;
    const cv::Mat& Xn = Xn_;
    const cv::Mat& Xin = Xin_;
    const std::string& split_name = split_name_;
    std::vector<ResultRow>& rows = rows_;
    std::vector<int> s_rows;
    for (size_t i = 0; i < test.truth.size(); ++i)
      if (test.truth[i].contact && test.truth[i].has_s) s_rows.push_back(static_cast<int>(i));
    if (!s_rows.empty()) {
      const double L = Skeleton(model).length();
      cv::Mat Xs;
      for (int i : s_rows) Xs.push_back(Xn.row(i));
      cv::Mat Xsi;  // the isolation features of the same samples (point_rf)
      if (!Xin.empty())
        for (int i : s_rows) Xsi.push_back(Xin.row(i));
      for (const std::string name : {"point_nn1", "point_nn2", "point_rf"}) {
        const std::string file = modelFile(models_dir, name);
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
          if (!std::isfinite(view.surface_s[i])) continue;
          sum_where += e * e;
          ++where;
        }
        rows.push_back({"localization", name, "rmse_l_cm", 100.0 * std::sqrt(sum / Xs.rows),
                        paper::figure("point_rmse_cm", name), "", Xs.rows, split_name});
        if (where > 0)
          rows.push_back({"localization", name, "rmse_l_cm_surface_samples",
                          100.0 * std::sqrt(sum_where / where), std::nullopt, "", where,
                          split_name});
      }
      // The surface localizer on the same samples, where it makes an estimate (beside it the
      // paper's analytical 5.37 cm).
      double sum = 0.0;
      long count = 0;
      for (int i : s_rows) {
        const double s_est = view.surface_s[static_cast<size_t>(i)];
        if (!std::isfinite(s_est)) continue;
        const double e = (s_est - test.truth[static_cast<size_t>(i)].s) * L;
        sum += e * e;
        ++count;
      }
      if (count > 0)
        rows.push_back({"localization", "surface", "rmse_l_cm", 100.0 * std::sqrt(sum / count),
                        paper::figure("point_rmse_cm", "analytical"), "", count, split_name});
    }
  }

  const RobotModel& model_;
  const std::string& models_dir_;
  const std::function<void(const std::string&)>& progress_;
  json meta_;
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

}  // namespace proprio
