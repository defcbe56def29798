// What the commands share: option groups, checks, progress, outputs.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common.h"
#include "proprio/core/atomic_file.h"
#include "proprio/core/calibration.h"
#include "proprio/core/error.h"
#include "proprio/core/model_fit.h"
#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/core/results.h"
#include "proprio/core/robot_model.h"
#include "proprio/sim/synthetic.h"
#include "proprio/train/evaluation.h"
#include "proprio/train/learning.h"
#include "proprio/train/paper.h"
#include "proprio/train/report.h"

#include <CLI/CLI.hpp>

namespace proprio::cli {
namespace fs = std::filesystem;

// Paper figures for the rows we reproduce (proprio/train/paper.h).
const double kPaperThresholdAccuracy = *paper::figure("detection", "threshold");

const double kPaperThresholdIsolation = *paper::figure("isolation", "threshold");

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// The filters' cut-offs must lie below the Nyquist frequency of the data they filter.
void checkCutoffs(const CommonDetectOptions& c, double rate_hz) {
  const double nyquist = 0.5 * rate_hz;
  auto below = [&](const char* option, double hz) {
    if (!(hz < nyquist))
      throw Error(std::string(option) + " " + fmt("%g", hz) + " Hz: not below the Nyquist " +
                  "frequency " + fmt("%g", nyquist) + " Hz of data sampled at " +
                  fmt("%g", rate_hz) + " Hz");
  };
  below("--acc-cutoff", c.acceleration_cutoff_hz);
  below("--vel-cutoff", c.velocity_cutoff_hz);
}

// A recording of duration × rate samples is held in memory: at most this many.
constexpr double kMaxGeneratedSamples = 1e7;

void checkSampleCount(double duration_s, double rate_hz) {
  const double n = duration_s * rate_hz;
  if (n > kMaxGeneratedSamples)
    throw Error("--duration " + fmt("%g", duration_s) + " s at --rate " + fmt("%g", rate_hz) +
                " Hz is " + fmt("%.3g", n) + " samples; at most 1e7 in one recording");
}

// Per-joint values from a flag (empty stays empty: the default); throws naming the flag when
// their count is not the robot's dof.
JointVector jointValues(const RobotModel& model, const std::vector<double>& v, const char* flag) {
  JointVector out;
  if (v.empty()) return out;
  if (static_cast<int>(v.size()) != model.dof())
    throw Error(std::string(flag) + ": " + std::to_string(v.size()) + " values given, robot '" +
                model.name() + "' has " + std::to_string(model.dof()) + " joints");
  out.resize(model.dof());
  for (int j = 0; j < model.dof(); ++j) out[j] = v[static_cast<size_t>(j)];
  return out;
}

OfflineOptions makeOptions(const RobotModel& model, const CommonDetectOptions& c, double rate_hz) {
  checkCutoffs(c, rate_hz);
  OfflineOptions o;
  o.monitor.estimator = parseEstimatorKind(c.estimator);
  o.monitor.estimator_options.observer_gain = c.observer_gain;
  o.monitor.estimator_options.acceleration_cutoff_hz = c.acceleration_cutoff_hz;
  o.monitor.estimator_options.velocity_cutoff_hz = c.velocity_cutoff_hz;
  auto& d = o.monitor.detector;
  d.thresholds = jointValues(model, c.thresholds, "--thresholds");
  d.collision_thresholds = jointValues(model, c.collision_thresholds, "--collision-thresholds");
  d.collision_ratio = c.collision_ratio;
  d.release_ratio = c.release_ratio;
  d.min_duration_s = c.min_duration_s;
  d.announce_evidence_s = c.announce_evidence_s;
  d.release_hold_s = c.release_hold_s;
  d.continuous_after_s = c.continuous_after_s;
  if (c.adaptive != "auto") d.adaptive.enabled = c.adaptive == "on";
  d.adaptive.multiple = c.adaptive_multiple;
  d.adaptive.floor_fraction = c.adaptive_floor_fraction;
  d.adaptive.warmup_s = c.adaptive_warmup_s;
  d.adaptive.speed_factor = c.adaptive_speed_factor;
  if (!c.calibration.empty()) o.monitor.calibration = Calibration::load(c.calibration, model);
  return o;
}

Progress::Progress(std::string label)
    : label_(std::move(label)), tty_(::isatty(STDERR_FILENO) != 0) {}

Progress::~Progress() { done(); }

std::function<void(double)> Progress::callback() {
  if (!tty_) return {};
  return [this](double f) {
    const int pct = static_cast<int>(100.0 * f);
    if (pct == last_) return;
    last_ = pct;
    std::cerr << "\r" << label_ << " " << pct << "%" << std::flush;
    shown_ = true;
  };
}

void Progress::done() {
  if (shown_) std::cerr << "\r" << std::string(label_.size() + 6, ' ') << "\r" << std::flush;
  shown_ = false;
}

Recording loadWithProgress(const std::string& dir) {
  Progress p("loading " + dir);
  return Recording::load(dir, p.callback());
}

OfflineResult runWithProgress(const RobotModel& model, const Recording& rec,
                              const OfflineOptions& o, const std::string& label) {
  Progress p(label);
  return runOffline(model, rec, o, {}, p.callback());
}

// The HTML report of `parts` to `path` (atomically); its path and size to `os`.
void writeReport(const std::string& path, const std::vector<ReportRecording>& parts,
                 const ReportOptions& options, std::ostream& os) {
  Progress p("report");
  const std::string html = makeReport(parts, options);
  p.done();
  writeFileAtomically(path, html);
  os << "report: wrote " << path << " (" << parts.size() << " recording"
     << (parts.size() == 1 ? "" : "s") << ", " << fmt("%.0f", html.size() / 1024.0)
     << " KiB; open it in a browser, it needs no network)\n";
}

void printMetrics(std::ostream& os, const DetectionMetrics& m, bool with_link) {
  os << "  ground truth: " << m.truth_events << " contact events\n"
     << "  found " << m.detected_truth_events << ", missed " << m.missed_events << " (event recall "
     << fmt("%.3f", m.event_recall) << ")\n";
  if (m.detectable_events >= 0)
    os << "  events whose true J^T F exceeds a threshold: " << m.detectable_events
       << ", recall over them " << fmt("%.3f", m.detectable_recall) << "\n";
  os << "  false alarms: " << m.false_alarms << " (" << fmt("%.1f", m.false_alarms_per_hour)
     << " per hour)\n"
     << "  detection delay: median " << fmt("%.1f", m.delay_ms_median) << " ms, 95th percentile "
     << fmt("%.1f", m.delay_ms_p95) << " ms\n"
     << (m.hard_observable_events > 0
             ? "  hard observable events (true J^T F over " + fmt("%.1f", kObservableRatio) +
                   " x a threshold): " + std::to_string(m.hard_observable_events) + ", recall " +
                   fmt("%.3f", m.hard_observable_recall) + ", delay median " +
                   fmt("%.1f", m.hard_delay_ms_median) + " ms, 95th percentile " +
                   fmt("%.1f", m.hard_delay_ms_p95) +
                   " ms (the true torque's first crossing: " + fmt("%.1f", m.hard_bound_ms_median) +
                   " / " + fmt("%.1f", m.hard_bound_ms_p95) + " ms)\n"
             : std::string())
     << "  frame accuracy: " << fmt("%.4f", m.frame_accuracy) << " of the event state over "
     << m.frames << " samples\n";
  if (with_link)
    os << "  threshold link isolation: " << fmt("%.3f", m.link_accuracy) << " of "
       << m.link_evaluated << " detected events\n";
}

std::vector<ResultRow> metricRows(const DetectionMetrics& m, double frame_rule_accuracy,
                                  const std::string& method, const std::string& scenario,
                                  bool labelled, double us) {
  std::vector<ResultRow> rows;
  auto add = [&](const char* task, const char* metric, double v, std::optional<double> paper,
                 long n) {
    ResultRow r{task, method, metric, v, paper, scenario, n, ""};
    rows.push_back(r);
  };
  if (labelled) {
    add("detection", "event_recall", m.event_recall, std::nullopt, m.truth_events);
    add("detection", "missed_events", m.missed_events, std::nullopt, m.truth_events);
    if (m.detectable_events >= 0)
      add("detection", "event_recall_detectable", m.detectable_recall, std::nullopt,
          m.detectable_events);
    add("detection", "false_alarms_per_hour", m.false_alarms_per_hour, std::nullopt,
        m.detected_events);
    add("detection", "delay_ms_median", m.delay_ms_median, std::nullopt, m.detected_truth_events);
    add("detection", "delay_ms_p95", m.delay_ms_p95, std::nullopt, m.detected_truth_events);
    if (m.hard_observable_events > 0) {
      const auto found = static_cast<long>(m.hard_delays_ms.size());
      const long all = m.hard_observable_events;
      add("detection", "event_recall_hard_observable", m.hard_observable_recall, std::nullopt, all);
      add("detection", "delay_ms_median_hard", m.hard_delay_ms_median, std::nullopt, found);
      add("detection", "delay_ms_p95_hard", m.hard_delay_ms_p95, std::nullopt, found);
      add("detection", "bound_delay_ms_median_hard", m.hard_bound_ms_median, std::nullopt, all);
      add("detection", "bound_delay_ms_p95_hard", m.hard_bound_ms_p95, std::nullopt, all);
    }
    // The paper's per-frame rule (any |tau_ext,i| > th_i at that frame), and the event state
    // (with hysteresis, minimum duration and release hold) that the events come from.
    add("detection", "accuracy", frame_rule_accuracy, kPaperThresholdAccuracy, m.frames);
    add("detection", "accuracy_event_state", m.frame_accuracy, std::nullopt, m.frames);
    add("isolation", "link_accuracy", m.link_accuracy, kPaperThresholdIsolation, m.link_evaluated);
  }
  add("timing", "us_per_sample", us, std::nullopt, m.frames);
  return rows;
}

RobotModel loadRobot(const std::string& name_or_path) {
  RobotModel model = RobotModel::load(name_or_path);
  static std::mutex mutex;
  static std::set<std::string> said;
  std::lock_guard<std::mutex> lock(mutex);
  if (!model.notes().empty() && said.insert(model.path()).second)
    for (const auto& note : model.notes()) std::cerr << model.path() << ": " << note << "\n";
  return model;
}

// The recording's robot (or the override), checked against the recording's joint count.
RobotModel robotFor(const std::string& dir, const Recording& rec,
                    const std::string& override_robot) {
  const std::string robot =
      override_robot.empty() ? Recording::resolveRobot(dir, rec.meta.robot) : override_robot;
  RobotModel model = loadRobot(robot);
  if (model.dof() != rec.meta.joints)
    throw Error((fs::path(dir) / "meta.json").string() +
                ": joints = " + std::to_string(rec.meta.joints) + " but robot '" + robot +
                "' has " + std::to_string(model.dof()) + " joints");
  return model;
}

void checkEstimatorInputs(const std::string& dir, const Recording& rec,
                          const OfflineOptions& options) {
  if (options.monitor.estimator != EstimatorKind::kRobot) return;
  for (const auto& s : rec.samples)
    if (s.has_tau_ext_robot) return;
  throw Error(
      (fs::path(dir) / "samples.csv").string() +
      ": --estimator robot needs the tau_ext_robot columns, which this recording does not fill");
}

void warnIfModelMisfits(const std::string& dir, const Recording& rec, const RobotModel& model,
                        const MonitorOptions& options) {
  const ModelFit fit = checkModelFit(model, rec.samples, options);
  if (!fit.fits) std::cerr << "warning: " << dir << ": " << fit.warning << "\n";
}

// Every recording of one command must be of the robot of the first (as thresholds requires).
void requireOneRobot(const std::vector<std::string>& dirs, const std::string& override_robot) {
  if (!override_robot.empty() || dirs.size() < 2) return;
  auto robot_of = [](const std::string& dir) {
    const std::string path = (fs::path(dir) / "meta.json").string();
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot open (is this a recording directory?)");
    std::stringstream text;
    text << in.rdbuf();
    const RecordingMeta m = RecordingMeta::fromJson(text.str(), path);
    return std::make_pair(Recording::resolveRobot(dir, m.robot), m.joints);
  };
  const auto first = robot_of(dirs.front());
  for (size_t i = 1; i < dirs.size(); ++i) {
    const auto r = robot_of(dirs[i]);
    if (r != first)
      throw Error((fs::path(dirs[i]) / "meta.json").string() + ": robot '" + r.first + "' (" +
                  std::to_string(r.second) + " joints) differs from the first recording's '" +
                  first.first + "' (" + std::to_string(first.second) + ")");
  }
}

SyntheticOptions syntheticOptions(const SequenceArgs& a) {
  SyntheticOptions so;
  so.duration_s = a.duration_s;
  so.rate_hz = a.rate_hz;
  so.seed = a.seed;
  so.with_velocity = !a.no_velocity;
  so.force_min_n = a.force_min;
  so.force_max_n = a.force_max;
  return so;
}

RobotModel learnRobot(const LearnArgs& a) {
  if (!a.robot.empty()) return loadRobot(a.robot);
  const std::string dir = a.data.front();
  const Recording first = Recording::load(dir);  // validates; the robot comes from its meta
  return loadRobot(Recording::resolveRobot(dir, first.meta.robot));
}

void say(const std::string& message) { std::cerr << message << "\n"; }

// The per-sample models a set may hold that this one lacks: evaluate skips them (the shipped
// set holds the best of each task only), and says so.
void noteAbsentModels(const std::string& dir) {
  std::string absent;
  std::vector<std::string> names = detectionLearners();
  for (const char* n :
       {"iso_dtree", "iso_knn", "iso_mlp", "iso_rf", "point_nn1", "point_nn2", "point_rf"})
    names.push_back(n);
  for (const std::string& n : names)
    if (!fs::exists(fs::path(dir) / (n + ".yml")) && !fs::exists(fs::path(dir) / (n + ".yml.gz")))
      absent += (absent.empty() ? "" : ", ") + n;
  if (!absent.empty()) std::cerr << "evaluate: " << dir << " holds no " << absent << " (skipped)\n";
}

void addDetectorOptions(CLI::App* app, CommonDetectOptions& o) {
  app->add_option("--estimator", o.estimator,
                  "External torque estimator: momentum (generalized-momentum observer), direct "
                  "(paper eq. 1-3 with filtered q''), robot (the recording's tau_ext_robot)")
      ->check(CLI::IsMember({"momentum", "direct", "robot"}))
      ->capture_default_str();
  app->add_option("--thresholds", o.thresholds,
                  "Per-joint thresholds on |tau_ext|, N*m, comma-separated (default: the robot's)")
      ->delimiter(',');
  app->add_option("--collision-ratio", o.collision_ratio,
                  "Two levels: an event is a contact until some |tau_ext,i| exceeds this multiple "
                  "of its threshold, then a collision (what a reaction answers); 1: one level")
      ->capture_default_str();
  app->add_option("--collision-thresholds", o.collision_thresholds,
                  "Two levels: the collision level per joint, N*m, comma-separated (instead of "
                  "--collision-ratio)")
      ->delimiter(',');
  app->add_option("--release-ratio", o.release_ratio,
                  "Hysteresis: an event ends when every |tau_ext,i| < ratio*th_i")
      ->capture_default_str();
  app->add_option("--min-duration", o.min_duration_s,
                  "Seconds over threshold before an event is announced")
      ->capture_default_str();
  app->add_option("--announce-evidence", o.announce_evidence_s,
                  "Or sooner, once the integral of (max_i |tau_ext,i|/th_i - 1) over the stretch "
                  "reaches this (s; 0: off)")
      ->capture_default_str();
  app->add_option("--release-hold", o.release_hold_s,
                  "Seconds below the release level before an event ends")
      ->capture_default_str();
  app->add_option("--continuous-after", o.continuous_after_s,
                  "Events longer than this (s) are 'continuous', shorter 'single'")
      ->capture_default_str();
  app->add_option("--observer-gain", o.observer_gain, "Momentum observer gain K_O, 1/s")
      ->capture_default_str();
  app->add_option("--acc-cutoff", o.acceleration_cutoff_hz,
                  "Direct estimator: cut-off of the filtered q'' (Hz)")
      ->capture_default_str();
  app->add_option(
         "--vel-cutoff", o.velocity_cutoff_hz,
         "Cut-off of the filtered difference giving q' from q when a recording has no dq (Hz)")
      ->capture_default_str();
  app->add_option("--calibration", o.calibration,
                  "Model-error calibration to apply to the estimate (a file from proprio "
                  "calibrate, fitted for this robot and estimator)");
  app->add_option("--adaptive", o.adaptive,
                  "Thresholds from the estimate's own noise on its quiet samples, learned while "
                  "running (on), the fixed ones (off), or the robot's default (auto: the Panda "
                  "on, the iiwa 14 off); --thresholds then serve until they are learned")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  app->add_option("--adaptive-multiple", o.adaptive_multiple,
                  "Adaptive thresholds: this multiple of each joint's robust noise sigma")
      ->capture_default_str();
  app->add_option("--adaptive-floor", o.adaptive_floor_fraction,
                  "Adaptive thresholds: no threshold below this fraction of the joint's torque "
                  "limit")
      ->capture_default_str();
  app->add_option("--adaptive-warmup", o.adaptive_warmup_s,
                  "Adaptive thresholds: seconds of quiet samples before they replace the fixed "
                  "ones (and after the arm moved faster than they were learned at)")
      ->capture_default_str();
  app->add_option("--adaptive-speed-factor", o.adaptive_speed_factor,
                  "Adaptive thresholds: once the arm moves faster than this many times the "
                  "fastest speed they were learned at, they warm up again (0: never)")
      ->capture_default_str();
}

void addSequenceOptions(CLI::App* app, SequenceArgs& o, bool with_forces) {
  app->add_option("--robot", o.robot, "Robot model: built-in name or .xml/.urdf path")
      ->capture_default_str();
  app->add_option("--duration", o.duration_s, "Seconds of motion")->capture_default_str();
  app->add_option("--rate", o.rate_hz, "Sample rate, Hz")->capture_default_str();
  app->add_option("--seed", o.seed, "Random seed (the same seed gives the same sequence)")
      ->capture_default_str();
  if (with_forces) {
    app->add_option("--force-min", o.force_min, "Smallest push, N")->capture_default_str();
    app->add_option("--force-max", o.force_max, "Largest push, N")->capture_default_str();
  }
  app->add_flag("--no-velocity", o.no_velocity,
                "Leave dq empty (velocity then comes from filtered differences of q)");
}

}  // namespace proprio::cli
