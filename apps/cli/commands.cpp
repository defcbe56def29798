#include "commands.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>

#include "proprio/atomic_file.h"
#include "proprio/calibration.h"
#include "proprio/dynamics.h"
#include "proprio/error.h"
#include "proprio/evaluation.h"
#include "proprio/event_localizer.h"
#include "proprio/events_json.h"
#include "proprio/learned.h"
#include "proprio/learning.h"
#include "proprio/monitor.h"
#include "proprio/offline.h"
#include "proprio/paper.h"
#include "proprio/parallel.h"
#include "proprio/reaction.h"
#include "proprio/report.h"
#include "proprio/robot_model.h"
#include "proprio/simulator.h"
#include "proprio/skeleton.h"
#include "proprio/synthetic.h"
#include "proprio/validate.h"

#include <nlohmann/json.hpp>

namespace proprio::cli {
namespace fs = std::filesystem;

namespace {

// Paper figures for the rows we reproduce (proprio/paper.h).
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
  d.release_hold_s = c.release_hold_s;
  d.continuous_after_s = c.continuous_after_s;
  if (c.adaptive != "auto") d.adaptive.enabled = c.adaptive == "on";
  d.adaptive.multiple = c.adaptive_multiple;
  d.adaptive.floor_fraction = c.adaptive_floor_fraction;
  if (!c.calibration.empty()) o.monitor.calibration = Calibration::load(c.calibration, model);
  return o;
}

// Progress on stderr, only when it is a terminal (pipes and logs stay clean).
class Progress {
 public:
  explicit Progress(std::string label)
      : label_(std::move(label)), tty_(::isatty(STDERR_FILENO) != 0) {}
  ~Progress() { done(); }
  std::function<void(double)> callback() {
    if (!tty_) return {};
    return [this](double f) {
      const int pct = static_cast<int>(100.0 * f);
      if (pct == last_) return;
      last_ = pct;
      std::cerr << "\r" << label_ << " " << pct << "%" << std::flush;
      shown_ = true;
    };
  }
  void done() {
    if (shown_) std::cerr << "\r" << std::string(label_.size() + 6, ' ') << "\r" << std::flush;
    shown_ = false;
  }

 private:
  std::string label_;
  bool tty_;
  bool shown_ = false;
  int last_ = -1;
};

Recording loadWithProgress(const std::string& dir) {
  Progress p("loading " + dir);
  return Recording::load(dir, p.callback());
}

OfflineResult runWithProgress(const RobotModel& model, const Recording& rec,
                              const OfflineOptions& o, const std::string& label) {
  Progress p(label);
  return runOffline(model, rec, o, {}, p.callback());
}

// Writes text to path through the one atomic writer (nothing half-written, links kept).
void writeAtomically(const std::string& path, const std::string& text) {
  writeFileAtomically(path, text);
}

// The HTML report of `parts` to `path` (atomically); its path and size to `os`.
void writeReport(const std::string& path, const std::vector<ReportRecording>& parts,
                 const ReportOptions& options, std::ostream& os) {
  Progress p("report");
  const std::string html = makeReport(parts, options);
  p.done();
  writeAtomically(path, html);
  os << "report: wrote " << path << " (" << parts.size() << " recording"
     << (parts.size() == 1 ? "" : "s") << ", " << fmt("%.0f", html.size() / 1024.0)
     << " KiB; open it in a browser, it needs no network)\n";
}

void printMetrics(std::ostream& os, const DetectionMetrics& m, bool with_link = true) {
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
    // The paper's per-frame rule (any |tau_ext,i| > th_i at that frame), and the event state
    // (with hysteresis, minimum duration and release hold) that the events come from.
    add("detection", "accuracy", frame_rule_accuracy, kPaperThresholdAccuracy, m.frames);
    add("detection", "accuracy_event_state", m.frame_accuracy, std::nullopt, m.frames);
    add("isolation", "link_accuracy", m.link_accuracy, kPaperThresholdIsolation, m.link_evaluated);
  }
  add("timing", "us_per_sample", us, std::nullopt, m.frames);
  return rows;
}

}  // namespace

