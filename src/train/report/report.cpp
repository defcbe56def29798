#include "proprio/train/report.h"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>

#include "core/model/geometry.h"
#include "proprio/core/dynamics.h"
#include "proprio/core/error.h"
#include "proprio/learned/learned.h"
#include "proprio/pipeline/analysis.h"
#include "proprio/train/paper.h"
#include "train/eval/stats.h"
#include "train/report/events_file.h"
#include "train/report/page.h"

namespace proprio {

namespace {

using nlohmann::json;

// Numbers rounded for the page: enough for a plot, short in the file.
double rounded(double v, double step) {
  return std::isfinite(v) ? std::round(v / step) * step : 0.0;
}
json nullable(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json vec3(const Eigen::Vector3d& v) {
  return json::array({rounded(v.x(), 1e-4), rounded(v.y(), 1e-4), rounded(v.z(), 1e-4)});
}

// ---- the time series -------------------------------------------------------------------

// τ_ext per joint over the recording, at most about max_points points per joint: each stretch
// of samples gives its first and last time, with the joint's extremes in the order they came.
json decimatedTrace(const Recording& rec, const std::vector<JointVector>& tau, int dof,
                    int max_points) {
  const size_t n = rec.samples.size();
  const size_t buckets = std::max<size_t>(1, static_cast<size_t>(max_points) / 2);
  const size_t per = std::max<size_t>(1, (n + buckets - 1) / buckets);
  json t = json::array(), joints = json::array();
  std::vector<json> series(static_cast<size_t>(dof), json::array());
  for (size_t b = 0; b < n; b += per) {
    const size_t e = std::min(n, b + per);
    const bool two = e - b > 1;
    t.push_back(rounded(rec.samples[b].t, 1e-4));
    if (two) t.push_back(rounded(rec.samples[e - 1].t, 1e-4));
    for (int j = 0; j < dof; ++j) {
      size_t lo = b, hi = b;
      for (size_t i = b; i < e; ++i) {
        if (tau[i][j] < tau[lo][j]) lo = i;
        if (tau[i][j] > tau[hi][j]) hi = i;
      }
      const size_t first = std::min(lo, hi), second = std::max(lo, hi);
      series[static_cast<size_t>(j)].push_back(rounded(tau[first][j], 1e-4));
      if (two) series[static_cast<size_t>(j)].push_back(rounded(tau[second][j], 1e-4));
    }
  }
  for (auto& s : series) joints.push_back(std::move(s));
  return {{"t", t}, {"tau", joints}};
}

// The band the detector compared τ_ext with, per joint: offset ± threshold, as steps (a point
// where either bound moved by more than 1 % of the threshold since the last one).
json thresholdBands(const Recording& rec, const std::vector<JointVector>& th,
                    const std::vector<JointVector>& offset, int dof) {
  json joints = json::array();
  for (int j = 0; j < dof; ++j) {
    json steps = json::array();
    double last_lo = NAN, last_hi = NAN;
    for (size_t i = 0; i < th.size(); ++i) {
      const double mu = offset.empty() ? 0.0 : offset[i][j];
      const double lo = mu - th[i][j], hi = mu + th[i][j];
      const double tol = 0.01 * th[i][j];
      const bool last = i + 1 == th.size();
      if (std::isnan(last_lo) || std::abs(lo - last_lo) > tol || std::abs(hi - last_hi) > tol ||
          last) {
        steps.push_back({rounded(rec.samples[i].t, 1e-4), rounded(lo, 1e-4), rounded(hi, 1e-4)});
        last_lo = lo;
        last_hi = hi;
      }
    }
    joints.push_back(std::move(steps));
  }
  return joints;
}

// ---- ground truth ----------------------------------------------------------------------

struct TruthEvent {
  int id = 0;
  double t_start = 0.0, t_end = 0.0;
  size_t peak = 0;  // the sample of its largest force
  double peak_force = 0.0;
  const TruthSample* label = nullptr;
};

std::vector<TruthEvent> truthEvents(const Recording& rec) {
  std::map<int, TruthEvent> by_id;
  for (size_t i = 0; i < rec.truth.size(); ++i) {
    const TruthSample& ts = rec.truth[i];
    if (!ts.contact || ts.event <= 0) continue;
    auto [it, fresh] = by_id.try_emplace(ts.event);
    TruthEvent& e = it->second;
    if (fresh) {
      e.id = ts.event;
      e.t_start = rec.samples[i].t;
      e.label = &ts;
    }
    e.t_end = rec.samples[i].t;
    const double f = ts.has_force ? ts.force.norm() : 0.0;
    if (fresh || f > e.peak_force) {
      e.peak_force = f;
      e.peak = i;
    }
  }
  std::vector<TruthEvent> out;
  for (auto& [id, e] : by_id) out.push_back(e);
  std::sort(out.begin(), out.end(),
            [](const TruthEvent& a, const TruthEvent& b) { return a.t_start < b.t_start; });
  return out;
}

json truthJson(const std::vector<TruthEvent>& events) {
  json out = json::array();
  for (const TruthEvent& e : events)
    out.push_back({{"id", e.id},
                   {"t_start", rounded(e.t_start, 1e-4)},
                   {"t_end", rounded(e.t_end, 1e-4)},
                   {"link", e.label->link},
                   {"force_n", rounded(e.peak_force, 0.1)},
                   {"hardness", e.label->hardness},
                   {"motion", e.label->motion},
                   {"intent", e.label->intent}});
  return out;
}

// The true event a detected one found: the earliest whose span meets [t_start − tol, t_end + tol].
const TruthEvent* matchTruth(const std::vector<TruthEvent>& truth, double t_start, double t_end) {
  constexpr double kTolerance = DetectionEvaluationOptions{}.match_tolerance_s;
  for (const TruthEvent& e : truth)
    if (e.t_end >= t_start - kTolerance && e.t_start <= t_end + kTolerance) return &e;
  return nullptr;
}

size_t sampleAt(const Recording& rec, double t) {
  const auto it = std::lower_bound(rec.samples.begin(), rec.samples.end(), t - 1e-9,
                                   [](const Sample& s, double v) { return s.t < v; });
  return std::min<size_t>(static_cast<size_t>(it - rec.samples.begin()), rec.samples.size() - 1);
}

// ---- the 3-D scene ---------------------------------------------------------------------

// The arm's capsules and skeleton at q, in the base frame: what the event's view draws.
class SceneMaker {
 public:
  explicit SceneMaker(const RobotModel& model)
      : model_(model), dyn_(model), capsules_(sim::robotCapsules(model)) {
    const mjModel* m = model.mj();
    const int b = model.baseBody();
    base_p_ = Eigen::Vector3d(m->body_pos + 3 * b);
    base_R_ = Eigen::Quaterniond(m->body_quat[4 * b], m->body_quat[4 * b + 1],
                                 m->body_quat[4 * b + 2], m->body_quat[4 * b + 3])
                  .toRotationMatrix();
  }
  json at(const JointVector& q) {
    dyn_.updateKinematics(q);
    json caps = json::array();
    for (const sim::Capsule& c : capsules_) {
      const Eigen::Matrix3d R = c.link == 0 ? base_R_ : dyn_.linkRotation(c.link);
      const Eigen::Vector3d p = c.link == 0 ? base_p_ : dyn_.linkPosition(c.link);
      const Eigen::Vector3d a = p + R * c.a_L, b = p + R * c.b_L;
      caps.push_back({rounded(a.x(), 1e-4), rounded(a.y(), 1e-4), rounded(a.z(), 1e-4),
                      rounded(b.x(), 1e-4), rounded(b.y(), 1e-4), rounded(b.z(), 1e-4),
                      rounded(c.radius, 1e-4), c.link});
    }
    json skeleton = json::array({vec3(dyn_.baseOrigin())});
    for (int k = 1; k <= model_.dof(); ++k) skeleton.push_back(vec3(dyn_.jointOrigin(k)));
    skeleton.push_back(vec3(dyn_.flange()));
    return {{"capsules", caps}, {"skeleton", skeleton}};
  }

 private:
  const RobotModel& model_;
  Dynamics dyn_;
  std::vector<sim::Capsule> capsules_;
  Eigen::Vector3d base_p_;
  Eigen::Matrix3d base_R_;
};

// ---- learned classes -------------------------------------------------------------------

struct Classified {
  double t_start = 0.0;
  int link = 0;
  std::string hardness, motion, intent;
};

// The set's classes of each event its own monitor (its estimator, its calibration) saw.
std::vector<Classified> learnedClasses(const RobotModel& model, const Recording& rec,
                                       const std::string& dir) {
  LearnedModels learned(model, dir);
  MonitorOptions mo;
  mo.estimator = parseEstimatorKind(learned.estimator());
  mo.calibration = learned.calibration();
  CollisionMonitor monitor(model, mo);
  std::map<int, double> started;
  std::vector<Classified> out;
  for (const Sample& s : rec.samples) {
    const MonitorOutput& m = monitor.update(s);
    if (m.detection.transition == Transition::kStarted) started[m.event->id] = m.event->t_start;
    const LearnedOutput& l = learned.update(s, m);
    if (!l.classified) continue;
    out.push_back({started[l.classified_event], l.link, l.hardness ? l.hardness : "",
                   l.motion ? l.motion : "", l.intent ? l.intent : ""});
  }
  return out;
}

const Classified* classesFor(const std::vector<Classified>& classes, double t_start, double t_end) {
  for (const Classified& c : classes)
    if (c.t_start >= t_start - 0.05 && c.t_start <= t_end) return &c;
  return nullptr;
}

// ---- one recording ---------------------------------------------------------------------

struct Analysis {
  json page;  // the recording's part of the page
  DetectionMetrics detection;
  long frames = 0, frames_right = 0;
  LocalizationRun localization;
  // Per class (hardness, motion, intent): [true][predicted] over matched events, 0/1 by
  // kClassNames.
  std::map<std::string, std::array<std::array<int, 2>, 2>> class_confusion;
};

const std::map<std::string, std::array<const char*, 2>>& classNames() {
  static const std::map<std::string, std::array<const char*, 2>> kNames = {
      {"hardness", {"soft", "hard"}},
      {"motion", {"static", "dynamic"}},
      {"intent", {"accidental", "intended"}}};
  return kNames;
}

int classIndex(const std::string& cls, const std::string& value) {
  const auto& n = classNames().at(cls);
  return value == n[0] ? 0 : value == n[1] ? 1 : -1;
}

json estimateJson(const ContactEstimate& e, int dof) {
  if (!e.valid) return nullptr;
  json alternatives = json::array();
  for (const ContactCandidate& c : e.alternatives)
    alternatives.push_back(
        {{"link", c.link}, {"point", vec3(c.point)}, {"residual", rounded(c.residual, 1e-4)}});
  json p = json::array();
  for (int k = 0; k < dof; ++k)
    p.push_back(rounded(e.link_probability[static_cast<size_t>(k)], 1e-4));
  std::array<int, kMaxDof> set{};
  const int set_size = linkSet(e, dof, set);
  json contacts = json::array();
  for (int k = 0; k < e.n_contacts && k < kMaxContacts; ++k) {
    const ContactPart& c = e.contacts[static_cast<size_t>(k)];
    contacts.push_back({{"id", c.id},
                        {"link", c.link},
                        {"point", c.point.allFinite() ? vec3(c.point) : json(nullptr)},
                        {"force", c.force.allFinite() ? vec3(c.force) : json(nullptr)},
                        {"t_start", nullable(rounded(c.t_start, 1e-4))},
                        {"t_peak", nullable(rounded(c.t_peak, 1e-4))}});
  }
  return {{"link", e.link},
          {"contacts", contacts},
          {"separable", e.separable},
          {"point", vec3(e.point)},
          {"force", vec3(e.force)},
          {"s", rounded(e.s, 1e-4)},
          {"ambiguous", e.ambiguous},
          {"alternatives", alternatives},
          {"link_probabilities", p},
          {"link_set", std::vector<int>(set.begin(), set.begin() + set_size)},
          {"t", nullable(e.t)},
          {"rise_s", nullable(rounded(e.rise_s, 1e-4))}};
}

// The samples' per-sample outputs the page needs, from a StreamRun of the recording.
struct Detected {
  OfflineResult result;
  std::vector<JointVector> thresholds, offset;
};

Detected detect(const RobotModel& model, const Recording& rec, OfflineOptions options) {
  options.keep_tau_ext = true;
  StreamRun run(model, options);
  Detected d;
  d.thresholds.reserve(rec.samples.size());
  for (const Sample& s : rec.samples) {
    const MonitorOutput& out = run.step(s);
    d.thresholds.push_back(*out.thresholds);
    if (out.offset) d.offset.push_back(*out.offset);
  }
  d.result = run.finish();
  if (d.offset.size() != d.thresholds.size()) d.offset.clear();
  return d;
}

// A detected event's page entry: its times and link, its estimate and classes, the truth it
// found and the arm at its torque peak.
json eventEntry(const Event& e, const ContactEstimate* est, const Classified* cls,
                const TruthEvent* truth, const Recording& rec, SceneMaker& scene, int dof,
                double continuous_after_s) {
  const double t_end = e.ongoing() ? rec.samples.back().t : e.t_end;
  const double t_view = est && est->valid && std::isfinite(est->t) ? est->t : e.t_peak;
  const size_t at = sampleAt(rec, t_view);
  json j = {{"id", e.id},
            {"t_start", rounded(e.t_start, 1e-4)},
            {"t_end", e.ongoing() ? json(nullptr) : json(rounded(e.t_end, 1e-4))},
            {"t_detect", rounded(e.t_detect, 1e-4)},
            {"t_view", rounded(rec.samples[at].t, 1e-4)},
            {"link", e.link},
            {"peak_ratio", rounded(e.peak_ratio, 1e-3)},
            {"duration", e.duration(t_end) > continuous_after_s ? "continuous" : "single"},
            {"estimate", est ? estimateJson(*est, dof) : json(nullptr)},
            {"scene", scene.at(rec.samples[at].q)}};
  if (cls)
    j["classes"] = {{"link", cls->link},
                    {"hardness", cls->hardness},
                    {"motion", cls->motion},
                    {"intent", cls->intent}};
  if (truth) {
    const TruthSample& ts = rec.truth[at].contact ? rec.truth[at] : rec.truth[truth->peak];
    json further = json::array();
    for (const ContactLabel& c : ts.further)
      further.push_back({{"link", c.link}, {"point", vec3(c.point)}, {"force", vec3(c.force)}});
    j["truth"] = {{"event", truth->id},
                  {"further", further},
                  {"link", ts.link},
                  {"point", ts.has_point ? vec3(ts.point) : json(nullptr)},
                  {"force", ts.has_force ? vec3(ts.force) : json(nullptr)},
                  {"hardness", truth->label->hardness},
                  {"motion", truth->label->motion},
                  {"intent", truth->label->intent},
                  {"delay_ms", rounded(1000.0 * (e.t_detect - truth->t_start), 0.1)}};
  }
  return j;
}

void countClasses(Analysis& a, const Classified* cls, const TruthEvent* truth) {
  if (!cls || !truth) return;
  const std::pair<const char*, std::pair<std::string, std::string>> pairs[] = {
      {"hardness", {truth->label->hardness, cls->hardness}},
      {"motion", {truth->label->motion, cls->motion}},
      {"intent", {truth->label->intent, cls->intent}}};
  for (const auto& [name, tv] : pairs) {
    const int t = classIndex(name, tv.first), p = classIndex(name, tv.second);
    if (t < 0 || p < 0) continue;
    auto& cm = a.class_confusion.try_emplace(name).first->second;
    ++cm[static_cast<size_t>(t)][static_cast<size_t>(p)];
  }
}

// The learned set to classify with: the option's, the robot's shipped one, or none.
std::string modelSet(const RobotModel& model, const std::string& option) {
  if (option == "none") return "";
  return option.empty() ? LearnedModels::defaultDirectory(model) : option;
}

Analysis analyze(const ReportRecording& r, const ReportOptions& o,
                 const std::vector<report::FileEvent>* file_events) {
  const Recording& rec = *r.recording;
  const RobotModel& model = r.model;
  const int dof = model.dof();
  Analysis a;
  Detected det = detect(model, rec, o.offline);
  const JointVector th = withModelDefaults(model, o.offline.monitor.detector).thresholds;
  std::vector<Event> events = det.result.events;
  std::vector<ContactEstimate> estimates;
  if (file_events) {
    events.clear();
    for (const report::FileEvent& f : *file_events) {
      events.push_back(f.event);
      estimates.push_back(f.estimate);
    }
  } else {
    LocalizerOptions lo = o.localizer;
    const JointVector quiet = quietTorqueRms(rec, det.result, 0.3, 200, o.torque.baseline);
    if (lo.noise.joint_nm.size() == 0 && quiet.size() == dof) lo.noise.joint_nm = quiet;
    EventTorqueOptions torque = o.torque;
    torque.rise.observer_gain = observerLagGain(o.offline.monitor);
    if (o.method == LocalizationMethod::kSurface || o.method == LocalizationMethod::kPaper) {
      // As proprio localize: through the streaming pipeline, the recording's noise held.
      PipelineOptions po;
      po.monitor = o.offline.monitor;
      po.localizer.method = o.method;
      po.localizer.localizer = lo;
      po.localizer.average_s = torque.average_s;
      po.localizer.baseline = torque.baseline;
      po.localizer.rise = torque.rise;
      AnalysisOptions ao;
      ao.reset_gap_s = o.offline.reset_gap_s;
      ao.keep_tau_ext = true;
      const RecordingAnalysis r = analyzeRecording(model, rec, po, ao);
      a.localization = scoreEstimates(model, rec, static_cast<long>(r.events.size()), r.estimates,
                                      r.tau_ext, torque.rise);
      estimates = r.estimates;  // one per event (scoreEstimates keeps the valid ones)
    } else {
      a.localization = localizeEvents(model, rec, det.result, th, o.method, lo, torque);
      estimates = a.localization.estimates;
    }
  }
  const std::vector<TruthEvent> truth =
      rec.meta.labelled ? truthEvents(rec) : std::vector<TruthEvent>{};
  const std::string set = modelSet(model, o.models_dir);
  const std::vector<Classified> classes =
      set.empty() || file_events ? std::vector<Classified>{} : learnedClasses(model, rec, set);
  SceneMaker scene(model);
  json page_events = json::array();
  for (size_t i = 0; i < events.size(); ++i) {
    const Event& e = events[i];
    const double t_end = e.ongoing() ? rec.samples.back().t : e.t_end;
    const TruthEvent* t = matchTruth(truth, e.t_start, t_end);
    const Classified* c = file_events ? nullptr : classesFor(classes, e.t_start, t_end);
    Classified from_file;
    if (file_events && !(*file_events)[i].hardness.empty()) {
      const report::FileEvent& f = (*file_events)[i];
      from_file = {e.t_start, 0, f.hardness, f.motion, f.intent};
      c = &from_file;
    }
    countClasses(a, c, t);
    page_events.push_back(eventEntry(e, i < estimates.size() ? &estimates[i] : nullptr, c, t, rec,
                                     scene, dof, o.offline.monitor.detector.continuous_after_s));
  }
  // Detection against the truth: the events' own state per sample (from their spans when they
  // come from a file), the paper's per-frame rule from this run.
  std::vector<char> state = det.result.in_collision;
  if (file_events) {
    std::fill(state.begin(), state.end(), 0);
    for (const Event& e : events)
      for (size_t i = sampleAt(rec, e.t_start); i < rec.samples.size(); ++i) {
        if (!e.ongoing() && rec.samples[i].t >= e.t_end) break;
        state[i] = 1;
      }
  }
  if (rec.meta.labelled) {
    a.detection = evaluateDetection(rec, events, state, {}, truthTorqueRatio(model, rec, th));
    a.frames = static_cast<long>(rec.samples.size());
    for (size_t i = 0; i < rec.samples.size(); ++i)
      a.frames_right += (det.result.over_threshold[i] != 0) == rec.truth[i].contact;
  }
  a.page = {{"name", r.name},
            {"robot", model.name()},
            {"scenario", rec.meta.scenario},
            {"labelled", rec.meta.labelled},
            {"rate_hz", rec.meta.rate_hz},
            {"duration_s", rounded(rec.duration(), 1e-3)},
            {"samples", rec.samples.size()},
            {"joints", dof},
            {"estimator", toString(o.offline.monitor.estimator)},
            {"events_from", file_events ? o.events_file : std::string("detected here")},
            {"classes_from", set.empty() || file_events ? std::string() : set},
            {"trace", decimatedTrace(rec, det.result.tau_ext, dof, o.max_points)},
            {"bands", thresholdBands(rec, det.thresholds, det.offset, dof)},
            {"truth", truthJson(truth)},
            {"events", page_events}};
  return a;
}

// ---- summaries -------------------------------------------------------------------------

// One row of the summary tables over a group of recordings (a scenario, or all).
json summaryRow(const std::string& group, const std::vector<const Analysis*>& as, bool localized) {
  int truth = 0, found = 0, missed = 0, detected = 0, false_alarms = 0, link_eval = 0;
  double hours = 0.0, link_right = 0.0;
  long frames = 0, frames_right = 0;
  std::vector<double> delays;
  std::vector<LocalizationRun> runs;
  std::map<std::string, std::array<std::array<int, 2>, 2>> classes;
  for (const Analysis* a : as) {
    const DetectionMetrics& m = a->detection;
    truth += m.truth_events;
    found += m.detected_truth_events;
    missed += m.missed_events;
    detected += m.detected_events;
    false_alarms += m.false_alarms;
    hours += m.hours;
    link_eval += m.link_evaluated;
    link_right += m.link_accuracy * m.link_evaluated;
    frames += a->frames;
    frames_right += a->frames_right;
    delays.insert(delays.end(), m.delays_ms.begin(), m.delays_ms.end());
    runs.push_back(a->localization);
    for (const auto& [name, cm] : a->class_confusion) {
      auto& sum = classes.try_emplace(name).first->second;
      for (size_t t = 0; t < 2; ++t)
        for (size_t p = 0; p < 2; ++p) sum[t][p] += cm[t][p];
    }
  }
  json row = {
      {"group", group},
      {"recordings", as.size()},
      {"truth_events", truth},
      {"found", found},
      {"missed", missed},
      {"detected_events", detected},
      {"false_alarms", false_alarms},
      {"hours", hours},
      {"false_alarms_per_hour", hours > 0 ? json(false_alarms / hours) : json(nullptr)},
      {"recall", truth > 0 ? json(static_cast<double>(found) / truth) : json(nullptr)},
      {"delay_ms_median", nullable(stats::quantile(delays, 0.5))},
      {"delay_ms_p95", nullable(stats::quantile(delays, 0.95))},
      {"delays_ms", delays},
      {"frame_accuracy",
       frames > 0 ? json(static_cast<double>(frames_right) / frames) : json(nullptr)},
      {"threshold_link_accuracy", link_eval > 0 ? json(link_right / link_eval) : json(nullptr)},
      {"threshold_link_evaluated", link_eval}};
  if (localized) {
    const LocalizationRun all = combineRuns(runs);
    row["localization"] = {
        {"evaluated", all.evaluated},
        {"link_right", all.link_right},
        {"link_accuracy", all.evaluated ? json(all.link_accuracy) : json(nullptr)},
        {"rmse_point_cm", all.point_evaluated ? json(all.rmse_point_cm) : json(nullptr)},
        {"rmse_l_cm", all.point_evaluated ? json(all.rmse_l_cm) : json(nullptr)},
        {"force_rmse_n", all.point_evaluated ? json(all.force_rmse_n) : json(nullptr)},
        {"confusion", all.confusion}};
  }
  json cls = json::object();
  for (const auto& [name, cm] : classes) {
    const int n = cm[0][0] + cm[0][1] + cm[1][0] + cm[1][1];
    cls[name] = {
        {"labels", classNames().at(name)},
        {"confusion", cm},
        {"n", n},
        {"accuracy", n ? json(static_cast<double>(cm[0][0] + cm[1][1]) / n) : json(nullptr)}};
  }
  row["classes"] = cls;
  return row;
}

json paperTable() {
  json out = json::array();
  for (const paper::Figure& f : paper::figures())
    out.push_back(
        {{"table", f.table}, {"method", f.method}, {"value", f.value}, {"source", f.source}});
  return out;
}

std::string pageWith(const json& data) {
  std::string text = data.dump();
  // Inside <script>: no "</" may close it early.
  std::string safe;
  safe.reserve(text.size());
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') {
      safe += "<\\/";
      ++i;
    } else {
      safe += text[i];
    }
  }
  std::string page = report::pageTemplate();
  const std::string mark = "/*PROPRIO_REPORT_DATA*/null";
  const size_t at = page.find(mark);
  if (at == std::string::npos) throw Error("report: the page template has no data mark");
  return page.replace(at, mark.size(), safe);
}

}  // namespace

