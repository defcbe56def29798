#include "train/learn/training_data.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>

#include "core/util/split.h"
#include "learned/features.h"
#include "proprio/core/error.h"
#include "proprio/core/monitor.h"
#include "proprio/core/parallel.h"
#include "proprio/core/skeleton.h"
#include "proprio/learned/learned.h"
#include "proprio/train/evaluation.h"

namespace proprio::learn {
namespace fs = std::filesystem;

// 0 train, 1 validation, 2 test: by trajectory of a recording, never by frame.
int splitOf(const std::string& recording, long long traj, const LearningOptions& o) {
  const double u = split::unitOf(recording, traj, o.seed);
  return u < o.train_share ? 0 : u < o.train_share + o.validation_share ? 1 : 2;
}

Prepared prepare(const RobotModel& model, const std::string& dir, const LearningOptions& o) {
  Prepared p{Recording::load(dir), {}, {}, {}, {}, {}};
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
  EventTorqueOptions torque;  // the rise as `proprio localize` measures it by default
  torque.rise.observer_gain = observerLagGain(oo.monitor);
  p.rise_s = eventRises(p.rec, p.det, th, torque);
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

void gather(const std::vector<Prepared>& data, int split, std::size_t limit, const Keep& keep,
            const Label& label, cv::Mat& X, cv::Mat& y, cv::Mat Prepared::*features) {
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

size_t indexAt(const std::vector<Sample>& samples, double t) { return sampleIndexAt(samples, t); }

SplitView splitView(const std::vector<Prepared>& data, int split, const RobotModel* surface) {
  SplitView v;
  v.rec.meta = data.front().rec.meta;
  v.rec.meta.scenario = split == 2 ? "test split" : split == 1 ? "validation split" : "train split";
  double offset = 0.0, seconds = 0.0;
  for (const auto& p : data) {
    // Each sample stands for the recording's mean period, from its own times (recordings of
    // other rates, or a meta.json rate_hz the samples do not keep, count by what they hold).
    const size_t n = p.rec.samples.size();
    const double period =
        n > 1 ? p.rec.duration() / static_cast<double>(n - 1) : 1.0 / p.rec.meta.rate_hz;
    std::unique_ptr<SurfaceLocalizer> loc;
    if (surface) {
      LocalizerOptions lo;
      lo.noise.joint_nm = quietTorqueRms(p.rec, p.det);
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
      seconds += period;
    }
    offset += p.rec.samples.back().t + 10.0;
  }
  v.hours = seconds / 3600.0;
  return v;
}

// Per-frame decisions into events, as the threshold detector makes them (a 1-channel detector
// on the 0/1 stream: minimum duration, release hold); `state` gets the online event state.
std::vector<Event> frameEvents(const Recording& rec, const std::vector<char>& frame,
                               std::vector<char>& state) {
  ThresholdDetector det(voteDetectorOptions(LearnedOptions{}));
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

EventSet eventSet(const std::vector<Prepared>& data, double horizon, const RobotModel& model) {
  const int dof = model.dof();
  const JointVector& thresholds = model.defaults().thresholds;
  SurfaceLocalizer fits(model, learn::linkFitOptions());
  EventSet out;
  for (const auto& p : data) {
    // The localization issue's surface method beside the forests, with the recording's noise.
    LocalizerOptions lo;
    lo.noise.joint_nm = quietTorqueRms(p.rec, p.det);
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
    for (size_t k = 0; k < p.det.events.size(); ++k) {
      const Event& e = p.det.events[k];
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
      out.rise_s.push_back(p.rise_s[k]);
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

}  // namespace proprio::learn