// The recording's robot (or the override), checked against the recording's joint count.
RobotModel robotFor(const std::string& dir, const Recording& rec,
                    const std::string& override_robot) {
  const std::string robot =
      override_robot.empty() ? Recording::resolveRobot(dir, rec.meta.robot) : override_robot;
  RobotModel model = RobotModel::load(robot);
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

int runDetect(const DetectArgs& a) {
  refuseInputAsOutput("--events", a.events_file, {a.data, a.common.calibration});
  refuseInputAsOutput("--trace", a.trace_file, {a.data, a.common.calibration, a.events_file});
  const Recording rec = loadWithProgress(a.data);
  const RobotModel model = robotFor(a.data, rec, a.robot);
  OfflineOptions options = makeOptions(model, a.common, rec.meta.rate_hz);
  checkEstimatorInputs(a.data, rec, options);
  options.keep_tau_ext = !a.trace_file.empty();
  const OfflineResult r = runWithProgress(model, rec, options, "detecting");
  if (!a.trace_file.empty()) {
    std::string text = "t";
    for (int j = 1; j <= model.dof(); ++j) text += ",tau_ext" + std::to_string(j);
    text += ",in_collision,link\n";
    const std::string digits = "%." + std::to_string(a.trace_digits) + "g";
    for (size_t i = 0; i < rec.samples.size(); ++i) {
      text += fmt("%.6f", rec.samples[i].t);
      for (int j = 0; j < model.dof(); ++j) text += "," + fmt(digits.c_str(), r.tau_ext[i][j]);
      text += "," + std::to_string(static_cast<int>(r.in_collision[i])) + "," +
              std::to_string(r.link[i]) + "\n";
    }
    writeAtomically(a.trace_file, text);
  }
  const std::string method = std::string("threshold");
  const double t_last = rec.samples.back().t;
  std::string lines;
  for (const Event& e : r.events)
    lines += eventToJson(e, model.dof(), method, a.common.estimator,
                         options.monitor.detector.continuous_after_s, t_last) +
             "\n";
  if (!a.events_file.empty()) writeAtomically(a.events_file, lines);

  const JointVector th = withModelDefaults(model, options.monitor.detector).thresholds;
  const DetectionMetrics m =
      evaluateDetection(rec, r.events, r.in_collision, {}, truthTorqueRatio(model, rec, th));
  if (a.json) {
    writeResults(std::cout, metricRows(m, frameAccuracy(rec, r.over_threshold),
                                       method + "/" + a.common.estimator, rec.meta.scenario,
                                       rec.meta.labelled, r.us_per_sample));
  } else {
    std::cout << lines;
  }
  std::cerr << "detect: " << a.data << " (" << model.name() << ", " << rec.samples.size()
            << " samples, " << fmt("%.1f", rec.duration()) << " s), estimator "
            << a.common.estimator << ": " << r.events.size() << " events; "
            << fmt("%.2f", r.us_per_sample) << " us/sample";
  if (r.rejected) std::cerr << "; " << r.rejected << " samples rejected";
  if (r.resets) std::cerr << "; " << r.resets << " resets at time gaps";
  std::cerr << "\n";
  if (r.final_offset.size() > 0) {
    auto row = [](const char* what, const JointVector& v) {
      std::cerr << "  " << what;
      for (int j = 0; j < v.size(); ++j) std::cerr << " " << fmt("%.3f", v[j]);
      std::cerr << "\n";
    };
    row("adaptive thresholds at the end, N*m:", r.final_thresholds);
    row("offset subtracted at the end, N*m:", r.final_offset);
  }
  if (rec.meta.labelled) {
    printMetrics(std::cerr, m);
    std::cerr << "  frame accuracy of the paper's per-frame rule: "
              << fmt("%.4f", frameAccuracy(rec, r.over_threshold)) << "\n";
  }
  return 0;
}

int runThresholds(const ThresholdArgs& a) {
  struct Peak {
    std::string robot;
    long used = 0;
    JointVector peak, p99, p999, sigma, median, floor;
  };
  // One recording: load, run, and take the no-contact peak (recordings run in parallel).
  auto study = [&](const std::string& dir) {
    const Recording rec = Recording::load(dir);
    if (!rec.meta.labelled)
      throw Error((fs::path(dir) / "meta.json").string() +
                  ": not labelled; the rule needs to know when there is no contact");
    const RobotModel model = robotFor(dir, rec, a.robot);
    OfflineOptions options = makeOptions(model, a.common, rec.meta.rate_hz);
    checkEstimatorInputs(dir, rec, options);
    options.keep_tau_ext = true;
    const OfflineResult r = runOffline(model, rec, options);
    Peak p;
    p.robot = model.name();
    p.peak = noContactQuantile(rec, r.tau_ext, 1.0, a.skip_after_s, &p.used);
    p.p99 = noContactQuantile(rec, r.tau_ext, 0.99, a.skip_after_s);
    p.p999 = noContactQuantile(rec, r.tau_ext, 0.999, a.skip_after_s);
    p.sigma = noContactSpread(rec, r.tau_ext, a.skip_after_s, &p.median);
    p.floor = adaptiveFloor(model, withModelDefaults(model, options.monitor.detector));
    return p;
  };
  std::vector<Peak> peaks(a.data.size());
  parallelFor(a.data.size(), [&](size_t i) { peaks[i] = study(a.data[i]); });
  JointVector overall = peaks.front().peak;
  for (size_t i = 0; i < peaks.size(); ++i) {
    if (peaks[i].robot != peaks.front().robot)
      throw Error(a.data[i] + ": robot '" + peaks[i].robot +
                  "' differs from the first recording's '" + peaks.front().robot + "'");
    overall = overall.cwiseMax(peaks[i].peak);
    std::cout << fs::path(a.data[i]).filename().string() << " (" << peaks[i].used
              << " samples without contact), |tau_ext| per joint, N*m:\n";
    auto row = [&](const char* what, const JointVector& v) {
      std::cout << "  " << what;
      for (int j = 0; j < v.size(); ++j) std::cout << " " << fmt("%6.3f", v[j]);
      std::cout << "\n";
    };
    row("p99  ", peaks[i].p99);
    row("p99.9", peaks[i].p999);
    row("max  ", peaks[i].peak);
    row("median (offset)", peaks[i].median);
    row("robust sigma   ", peaks[i].sigma);
  }
  std::cout << "largest |tau_ext| without contact, estimator " << a.common.estimator << ":";
  for (int j = 0; j < overall.size(); ++j) std::cout << " " << fmt("%.3f", overall[j]);
  std::cout << "\nsuggested --thresholds ";
  for (int j = 0; j < overall.size(); ++j)
    std::cout << (j ? "," : "") << fmt("%.2f", a.margin * overall[j]);
  // What --adaptive on would settle at: the multiple of the largest robust sigma, above the
  // floor, on tau_ext less its offset.
  JointVector sigma = peaks.front().sigma;
  for (const Peak& p : peaks) sigma = sigma.cwiseMax(p.sigma);
  std::cout << "\nadaptive thresholds (--adaptive on: " << fmt("%g", a.common.adaptive_multiple)
            << " x the largest robust sigma, floor " << fmt("%g", a.common.adaptive_floor_fraction)
            << " x the torque limit, on tau_ext less its offset):";
  for (int j = 0; j < sigma.size(); ++j)
    std::cout << " "
              << fmt("%.3f",
                     std::max(peaks.front().floor[j], a.common.adaptive_multiple * sigma[j]));
  std::cout << "\n";
  return 0;
}

// Every recording of one command must be of the robot of the first (as thresholds requires).
void requireOneRobot(const std::vector<std::string>& dirs, const std::string& override_robot) {
  if (!override_robot.empty() || dirs.size() < 2) return;
  auto robotOf = [](const std::string& dir) {
    const std::string path = (fs::path(dir) / "meta.json").string();
    std::ifstream in(path);
    if (!in) throw Error(path + ": cannot open (is this a recording directory?)");
    std::stringstream text;
    text << in.rdbuf();
    const RecordingMeta m = RecordingMeta::fromJson(text.str(), path);
    return std::make_pair(Recording::resolveRobot(dir, m.robot), m.joints);
  };
  const auto first = robotOf(dirs.front());
  for (size_t i = 1; i < dirs.size(); ++i) {
    const auto r = robotOf(dirs[i]);
    if (r != first)
      throw Error((fs::path(dirs[i]) / "meta.json").string() + ": robot '" + r.first + "' (" +
                  std::to_string(r.second) + " joints) differs from the first recording's '" +
                  first.first + "' (" + std::to_string(first.second) + ")");
  }
}

int runCalibrate(const CalibrateArgs& a) {
  refuseInputAsOutput("--out", a.out, a.data);
  requireOneRobot(a.data, a.robot);
  const Recording first = Recording::load(a.data.front());
  const RobotModel model = robotFor(a.data.front(), first, a.robot);
  CommonDetectOptions common = a.common;
  common.calibration.clear();  // the fit starts from the nominal model
  const OfflineOptions options = makeOptions(model, common, first.meta.rate_hz);
  checkEstimatorInputs(a.data.front(), first, options);
  CalibrationOptions co;
  co.skip_after_s = a.skip_after_s;
  co.holdout_share = a.holdout_share;
  co.ridge = a.ridge;
  co.trim_rounds = a.trim_rounds;
  co.inertial = !a.no_inertial;
  const Calibration c = fitCalibration(model, a.data, options, co, [](const std::string& m) {
    if (isatty(2)) std::cerr << m << "\n";
  });
  c.save(a.out);
  if (a.json) {
    std::cout << c.toJson();
  } else {
    std::cout << "calibration of '" << model.name() << "' on the " << a.common.estimator
              << " estimate: " << c.samples << " contact-free samples fitted, " << c.holdout_samples
              << " held out (by trajectory)\n"
              << "| joint | RMS tau_ext before (N*m) | after | held out: before | after |\n"
              << "|---|---|---|---|---|\n";
    for (int j = 0; j < model.dof(); ++j) {
      std::cout << "| " << j + 1 << " | " << fmt("%.3f", c.rms_before[j]) << " | "
                << fmt("%.3f", c.rms_after[j]) << " | ";
      if (c.holdout_samples > 0)
        std::cout << fmt("%.3f", c.holdout_rms_before[j]) << " | "
                  << fmt("%.3f", c.holdout_rms_after[j]) << " |\n";
      else
        std::cout << "- | - |\n";
    }
    std::cout << "torque offsets per joint (N*m):";
    for (int j = 1; j <= model.dof(); ++j) std::cout << " " << fmt("%+.3f", c.offset(j));
    std::cout << "\n";
  }
  for (int j = 0; j < model.dof() && c.holdout_samples > 0; ++j)
    if (c.holdout_rms_after[j] > 1.1 * c.holdout_rms_before[j])
      std::cerr << "calibrate: warning: on the held-out trajectories joint " << j + 1
                << " is worse after the correction (" << fmt("%.3f", c.holdout_rms_before[j])
                << " -> " << fmt("%.3f", c.holdout_rms_after[j])
                << " N*m): the motion does not pin the model error down; record longer, more "
                   "varied free motion\n";
  std::cerr << "calibrate: wrote " << a.out << "\n";
  return 0;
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

// One recording: `o` as given, or with --randomize drawn from its seed (what was drawn goes into
// meta.json's "randomization").
// The closed loop of `simulate --react` and `react-eval`: the monitor and the reaction run on
// every output sample (with `learned`, the learned models classify each event for the
// reaction's policy first), and the reaction's command drives the simulated controller.
struct ClosedLoop {
  CollisionMonitor monitor;
  Reaction reaction;
  std::unique_ptr<LearnedModels> learned;  // null: no classes
  std::vector<char> active;                // per sample: a reaction command was sent after it
  std::vector<char> started;               // per sample: a reaction started here
  std::vector<char> detected;              // per sample: an event was announced here
  std::vector<char> intended;  // per sample: in an event the learned models called intended
  int intended_event = 0;
  double last_start = NAN;
  ClosedLoop(const RobotModel& model, const ReactionOptions& r, const MonitorOptions& m = {},
             bool classes = false)
      : monitor(model, m), reaction(model, r) {
    if (!classes) return;
    const std::string dir = LearnedModels::defaultDirectory(model);
    if (dir.empty()) throw Error("--classes: robot '" + model.name() + "' has no shipped models");
    learned = std::make_unique<LearnedModels>(model, dir);
    if (learned->estimator() != toString(m.estimator))
      throw Error("--classes: the models in " + dir + " were trained on the " +
                  learned->estimator() + " estimate, not " + toString(m.estimator));
  }
  void attach(SimulationOptions& o) {
    o.react = [this](const Sample& s, const JointVector& q_cmd) -> const ReactionCommand* {
      const MonitorOutput& out = monitor.update(s);
      if (learned) {
        const LearnedOutput& lo = learned->update(s, out);
        if (lo.classified) {
          reaction.classify(lo.classified_event, {lo.hardness, lo.motion, lo.intent});
          if (lo.intent && std::string_view(lo.intent) == "intended")
            intended_event = lo.classified_event;
        }
      }
      intended.push_back(
          out.detection.in_collision && out.event && out.event->id == intended_event ? 1 : 0);
      const ReactionCommand& c = reaction.update(s, out, &q_cmd);
      detected.push_back(out.detection.transition == Transition::kStarted ? 1 : 0);
      const bool acting = c.mode != ReactionCommand::Mode::kNominal;
      active.push_back(acting ? 1 : 0);
      started.push_back(acting && c.t_start != last_start ? 1 : 0);
      if (acting) last_start = c.t_start;
      return &c;
    };
  }
};

Recording simulateOne(const RobotModel& model, const SimulateArgs& a, SimulationOptions o) {
  std::unique_ptr<ClosedLoop> loop;
  if (a.react != "none") {
    ReactionOptions r;
    r.strategy = parseReactionStrategy(a.react);
    MonitorOptions m;
    m.detector = reactionDetectorOptions();
    loop = std::make_unique<ClosedLoop>(model, r, m);
    loop->attach(o);
  }
  if (!a.randomize) {
    Recording rec = simulate(model, a.robot, o);
    if (loop) rec.meta.notes = "closed loop: reaction '" + a.react + "' (proprio simulate --react)";
    return rec;
  }
  Randomization drawn;
  const SimulationOptions r = randomize(o, o.seed, &drawn);
  Recording rec = simulate(model, a.robot, r);
  rec.meta.randomization = drawn;
  return rec;
}

int runSimulate(const SimulateArgs& a) {
  const RobotModel model = RobotModel::load(a.robot);
  SimulationOptions base;
  base.output_rate_hz = a.rate_hz;
  base.physics_rate_hz = a.physics_rate_hz;
  base.with_velocity = !a.no_velocity;
  base.stiffness = a.stiffness;
  base.torque_noise = a.torque_noise;
  base.mass_error = a.mass_error;
  base.com_error_m = a.com_error_m;
  base.payload_kg = a.payload_kg;
  base.robot_seed = a.robot_seed;
  if (a.preset.empty()) {
    checkSampleCount(a.duration_s, a.rate_hz);
    SimulationOptions o = base;
    o.scenario = a.scenario;
    o.duration_s = a.duration_s;
    o.seed = a.seed;
    Progress p("simulating " + a.scenario);
    o.progress = p.callback();
    const Recording rec = simulateOne(model, a, o);
    p.done();
    rec.save(a.out);
    int events = 0;
    for (const auto& t : rec.truth) events = std::max(events, t.event);
    std::cerr << "simulate: wrote " << a.out << " (" << a.scenario << ", " << rec.samples.size()
              << " samples, " << events << " contact events)\n";
    return 0;
  }
  // The paper's corpus: six kinds with its durations (min), in parts of at most 5 minutes, run
  // on every core. Part i of a kind gets seed (seed + i) and trajectory ids from 100000·index.
  const std::vector<std::pair<std::string, double>> kinds = {
      {"mixed", 15},        {"free", 3},         {"soft_dynamic", 16},
      {"hard_dynamic", 13}, {"hard_static", 26}, {"static_load", 30}};
  struct Part {
    std::string scenario, dir;
    double seconds;
    unsigned long seed;
    long long first_traj;
  };
  if (!a.rate_given) base.output_rate_hz = 100.0;  // the paper's rate
  std::vector<Part> parts;
  for (const auto& [scenario, minutes] : kinds) {
    const int count = static_cast<int>(std::ceil(minutes / 5.0));
    for (int i = 0; i < count; ++i) {
      char name[64];
      std::snprintf(name, sizeof name, "%s_%02d", scenario.c_str(), i + 1);
      parts.push_back({scenario, (fs::path(a.out) / name).string(), minutes * 60.0 / count,
                       a.seed + static_cast<unsigned long>(parts.size()),
                       100000LL * static_cast<long long>(parts.size() + 1)});
    }
  }
  fs::create_directories(a.out);
  size_t done = 0;
  std::mutex io;
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  parallelFor(parts.size(), [&](size_t i) {
    const Part& part = parts[i];
    SimulationOptions o = base;
    o.scenario = part.scenario;
    o.duration_s = part.seconds;
    o.seed = part.seed;
    o.first_traj_id = part.first_traj;
    const Recording rec = simulateOne(model, a, o);
    rec.save(part.dir);
    std::lock_guard<std::mutex> lock(io);
    ++done;
    std::cerr << (tty ? "\r" : "") << "simulate: " << done << "/" << parts.size() << " " << part.dir
              << (tty ? "          " : "\n");
  });
  if (tty) std::cerr << "\n";
  std::cerr << "simulate: wrote the paper preset, " << parts.size() << " recordings under " << a.out
            << "\n";
  return 0;
}

int runValidate(const std::vector<std::string>& dirs) {
  bool all_valid = true;
  for (const std::string& dir : dirs) {
    const ValidationReport r = validateRecording(dir);
    if (r.violations.empty()) {
      std::cout << dir << ": valid (" << r.samples << " samples, " << r.events << " events)\n";
      continue;
    }
    all_valid = false;
    std::cout << dir << ": " << r.violations.size() << (r.truncated ? "+" : "") << " violations\n";
    for (const auto& v : r.violations) std::cout << "  " << v << "\n";
  }
  return all_valid ? 0 : 1;
}

namespace {

// The paper's Table 3: analytical method, RMSE of the contact point along the robot.
const double kPaperRmseCm = *paper::figure("point_rmse_cm", "analytical");

// One recording localized: per method its run, the events as JSON Lines (from the first
// method), and the stderr summary.
struct LocalizedRecording {
  std::string scenario;
  bool labelled = false;
  std::vector<LocalizationRun> runs;  // per method, in the order asked
  std::string lines, summary;
};

std::vector<LocalizationMethod> localizeMethods(const std::string& method) {
  std::vector<LocalizationMethod> methods;
  // The first method listed gives the events on stdout.
  if (method == "event" || method == "all") methods.push_back(LocalizationMethod::kEvent);
  if (method == "surface" || method == "both" || method == "all")
    methods.push_back(LocalizationMethod::kSurface);
  if (method == "paper" || method == "both" || method == "all")
    methods.push_back(LocalizationMethod::kPaper);
  return methods;
}

std::string runSummaryLine(LocalizationMethod method, const LocalizationRun& run, bool labelled) {
  std::ostringstream out;
  out << "localize (" << toString(method) << "): " << run.events << " events, " << run.estimated
      << " estimated (" << run.ambiguous << " ambiguous)";
  if (labelled)
    out << "; link " << fmt("%.3f", run.link_accuracy) << " of " << run.evaluated << " ("
        << run.unambiguous_right << " of " << run.unambiguous_evaluated << " not flagged ambiguous)"
        << ", point RMSE " << fmt("%.1f", run.rmse_point_cm) << " cm, l RMSE "
        << fmt("%.1f", run.rmse_l_cm) << " cm (paper " << kPaperRmseCm << "), force RMSE "
        << fmt("%.1f", run.force_rmse_n) << " N, direction error median "
        << fmt("%.1f", run.force_angle_deg_median) << " deg";
  out << "; " << fmt("%.0f", run.us_median) << " us per estimate (p95 " << fmt("%.0f", run.us_p95)
      << ", max " << fmt("%.0f", run.us_max) << ")\n";
  // Per true link, where its events went (the links that had any).
  for (size_t k = 1; k < run.confusion.size(); ++k) {
    int total = 0;
    for (int c : run.confusion[k]) total += c;
    if (total == 0) continue;
    out << "  true link " << k << " (" << total << "): as";
    for (size_t m = 1; m < run.confusion[k].size(); ++m)
      if (run.confusion[k][m] > 0) out << " " << m << ":" << run.confusion[k][m];
    if (k < run.rmse_point_cm_by_link.size() && std::isfinite(run.rmse_point_cm_by_link[k]))
      out << "; point RMSE " << fmt("%.1f", run.rmse_point_cm_by_link[k]) << " cm";
    out << "\n";
  }
  return out.str();
}

// `held_out`: a calibration to use in place of --calibration's (fitted without this recording).
LocalizedRecording localizeRecording(const LocalizeArgs& a, const std::string& dir,
                                     bool show_progress, bool tag_events,
                                     const Calibration* held_out = nullptr) {
  LocalizedRecording out;
  const Recording rec = show_progress ? loadWithProgress(dir) : Recording::load(dir);
  out.scenario = rec.meta.scenario;
  out.labelled = rec.meta.labelled;
  const RobotModel model = robotFor(dir, rec, a.robot);
  OfflineOptions options = makeOptions(model, a.common, rec.meta.rate_hz);
  if (held_out) options.monitor.calibration = *held_out;
  checkEstimatorInputs(dir, rec, options);
  options.keep_tau_ext = true;
  OfflineResult det = show_progress ? runWithProgress(model, rec, options, "detecting")
                                    : runOffline(model, rec, options);
  // The estimate's noise per joint, for the link choice: the RMS of τ_ext on the recording's
  // quiet samples (before --oracle-torque replaces τ_ext).
  EventTorqueOptions torque;
  torque.average_s = a.average_ms / 1000.0;
  torque.baseline = {a.baseline_ms / 1000.0, a.baseline_gap_ms / 1000.0};
  torque.track = a.track;
  const JointVector quiet_rms = quietTorqueRms(rec, det, 0.3, 200, torque.baseline);
  if (a.oracle_torque) {
    if (!rec.meta.labelled)
      throw Error((fs::path(dir) / "meta.json").string() +
                  ": --oracle-torque needs labelled contact points and forces");
    // The labelled contact's own joint torque (the largest-force contact when there are
    // several), in place of the estimate; zero without contact.
    Dynamics dyn(model);
    PointJacobian J;
    for (size_t i = 0; i < rec.samples.size(); ++i) {
      const TruthSample& t = rec.truth[i];
      det.tau_ext[i].setZero();
      if (!t.contact || !t.has_point || !t.has_force || t.link < 1) continue;
      dyn.updateKinematics(rec.samples[i].q);
      dyn.pointJacobianWorld(t.link, t.point, J);
      det.tau_ext[i].noalias() = J.transpose() * t.force;
    }
  }
  const JointVector th = withModelDefaults(model, options.monitor.detector).thresholds;
  LocalizerOptions lo;
  lo.friction = a.friction;
  lo.tangential_penalty = a.tangential_penalty;
  lo.distal_floor_nm = a.distal_floor_nm;
  lo.link_tolerance = a.link_tolerance;
  lo.posterior_temperature = a.posterior_temperature;
  lo.min_joint_noise_nm = a.min_joint_noise;
  lo.relative_noise = a.relative_noise;
  lo.link_temperature = a.link_temperature;
  std::ostringstream summary;
  if (!a.data.empty() && a.data.size() > 1) summary << "localize: " << dir << "\n";
  if (a.joint_noise.empty() && quiet_rms.size() == model.dof()) {
    lo.joint_noise_nm = quiet_rms;
    summary << "localize: tau_ext noise per joint (RMS over the samples 0.3 s or more from "
               "any event"
            << (a.baseline_ms > 0.0 ? ", less its baseline" : "") << "), N*m:";
    for (int j = 0; j < model.dof(); ++j) summary << " " << fmt("%.3f", quiet_rms[j]);
    summary << "\n";
  }
  if (!a.joint_noise.empty()) {
    if (static_cast<int>(a.joint_noise.size()) != model.dof())
      throw Error("--joint-noise: " + std::to_string(a.joint_noise.size()) + " values for a " +
                  std::to_string(model.dof()) + "-joint robot (" + dir + ")");
    lo.joint_noise_nm.resize(model.dof());
    for (int j = 0; j < model.dof(); ++j)
      lo.joint_noise_nm[j] = a.joint_noise[static_cast<size_t>(j)];
  }
  const std::vector<LocalizationMethod> methods = localizeMethods(a.method);
  for (size_t mi = 0; mi < methods.size(); ++mi) {
    const LocalizationMethod method = methods[mi];
    std::unique_ptr<Progress> p;
    if (show_progress)
      p = std::make_unique<Progress>(std::string("localizing (") + toString(method) + ")");
    out.runs.push_back(localizeEvents(model, rec, det, th, method, lo, torque));
    if (p) p->done();
    const LocalizationRun& run = out.runs.back();
    if (mi == 0) {
      const double t_last = rec.samples.back().t;
      for (size_t i = 0; i < det.events.size(); ++i) {
        std::string line =
            eventToJson(det.events[i], model.dof(), toString(method), a.common.estimator,
                        options.monitor.detector.continuous_after_s, t_last,
                        i < run.estimates.size() ? &run.estimates[i] : nullptr);
        if (tag_events) {  // several recordings: which one each event is from
          nlohmann::json j = nlohmann::json::parse(line);
          j["recording"] = dir;
          line = j.dump();
        }
        out.lines += line + "\n";
      }
    }
    summary << runSummaryLine(method, run, rec.meta.labelled);
  }
  out.summary = summary.str();
  return out;
}

void addLocalizationRows(std::vector<ResultRow>& rows, LocalizationMethod method,
                         const LocalizationRun& run, const std::string& scenario, bool labelled) {
  auto add = [&](const char* task, const std::string& metric, double v, std::optional<double> paper,
                 long n) {
    rows.push_back({task, toString(method), metric, v, paper, scenario, n, ""});
  };
  if (labelled) {
    add("localization", "link_accuracy", run.link_accuracy, std::nullopt, run.evaluated);
    add("localization", "link_accuracy_unambiguous",
        run.unambiguous_evaluated
            ? static_cast<double>(run.unambiguous_right) / run.unambiguous_evaluated
            : std::nan(""),
        std::nullopt, run.unambiguous_evaluated);
    add("localization", "rmse_point_cm", run.rmse_point_cm, std::nullopt, run.point_evaluated);
    add("localization", "link_log_loss", run.link_log_loss, std::nullopt,
        run.probability_evaluated);
    add("localization", "link_confidence_mean", run.link_confidence, std::nullopt,
        run.probability_evaluated);
    add("localization", "rmse_l_cm", run.rmse_l_cm,
        method == LocalizationMethod::kPaper ? std::optional<double>(kPaperRmseCm) : std::nullopt,
        run.point_evaluated);
    add("localization", "force_rmse_n", run.force_rmse_n, std::nullopt, run.point_evaluated);
    add("localization", "force_angle_deg_median", run.force_angle_deg_median, std::nullopt,
        run.point_evaluated);
    for (size_t k = 1; k < run.rmse_point_cm_by_link.size(); ++k)
      if (!run.point_err2_by_link[k].empty())
        add("localization", "rmse_point_cm_link" + std::to_string(k), run.rmse_point_cm_by_link[k],
            std::nullopt, static_cast<long>(run.point_err2_by_link[k].size()));
    // The confusion matrix: events of true link k estimated as link m.
    for (size_t k = 1; k < run.confusion.size(); ++k)
      for (size_t m = 1; m < run.confusion[k].size(); ++m)
        if (run.confusion[k][m] > 0)
          add("localization", "link_confusion_true" + std::to_string(k) + "_as" + std::to_string(m),
              run.confusion[k][m], std::nullopt, run.evaluated);
    for (int j = 0; j < run.tau_error_rms.size(); ++j) {
      const std::string joint = std::to_string(j + 1);
      add("localization", "tau_error_rms_nm_joint" + joint, run.tau_error_rms[j], std::nullopt,
          run.point_evaluated);
      add("localization", "tau_contact_rms_nm_joint" + joint, run.tau_true_rms[j], std::nullopt,
          run.point_evaluated);
    }
  }
  add("localization", "ambiguous_fraction",
      run.estimated ? static_cast<double>(run.ambiguous) / run.estimated : std::nan(""),
      std::nullopt, run.estimated);
  add("timing", "us_per_estimate", run.us_median, std::nullopt, run.estimates_made);
  add("timing", "us_per_estimate_p95", run.us_p95, std::nullopt, run.estimates_made);
  add("timing", "us_per_estimate_max", run.us_max, std::nullopt, run.estimates_made);
}

}  // namespace

// For --calibrate-held-out: per recording, the calibration fitted on all the others (labelled
// contact-free samples, every trajectory fitted), as `proprio calibrate --holdout 0` would.
std::vector<Calibration> heldOutCalibrations(const LocalizeArgs& a) {
  if (a.data.size() < 2)
    throw Error("--calibrate-held-out: needs two or more --data recordings, got " +
                std::to_string(a.data.size()));
  if (!a.common.calibration.empty())
    throw Error("--calibrate-held-out: fits its own calibrations; drop --calibration " +
                a.common.calibration);
  requireOneRobot(a.data, a.robot);
  const Recording first = Recording::load(a.data.front());
  const RobotModel model = robotFor(a.data.front(), first, a.robot);
  const OfflineOptions options = makeOptions(model, a.common, first.meta.rate_hz);
  CalibrationOptions co;
  co.holdout_share = 0.0;
  std::vector<Calibration> out;
  for (size_t i = 0; i < a.data.size(); ++i) {
    std::vector<std::string> others;
    for (size_t k = 0; k < a.data.size(); ++k)
      if (k != i) others.push_back(a.data[k]);
    std::cerr << "localize: calibrating without " << a.data[i] << " (" << i + 1 << "/"
              << a.data.size() << ")\n";
    out.push_back(fitCalibration(model, others, options, co));
  }
  return out;
}

int runLocalize(const LocalizeArgs& a) {
  {
    std::vector<std::string> inputs = a.data;
    inputs.push_back(a.common.calibration);
    refuseInputAsOutput("--events", a.events_file, inputs);
  }
  const std::vector<Calibration> held_out =
      a.calibrate_held_out ? heldOutCalibrations(a) : std::vector<Calibration>{};
  auto calibrationFor = [&](size_t i) { return held_out.empty() ? nullptr : &held_out[i]; };
  const bool several = a.data.size() > 1;
  std::vector<LocalizedRecording> done(a.data.size());
  if (!several) {
    done[0] = localizeRecording(a, a.data[0], true, false, calibrationFor(0));
    std::cerr << done[0].summary;
  } else {
    // Both cores, one recording each; a line as each finishes (timing figures then share the
    // machine, as they would beside a control loop).
    std::mutex io;
    size_t finished = 0;
    parallelFor(a.data.size(), [&](size_t i) {
      done[i] = localizeRecording(a, a.data[i], false, true, calibrationFor(i));
      std::lock_guard<std::mutex> lock(io);
      std::cerr << done[i].summary << "localize: " << ++finished << "/" << a.data.size()
                << " recordings\n";
    });
  }
  // Results per scenario (the recordings of one scenario combined), in the order first seen;
  // with several scenarios, all of them combined too (scenario "all").
  const std::vector<LocalizationMethod> methods = localizeMethods(a.method);
  std::vector<std::string> scenarios;
  for (const auto& d : done)
    if (std::find(scenarios.begin(), scenarios.end(), d.scenario) == scenarios.end())
      scenarios.push_back(d.scenario);
  if (scenarios.size() > 1) scenarios.push_back("all");
  std::vector<ResultRow> rows;
  for (const std::string& scenario : scenarios) {
    bool labelled = true;
    for (size_t mi = 0; mi < methods.size(); ++mi) {
      std::vector<LocalizationRun> runs;
      for (const auto& d : done)
        if (scenario == "all" || d.scenario == scenario) {
          runs.push_back(d.runs[mi]);
          labelled = labelled && d.labelled;
        }
      const LocalizationRun run = runs.size() == 1 ? runs.front() : combineRuns(runs);
      addLocalizationRows(rows, methods[mi], run, scenario, labelled);
      if (several)
        std::cerr << "localize, " << scenario << " (" << runs.size()
                  << " recordings): " << runSummaryLine(methods[mi], run, labelled).substr(9);
    }
  }
  std::string lines;
  for (const auto& d : done) lines += d.lines;
  if (!a.events_file.empty()) writeAtomically(a.events_file, lines);
  if (a.json)
    writeResults(std::cout, rows);
  else
    std::cout << lines;
  return 0;
}

namespace {
RobotModel learnRobot(const LearnArgs& a) {
  if (!a.robot.empty()) return RobotModel::load(a.robot);
  const std::string dir = a.data.front();
  const Recording first = Recording::load(dir);  // validates; the robot comes from its meta
  return RobotModel::load(Recording::resolveRobot(dir, first.meta.robot));
}
void say(const std::string& message) { std::cerr << message << "\n"; }
}  // namespace

int runTrain(const LearnArgs& a) {
  refuseInputAsOutput("--out", a.out, a.data);
  const RobotModel model = learnRobot(a);
  LearningOptions o;
  o.seed = a.seed;
  o.compress = a.compress;
  o.estimator = parseEstimatorKind(a.estimator);
  if (!a.calibration.empty()) o.calibration = Calibration::load(a.calibration, model);
  const auto t0 = std::chrono::steady_clock::now();
  trainDetectors(model, a.data, a.out, o, say);
  std::cerr << "train: wrote " << a.out << " in "
            << fmt("%.1f",
                   std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count())
            << " s\n";
  return 0;
}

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
    std::cout << "| " << methodOf(key) << " | " << fmt("%.3f", r["accuracy"].value) << " | "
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
               "256-point FFT, MLP 896-100-2; * = the window chosen on validation)\n"
               "| window | accuracy | paper | hard as hard | hard as soft | soft as soft | soft "
               "as hard |\n|---|---|---|---|---|---|---|\n";
  for (const auto& key : order) {
    auto& r = by[key];
    if (!r.count("hard_as_hard") || methodOf(key).rfind("fft_mlp", 0) != 0) continue;
    std::cout << "| " << methodOf(key) << " | " << fmt("%.3f", r["accuracy"].value) << " | "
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

}  // namespace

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

int runSummary(const std::vector<std::string>& dirs) {
  // Recordings of one scenario add up into one row.
  std::map<std::string, RecordingSummary> rows;
  std::vector<std::string> order;
  int joints = 0;
  for (const std::string& dir : dirs) {
    const RecordingSummary s = summarize(loadWithProgress(dir));
    joints = std::max(joints, static_cast<int>(s.events_per_link.size()) - 1);
    auto [it, inserted] = rows.try_emplace(s.scenario, s);
    if (inserted) {
      order.push_back(s.scenario);
      continue;
    }
    RecordingSummary& r = it->second;
    const bool had = r.events > 0, has = s.events > 0;
    r.minutes += s.minutes;
    r.samples += s.samples;
    r.trajectories += s.trajectories;
    r.force_median_n =
        r.events + s.events > 0
            ? (r.force_median_n * r.events + s.force_median_n * s.events) / (r.events + s.events)
            : 0.0;  // event-weighted mean of the recordings' medians
    r.events += s.events;
    r.single += s.single;
    r.continuous += s.continuous;
    r.events_per_link.resize(std::max(r.events_per_link.size(), s.events_per_link.size()), 0);
    for (size_t k = 0; k < s.events_per_link.size(); ++k)
      r.events_per_link[k] += s.events_per_link[k];
    if (has) {
      r.force_min_n = had ? std::min(r.force_min_n, s.force_min_n) : s.force_min_n;
      r.force_max_n = had ? std::max(r.force_max_n, s.force_max_n) : s.force_max_n;
    }
    for (const auto& [k, v] : s.hardness) r.hardness[k] += v;
    for (const auto& [k, v] : s.motion) r.motion[k] += v;
    for (const auto& [k, v] : s.intent) r.intent[k] += v;
  }
  std::cout << "| scenario | minutes | trajectories | events | per link 1.." << joints
            << " | peak force min / median / max (N) | single / continuous | labels |\n";
  std::cout << "|---|---|---|---|---|---|---|---|\n";
  RecordingSummary total;
  total.events_per_link.assign(static_cast<size_t>(joints + 1), 0);
  for (const std::string& name : order) {
    const RecordingSummary& r = rows[name];
    std::string per_link, labels;
    for (size_t k = 1; k < r.events_per_link.size(); ++k) {
      per_link += (k > 1 ? " " : "") + std::to_string(r.events_per_link[k]);
      total.events_per_link[k] += r.events_per_link[k];
    }
    for (const auto* m : {&r.hardness, &r.motion, &r.intent})
      for (const auto& [k, v] : *m)
        labels += (labels.empty() ? "" : ", ") + k + " " + std::to_string(v);
    std::cout << "| " << name << " | " << fmt("%.1f", r.minutes) << " | " << r.trajectories << " | "
              << r.events << " | " << per_link << " | "
              << (r.events ? fmt("%.0f", r.force_min_n) + " / " + fmt("%.0f", r.force_median_n) +
                                 " / " + fmt("%.0f", r.force_max_n)
                           : std::string("-"))
              << " | " << r.single << " / " << r.continuous << " | " << labels << " |\n";
    total.minutes += r.minutes;
    total.trajectories += r.trajectories;
    total.events += r.events;
    total.single += r.single;
    total.continuous += r.continuous;
  }
  std::string per_link;
  for (size_t k = 1; k < total.events_per_link.size(); ++k)
    per_link += (k > 1 ? " " : "") + std::to_string(total.events_per_link[k]);
  std::cout << "| all | " << fmt("%.1f", total.minutes) << " | " << total.trajectories << " | "
            << total.events << " | " << per_link << " | | " << total.single << " / "
            << total.continuous << " | |\n";
  return 0;
}

namespace {

// The demo's live part: each sample of the simulated stream through the threshold detector,
// the surface localizer and (when the robot has them) the shipped learned models, printed as
// it happens and tallied against the truth for the summary.
class Demo {
 public:
  Demo(const RobotModel& model, const DemoArgs& args, const OfflineOptions& options)
      : model_(model),
        args_(args),
        options_(options),
        run_(model, options, [this](const Event& e, Transition tr) { printEvent(e, tr); }),
        where_(model, withModelDefaults(model, options.monitor.detector).thresholds) {}

  // The shipped learned models, when the robot has them: the SVM detector beside the threshold
  // one, and each collision's classes 200 ms after its start.
  void loadLearned() {
    const std::string dir = LearnedModels::defaultDirectory(model_);
    if (dir.empty()) return;
    learned_ = std::make_unique<LearnedModels>(model_, dir);
    if (learned_->estimator() == args_.common.estimator) {
      std::cout << "learned models: " << learned_->describe() << "\n";
    } else {
      std::cout << "learned models: not used (trained on the " << learned_->estimator()
                << " estimate, this run uses " << args_.common.estimator << ")\n";
      learned_.reset();
    }
  }

  void step(const Sample& s, const TruthSample& ts) {
    now_ = s.t;
    if (ts.contact) {
      recent_truth_ = ts;
      recent_truth_t_ = s.t;
    }
    const MonitorOutput& out = run_.step(s);
    truth_log_.emplace_back(s.t, ts);
    localize(s, out);
    if (learned_) classify(s, out);
  }

  void summary(const Recording& rec) {
    const OfflineResult r = run_.finish();
    const JointVector th = withModelDefaults(model_, options_.monitor.detector).thresholds;
    const DetectionMetrics m =
        evaluateDetection(rec, r.events, r.in_collision, {}, truthTorqueRatio(model_, rec, th));
    std::cout << "Comparison with ground truth:\n";
    printMetrics(std::cout, m);
    std::cout << "  cost: " << fmt("%.2f", r.us_per_sample)
              << " us per sample (estimate + detect)\n";
    printWhereSummary();
    if (learned_ && learned_state_.size() == rec.samples.size()) printLearnedSummary(rec, m);
  }

 private:
  bool truthIsRecent() const { return now_ - recent_truth_t_ < 0.3; }

  void printEvent(const Event& e, Transition tr) {
    if (tr == Transition::kStarted) {
      int j_peak = 0;
      e.peak_tau_ext.cwiseAbs().maxCoeff(&j_peak);
      std::cout << "  t = " << fmt("%7.3f", e.t_detect) << " s  collision: link " << e.link
                << "  peak |tau_ext| " << fmt("%5.2f", std::abs(e.peak_tau_ext[j_peak]))
                << " N*m (joint " << j_peak + 1 << ")";
      if (truthIsRecent())
        std::cout << "   [truth: link " << recent_truth_.link << ", "
                  << fmt("%.0f", recent_truth_.force.norm()) << " N, " << recent_truth_.hardness
                  << " " << recent_truth_.motion << "]";
      else
        std::cout << "   [truth: no contact]";
      std::cout << "\n" << std::flush;
      return;
    }
    const double dur = e.duration(e.t_end);
    std::cout << "  t = " << fmt("%7.3f", e.t_end) << " s  ended after " << fmt("%.2f", dur)
              << " s ("
              << (dur > options_.monitor.detector.continuous_after_s ? "continuous" : "single")
              << ")\n"
              << std::flush;
  }

  // Where and how hard: the surface localizer on the same stream (EventLocalizer, the noise
  // measured as it goes); each collision's final estimate at its torque peak, against the truth
  // there.
  void localize(const Sample& s, const MonitorOutput& out) {
    if (!where_.update(s, out) || out.detection.transition != Transition::kEnded ||
        !where_.estimate().valid)
      return;
    const ContactEstimate& e = where_.estimate();
    const auto at = std::lower_bound(
        truth_log_.begin(), truth_log_.end(), where_.peakTime() - 1e-9,
        [](const std::pair<double, TruthSample>& x, double t) { return x.first < t; });
    std::cout << "  t = " << fmt("%7.3f", s.t) << " s  where (surface method, at the torque "
              << "peak t = " << fmt("%.3f", where_.peakTime()) << " s): link " << e.link
              << ", point (" << fmt("%.3f", e.point.x()) << ", " << fmt("%.3f", e.point.y()) << ", "
              << fmt("%.3f", e.point.z()) << ") m, " << fmt("%.0f", e.force.norm()) << " N"
              << (e.ambiguous ? " (ambiguous)" : "");
    if (at != truth_log_.end() && at->second.contact && at->second.has_point) {
      const TruthSample& t = at->second;
      const double err = 100.0 * (e.point - t.point).norm();
      std::cout << "   [truth: link " << t.link << ", " << fmt("%.1f", err) << " cm away, "
                << fmt("%.0f", t.force.norm()) << " N]";
      ++where_judged_;
      where_right_ += e.link == t.link;
      where_err_cm_.push_back(err);
    }
    std::cout << "\n" << std::flush;
  }

  void classify(const Sample& s, const MonitorOutput& out) {
    const LearnedOutput& lo = learned_->update(s, out);
    learned_state_.push_back(lo.detection.in_collision);
    if (lo.detection.transition == Transition::kStarted) learned_events_.push_back(*lo.event);
    if (lo.detection.transition == Transition::kEnded) learned_events_.back() = *lo.event;
    if (!lo.classified) return;
    std::cout << "  t = " << fmt("%7.3f", s.t) << " s  classes of collision " << lo.classified_event
              << " (its first 200 ms): link " << lo.link << ", "
              << (lo.hardness ? lo.hardness : "?") << ", " << (lo.motion ? lo.motion : "?") << ", "
              << (lo.intent ? lo.intent : "?");
    if (truthIsRecent()) {
      std::cout << "   [truth: link " << recent_truth_.link << ", " << recent_truth_.hardness
                << ", " << recent_truth_.motion << ", " << recent_truth_.intent << "]";
      if (lo.link > 0) {
        ++link_judged_;
        link_right_ += lo.link == recent_truth_.link;
      }
      const char* got[3] = {lo.hardness, lo.motion, lo.intent};
      const std::string* want[3] = {&recent_truth_.hardness, &recent_truth_.motion,
                                    &recent_truth_.intent};
      for (int c = 0; c < 3; ++c)
        if (got[c] && !want[c]->empty()) {
          ++class_judged_[c];
          class_right_[c] += *want[c] == got[c];
        }
    }
    std::cout << "\n" << std::flush;
  }

  void printWhereSummary() const {
    if (where_judged_ == 0) return;
    double sq = 0.0;
    for (double e : where_err_cm_) sq += e * e;
    std::vector<double> sorted = where_err_cm_;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted[sorted.size() / 2];
    std::cout << "  where (surface method, at each detected collision's torque peak in contact): "
              << "link " << where_right_ << "/" << where_judged_ << ", point error median "
              << fmt("%.1f", median) << " cm, RMS "
              << fmt("%.1f", std::sqrt(sq / static_cast<double>(where_err_cm_.size()))) << " cm\n";
  }

  void printLearnedSummary(const Recording& rec, const DetectionMetrics& m) const {
    std::cout << "The learned detector (shipped SVM) on the same stream:\n";
    printMetrics(std::cout, evaluateDetection(rec, learned_events_, learned_state_), false);
    const char* names[3] = {"hard/soft", "static/dynamic", "accidental/intended"};
    std::cout << "  link of the detected collisions (event forest, first 200 ms): " << link_right_
              << "/" << link_judged_ << " (threshold isolation: " << fmt("%.3f", m.link_accuracy)
              << " of " << m.link_evaluated << " events)\n";
    std::cout << "  classes of the detected collisions, against the truth:";
    for (int c = 0; c < 3; ++c)
      std::cout << " " << names[c] << " " << class_right_[c] << "/" << class_judged_[c]
                << (c < 2 ? ";" : "\n");
  }

  const RobotModel& model_;
  const DemoArgs& args_;
  const OfflineOptions& options_;
  StreamRun run_;
  EventLocalizer where_;
  std::unique_ptr<LearnedModels> learned_;
  TruthSample recent_truth_;
  double recent_truth_t_ = -1e9, now_ = 0.0;
  std::vector<std::pair<double, TruthSample>> truth_log_;  // for the truth at a past peak
  long where_judged_ = 0, where_right_ = 0;
  std::vector<double> where_err_cm_;
  std::vector<Event> learned_events_;
  std::vector<char> learned_state_;
  long class_right_[3] = {0, 0, 0}, class_judged_[3] = {0, 0, 0}, link_right_ = 0, link_judged_ = 0;
};

// What the contacts of a closed-loop run did to the robot (defined with react-eval's figures).
void printDemoReaction(std::ostream& os, const Recording& rec, const ClosedLoop& loop,
                       const std::string& strategy);

}  // namespace

int runDemo(const DemoArgs& args) {
  const SequenceArgs& a = args.sequence;
  checkSampleCount(a.duration_s, a.rate_hz);
  const RobotModel model = RobotModel::load(a.robot);
  SimulationOptions so;
  so.scenario = "mixed";
  so.duration_s = a.duration_s;
  so.output_rate_hz = a.rate_hz;
  so.seed = a.seed;
  so.with_velocity = !a.no_velocity;
  const OfflineOptions options = makeOptions(model, args.common, a.rate_hz);
  std::cout << "proprio demo: simulating " << model.name() << " for " << fmt("%.0f", a.duration_s)
            << " s at " << fmt("%.0f", a.rate_hz)
            << " Hz (MuJoCo; mixed hard and soft collisions on random links; joint impedance 200 "
               "N*m/rad; model error and sensor noise), detecting online with the "
            << args.common.estimator << " estimator and the paper's thresholds\n";
  // The monitor sees each sample as the simulated robot produces it.
  Demo demo(model, args, options);
  demo.loadLearned();
  so.on_sample = [&](const Sample& s, const TruthSample& ts) { demo.step(s, ts); };
  std::unique_ptr<ClosedLoop> loop;
  if (!args.react.empty()) {
    ReactionOptions r;
    r.strategy = parseReactionStrategy(args.react);
    MonitorOptions m = options.monitor;
    m.detector = reactionDetectorOptions(m.detector);
    loop = std::make_unique<ClosedLoop>(model, r, m);
    loop->attach(so);
    std::cout << "closed loop: the " << args.react
              << " reaction drives the controller (docs/reaction.md)\n";
  }
  const Recording rec = simulate(model, a.robot, so);
  demo.summary(rec);
  if (loop) printDemoReaction(std::cout, rec, *loop, args.react);
  if (!args.report.empty()) {
    ReportOptions ro;
    ro.offline = options;
    ro.title = "proprio demo: " + model.name() + ", " + fmt("%.0f", a.duration_s) +
               " s of mixed collisions";
    writeReport(args.report,
                {{"demo (simulated " + model.name() + ", seed " + std::to_string(a.seed) + ")",
                  &rec, model}},
                ro, std::cout);
  }
  return 0;
}

namespace {

// One true contact of a closed-loop run, as react-eval measures it.
struct ContactOutcome {
  double peak_n = 0.0, impulse_ns = 0.0, duration_s = 0.0;
  double latency_ms = NAN;  // contact onset to the reaction it started (or its detection)
  double residual = NAN;    // largest |F| from 100 ms after that on, over the peak
  bool during = false;      // it began while a reaction was already on (no latency of its own)
  bool untouched = true;    // no reaction command was on at any of its samples
  bool intended = false;    // the learned models called the event over it intended
};

// Per true event: its first and last sample.
std::map<int, std::pair<size_t, size_t>> eventSpans(const Recording& rec) {
  std::map<int, std::pair<size_t, size_t>> span;
  for (size_t i = 0; i < rec.truth.size(); ++i) {
    const int e = rec.truth[i].event;
    if (e <= 0) continue;
    auto [it, fresh] = span.try_emplace(e, i, i);
    if (!fresh) it->second.second = i;
  }
  return span;
}

double eventForce(const Recording& rec, size_t i, int e) {
  const TruthSample& ts = rec.truth[i];
  return ts.event == e && ts.has_force ? ts.force.norm() : 0.0;
}

// `started`: per sample, a reaction (or, without one, a detection) began there; `active`: a
// reaction's command was on.
ContactOutcome contactOutcome(const Recording& rec, int e, std::pair<size_t, size_t> se,
                              const ClosedLoop& loop, bool without_reaction) {
  const std::vector<char>& started = without_reaction ? loop.detected : loop.started;
  const std::vector<char>& active = loop.active;
  ContactOutcome c;
  const double t0 = rec.samples[se.first].t, t1 = rec.samples[se.second].t;
  for (size_t i = se.first; i <= se.second; ++i) {
    const double f = eventForce(rec, i, e);
    c.peak_n = std::max(c.peak_n, f);
    if (i > se.first) c.impulse_ns += f * (rec.samples[i].t - rec.samples[i - 1].t);
    if (active[i]) c.untouched = false;
    if (loop.intended[i]) c.intended = true;
  }
  c.duration_s = t1 - t0;
  c.during = se.first > 0 && active[se.first - 1];
  for (size_t i = se.first; !c.during && i < rec.samples.size(); ++i) {
    if (rec.samples[i].t > t1 + 0.25) break;
    if (!started[i]) continue;
    c.latency_ms = 1000.0 * (rec.samples[i].t - t0);
    double later = 0.0;
    for (size_t k = i; k <= se.second; ++k)
      if (rec.samples[k].t >= rec.samples[i].t + 0.1)
        later = std::max(later, eventForce(rec, k, e));
    c.residual = c.peak_n > 0.0 ? later / c.peak_n : NAN;
    break;
  }
  return c;
}

std::vector<ContactOutcome> contactOutcomes(const Recording& rec, const ClosedLoop& loop,
                                            bool without_reaction) {
  std::vector<ContactOutcome> out;
  for (const auto& [e, se] : eventSpans(rec)) {
    ContactOutcome c = contactOutcome(rec, e, se, loop, without_reaction);
    if (c.peak_n > 0.0) out.push_back(c);
  }
  return out;
}

double quantileOf(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

// Reactions (or, without one, detections) that started with no true contact on and none in
// the 0.3 s before: false alarms of the closed loop.
int falseStarts(const Recording& rec, const std::vector<char>& started) {
  int count = 0;
  size_t last_contact = 0;
  bool seen = false;
  for (size_t i = 0; i < started.size() && i < rec.truth.size(); ++i) {
    if (rec.truth[i].event > 0) {
      last_contact = i;
      seen = true;
    }
    if (started[i] && (!seen || rec.samples[i].t - rec.samples[last_contact].t > 0.3)) ++count;
  }
  return count;
}

struct ReactRow {
  std::string scenario, strategy;
  std::vector<ContactOutcome> contacts;
  double minutes = 0.0;
  int false_starts = 0;
};

// One scenario with one strategy, closed loop: its contacts' outcomes.
void runReaction(const RobotModel& model, const ReactEvalArgs& a, ReactRow& row) {
  SimulationOptions o;
  o.scenario = row.scenario;
  o.duration_s = a.duration_s;
  o.seed = a.seed;
  ReactionOptions r = a.reaction;
  r.strategy = parseReactionStrategy(row.strategy);
  if (!a.policy.empty()) {
    r.policy.clear();
    for (const std::string& rule : a.policy) r.policy.push_back(parseReactionRule(rule));
  }
  const OfflineOptions m = makeOptions(model, a.common, o.output_rate_hz);
  ClosedLoop loop(model, r, m.monitor, a.classes);
  loop.attach(o);
  const Recording rec = simulate(model, a.robot, o);
  // Without a reaction, the detection stands for the reaction's start.
  const bool none = r.strategy == ReactionStrategy::kNone;
  row.contacts = contactOutcomes(rec, loop, none);
  row.minutes = rec.duration() / 60.0;
  row.false_starts = falseStarts(rec, none ? loop.detected : loop.started);
}

// The figures of one row, by name, in the table's order.
std::vector<std::pair<const char*, double>> reactionFigures(const ReactRow& r) {
  std::vector<double> peak, impulse, dur, lat, res;
  double total = 0.0, max_peak = 0.0;
  int below = 0, judged = 0, over140 = 0, during = 0, untouched = 0, intended = 0;
  int intended_untouched = 0;
  for (const ContactOutcome& c : r.contacts) {
    peak.push_back(c.peak_n);
    impulse.push_back(c.impulse_ns);
    dur.push_back(c.duration_s);
    lat.push_back(c.latency_ms);
    res.push_back(c.residual);
    total += c.impulse_ns;
    max_peak = std::max(max_peak, c.peak_n);
    during += c.during;
    if (!std::isnan(c.residual)) {
      ++judged;
      below += c.residual < 0.1;
    }
    over140 += c.peak_n > 140.0;
    untouched += c.untouched;
    intended += c.intended;
    intended_untouched += c.intended && c.untouched;
  }
  const double n = static_cast<double>(r.contacts.size());
  return {{"contacts", static_cast<double>(r.contacts.size())},
          {"contacts_during_a_reaction", during},
          {"peak_force_n_median", quantileOf(peak, 0.5)},
          {"peak_force_n_max", max_peak},
          {"impulse_ns_median", quantileOf(impulse, 0.5)},
          {"impulse_ns_per_minute", r.minutes > 0 ? total / r.minutes : NAN},
          {"contact_duration_s_median", quantileOf(dur, 0.5)},
          {"latency_ms_median", quantileOf(lat, 0.5)},
          {"latency_ms_p95", quantileOf(lat, 0.95)},
          {"residual_after_100ms_median", quantileOf(res, 0.5)},
          {"residual_below_10pct_share", judged ? static_cast<double>(below) / judged : NAN},
          {"peak_over_140n", over140},
          {"contacts_untouched_share", n > 0 ? untouched / n : NAN},
          {"contacts_classified_intended", intended},
          {"intended_untouched_share",
           intended > 0 ? static_cast<double>(intended_untouched) / intended : NAN},
          {"false_starts", r.false_starts},
          {"false_starts_per_hour", r.minutes > 0 ? r.false_starts * 60.0 / r.minutes : NAN}};
}

void printDemoReaction(std::ostream& os, const Recording& rec, const ClosedLoop& loop,
                       const std::string& strategy) {
  ReactRow row{rec.meta.scenario, strategy, contactOutcomes(rec, loop, false),
               rec.duration() / 60.0, falseStarts(rec, loop.started)};
  std::map<std::string, double> f;
  for (const auto& [metric, value] : reactionFigures(row)) f[metric] = value;
  os << "The " << strategy
     << " reaction, closed loop (the simulator's contact forces): " << fmt("%.0f", f["contacts"])
     << " contacts (" << fmt("%.0f", f["contacts_during_a_reaction"])
     << " began during a reaction), peak |F| median " << fmt("%.1f", f["peak_force_n_median"])
     << " N (max " << fmt("%.0f", f["peak_force_n_max"]) << "), force-time integral median "
     << fmt("%.2f", f["impulse_ns_median"]) << " N*s; from contact onset to the reaction median "
     << fmt("%.0f", f["latency_ms_median"]) << " ms (p95 " << fmt("%.0f", f["latency_ms_p95"])
     << "); below 10 % of its peak 100 ms after the reaction: "
     << fmt("%.2f", f["residual_below_10pct_share"]) << " of the contacts; "
     << fmt("%.0f", f["false_starts"]) << " reactions without a contact\n";
}

// The react-eval table: one row per scenario and strategy, a column per figure.
void printReactionTable(std::ostream& os, const std::vector<ReactRow>& rows) {
  struct Column {
    const char* metric;
    const char* header;
    int precision;
  };
  static const Column columns[] = {
      {"contacts", "contacts", 0},
      {"contacts_during_a_reaction", "during", 0},
      {"peak_force_n_median", "peak N", 1},
      {"peak_force_n_max", "max N", 0},
      {"impulse_ns_median", "N*s", 2},
      {"impulse_ns_per_minute", "N*s/min", 1},
      {"latency_ms_median", "lat ms", 1},
      {"latency_ms_p95", "p95 ms", 1},
      {"residual_below_10pct_share", "<10%@100ms", 2},
      {"peak_over_140n", ">140N", 0},
      {"contacts_untouched_share", "untouched", 2},
      {"contacts_classified_intended", "intended", 0},
      {"intended_untouched_share", "untouched", 2},
      {"false_starts", "false", 0},
  };
  os << "scenario      strategy   ";
  const auto width = [](const Column& c) { return std::max<int>(6, std::strlen(c.header)); };
  char cell[64];
  for (const Column& c : columns) {
    std::snprintf(cell, sizeof cell, " %*s", width(c), c.header);
    os << cell;
  }
  os << "\n";
  for (const ReactRow& r : rows) {
    const auto f = reactionFigures(r);
    os << r.scenario << std::string(14 - std::min<size_t>(13, r.scenario.size()), ' ') << r.strategy
       << std::string(11 - std::min<size_t>(10, r.strategy.size()), ' ');
    for (const Column& c : columns)
      for (const auto& [metric, value] : f)
        if (std::string_view(metric) == c.metric) {
          std::snprintf(cell, sizeof cell, " %*.*f", width(c), c.precision, value);
          os << cell;
        }
    os << "\n";
  }
}

}  // namespace

int runReactEval(const ReactEvalArgs& a) {
  const RobotModel model = RobotModel::load(a.robot);
  std::vector<ReactRow> rows;
  for (const auto& sc : a.scenarios)
    for (const auto& st : a.strategies) {
      parseReactionStrategy(st);  // a bad name fails before any simulation
      rows.push_back({sc, st, {}, 0.0});
    }
  std::atomic<int> done{0};
  parallelFor(rows.size(), [&](size_t i) {
    runReaction(model, a, rows[i]);
    std::cerr << "react-eval: " << ++done << "/" << rows.size() << " " << rows[i].scenario << " "
              << rows[i].strategy << "\n";
  });
  std::ostream& table = a.json ? std::cerr : std::cout;  // --json: stdout holds the results only
  printReactionTable(table, rows);
  std::vector<ResultRow> results;
  for (const ReactRow& r : rows)
    for (const auto& [metric, value] : reactionFigures(r))
      results.push_back({"reaction", r.strategy, metric, value, std::nullopt, r.scenario,
                         static_cast<long>(r.contacts.size()), ""});
  if (a.json) writeResults(std::cout, results);
  return 0;
}

int runReport(const ReportArgs& a) {
  std::vector<std::string> inputs = a.data;
  inputs.push_back(a.events_file);
  inputs.push_back(a.common.calibration);
  refuseInputAsOutput("--out", a.out, inputs);
  std::vector<Recording> recs;
  recs.reserve(a.data.size());
  std::vector<ReportRecording> parts;
  ReportOptions ro;
  for (const std::string& dir : a.data) {
    recs.push_back(loadWithProgress(dir));
    RobotModel model = robotFor(dir, recs.back(), a.robot);
    const OfflineOptions o = makeOptions(model, a.common, recs.back().meta.rate_hz);
    if (parts.empty()) ro.offline = o;
    if (!parts.empty() && model.name() != parts.front().model.name())
      throw Error(dir + ": robot '" + model.name() + "', the first recording's is '" +
                  parts.front().model.name() + "' (one robot per report)");
    parts.push_back({dir, &recs.back(), model});
  }
  ro.events_file = a.events_file;
  ro.models_dir = a.models_dir;
  ro.max_points = a.max_points;
  ro.title = a.title;
  writeReport(a.out, parts, ro, std::cerr);
  return 0;
}

int runSynth(const SynthArgs& a) {
  checkSampleCount(a.sequence.duration_s, a.sequence.rate_hz);
  const RobotModel model = RobotModel::load(a.sequence.robot);
  const SyntheticOptions so = syntheticOptions(a.sequence);
  const Recording rec = makeSyntheticRecording(model, a.sequence.robot, so);
  rec.save(a.out);
  int events = 0;
  for (const auto& t : rec.truth) events = std::max(events, t.event);
  std::cerr << "synth: wrote " << a.out << " (" << rec.samples.size() << " samples, " << events
            << " pushes)\n";
  return 0;
}

int runInfo(const std::string& robot) {
  const RobotModel model = RobotModel::load(robot);
  const Skeleton skel(model);
  std::cout << "robot " << model.name() << " (" << model.path() << "): " << model.dof()
            << " joints\n";
  std::cout << "skeleton length L = " << fmt("%.4f", skel.length())
            << " m; segments (base, links 1.." << model.dof() << "):";
  for (int k = 0; k <= model.dof(); ++k) std::cout << " " << fmt("%.4f", skel.segmentLength(k));
  std::cout << "\njoint  name        q_min    q_max  dq_max  tau_max  threshold\n";
  for (int j = 0; j < model.dof(); ++j) {
    char line[160];
    std::snprintf(line, sizeof line, "%5d  %-10s %7.3f  %7.3f  %6.3f  %7.1f  %6.2f\n", j + 1,
                  model.jointNames()[static_cast<size_t>(j)].c_str(), model.positionLower()[j],
                  model.positionUpper()[j], model.velocityLimit()[j], model.torqueLimit()[j],
                  model.defaults().thresholds[j]);
    std::cout << line;
  }
  return 0;
}

}  // namespace proprio::cli