std::string makeReport(const std::vector<ReportRecording>& recordings, const ReportOptions& options,
                       const std::function<void(const std::string&)>& progress) {
  if (recordings.empty()) throw Error("report: no recording given");
  if (options.max_points < 2) throw Error("report: max_points must be at least 2");
  std::map<std::string, std::vector<report::FileEvent>> file_events;
  if (!options.events_file.empty()) {
    std::vector<std::string> names;
    for (const ReportRecording& r : recordings) names.push_back(r.name);
    file_events =
        report::readEventsFile(options.events_file, names, recordings.front().model.dof());
  }
  std::vector<Analysis> analyses;
  for (const ReportRecording& r : recordings) {
    if (!r.recording || r.recording->samples.empty())
      throw Error("report: " + r.name + " has no samples");
    if (progress) progress("report: analysing " + r.name);
    const auto it = file_events.find(r.name);
    const std::vector<report::FileEvent> none;
    analyses.push_back(analyze(r, options,
                               options.events_file.empty() ? nullptr
                               : it == file_events.end()   ? &none
                                                           : &it->second));
  }
  std::map<std::string, std::vector<const Analysis*>> by_scenario;
  std::vector<const Analysis*> labelled;
  for (size_t i = 0; i < analyses.size(); ++i) {
    if (!recordings[i].recording->meta.labelled) continue;
    labelled.push_back(&analyses[i]);
    const std::string& sc = recordings[i].recording->meta.scenario;
    by_scenario[sc.empty() ? "(no scenario)" : sc].push_back(&analyses[i]);
  }
  const bool localized = options.events_file.empty();
  json rows = json::array();
  if (by_scenario.size() > 1)
    for (const auto& [sc, as] : by_scenario) rows.push_back(summaryRow(sc, as, localized));
  if (!labelled.empty()) rows.push_back(summaryRow("all", labelled, localized));
  json page_recordings = json::array();
  for (Analysis& a : analyses) page_recordings.push_back(std::move(a.page));
  const json data = {{"title", options.title},
                     {"recordings", page_recordings},
                     {"summary", rows},
                     {"paper", paperTable()}};
  return pageWith(data);
}

}  // namespace proprio
