// proprio localize: contact link, point and force of each event.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "proprio/analysis.h"
#include "proprio/atomic_file.h"
#include "proprio/calibration.h"
#include "proprio/dynamics.h"
#include "proprio/error.h"
#include "proprio/evaluation.h"
#include "proprio/events_json.h"
#include "proprio/localization.h"
#include "proprio/offline.h"
#include "proprio/paper.h"
#include "proprio/parallel.h"
#include "proprio/recording.h"
#include "proprio/robot_model.h"
#include "proprio/skeleton.h"

#include <nlohmann/json.hpp>

namespace proprio::cli {
namespace fs = std::filesystem;
namespace {

struct LocalizeArgs {
  std::vector<std::string> data;
  std::string robot;
  std::string method = "surface";  // paper, surface, both
  std::string events_file;
  bool json = false;
  bool track = false;
  bool streaming = false;  // each event's estimate from the streaming pipeline (EventLocalizer)
  double friction = LocalizerOptions{}.friction;
  double tangential_penalty = LocalizerOptions{}.tangential_penalty;
  double distal_floor_nm = LocalizerOptions{}.distal_floor_nm;
  double link_tolerance = LocalizerOptions{}.link_tolerance;
  double posterior_temperature = LocalizerOptions{}.posterior_temperature;
  double min_joint_noise = LocalizerOptions{}.min_joint_noise_nm;
  std::vector<double> joint_noise;  // LocalizerOptions::joint_noise_nm; empty: the default
  bool oracle_torque = false;       // localize from the labels' exact J(p)^T F (a diagnostic bound)
  double average_ms = 20.0;         // tau_ext averaged over +-this around the torque peak
  // The mean tau_ext over baseline_ms before an event, ending baseline_gap_ms before its start,
  // is subtracted.
  double baseline_ms = 1000.0 * TorqueBaseline{}.window_s;
  double baseline_gap_ms = 1000.0 * TorqueBaseline{}.gap_s;
  double rise_window_ms = 1000.0 * RiseOptions{}.window_s;    // the rise's peak within this
  double hard_rise_ms = 1000.0 * RiseOptions{}.hard_below_s;  // hard: a faster rise
  double relative_noise = LocalizerOptions{}.relative_noise;
  double link_temperature = LocalizerOptions{}.link_temperature;
  double force_scale = LocalizerOptions{}.force_scale_n;
  bool calibrate_held_out = false;  // each recording with a calibration fitted on the others
  // Each recording with the relative noise of these chosen on the others (empty: relative_noise).
  std::vector<double> relative_noise_held_out;
  CommonDetectOptions common;
};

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
  if (labelled && run.spread_evaluated > 0)
    out << ", point within 2 point_sd " << run.within_2sd << " of " << run.spread_evaluated;
  out << "; " << fmt("%.0f", run.us_median) << " us per estimate (p95 " << fmt("%.0f", run.us_p95)
      << ", max " << fmt("%.0f", run.us_max) << ")\n";
  const auto& c = run.rise_confusion;
  if (labelled && c[0][0] + c[0][1] + c[1][0] + c[1][1] > 0)
    out << "localize: hard/soft by the rise (hard under --hard-rise): "
        << fmt("%.3f", run.rise_hardness_accuracy) << " (balanced "
        << fmt("%.3f", run.rise_hardness_balanced) << "); hard called hard " << c[0][0] << " of "
        << c[0][0] + c[0][1] << ", soft called soft " << c[1][1] << " of " << c[1][0] + c[1][1]
        << "\n";
  // Per true link, where its events went (the links that had any).
  for (size_t k = 1; k < run.confusion.size(); ++k) {
    int total = 0;
    for (int c : run.confusion[k]) total += c;
    if (total == 0) continue;
    out << "  true link " << k << " (" << total << "): as";
    for (size_t m = 1; m < run.confusion[k].size(); ++m)
      if (run.confusion[k][m] > 0) out << " " << m << ":" << run.confusion[k][m];
    if (k < run.rmse_point_cm_by_link.size() && std::isfinite(run.rmse_point_cm_by_link[k])) {
      out << "; point RMSE " << fmt("%.1f", run.rmse_point_cm_by_link[k]) << " cm";
      if (k < run.rmse_point_cm_by_link_right.size() &&
          std::isfinite(run.rmse_point_cm_by_link_right[k]))
        out << " (" << fmt("%.1f", run.rmse_point_cm_by_link_right[k]) << " cm on the "
            << run.point_err2_by_link_right[k].size() << " given link " << k << ")";
    }
    out << "\n";
  }
  return out.str();
}

// One recording loaded and its events detected, with what localizing them needs: the first
// stage of localizeRecording. The localizer's options (the relative noise among them) change
// only the second, so a recording localized with several of them is detected once.
struct DetectedRecording {
  std::string dir;
  Recording rec;
  RobotModel model;
  OfflineOptions options;
  OfflineResult det;
  EventTorqueOptions torque;
  JointVector quiet_rms;   // τ_ext's noise per joint on the quiet samples (before --oracle-torque)
  JointVector thresholds;  // the monitor's, to find each event's torque peak
};

EventTorqueOptions eventTorqueOptions(const LocalizeArgs& a, const MonitorOptions& monitor) {
  EventTorqueOptions torque;
  torque.average_s = a.average_ms / 1000.0;
  torque.baseline = {a.baseline_ms / 1000.0, a.baseline_gap_ms / 1000.0};
  torque.track = a.track;
  torque.rise.window_s = a.rise_window_ms / 1000.0;
  torque.rise.hard_below_s = a.hard_rise_ms / 1000.0;
  torque.rise.observer_gain = a.oracle_torque ? 0.0 : observerLagGain(monitor);
  return torque;
}

// --oracle-torque: the labelled contact's own joint torque (the largest-force contact when there
// are several) in place of the estimate; zero without contact.
void useOracleTorque(const std::string& dir, const Recording& rec, const RobotModel& model,
                     OfflineResult& det) {
  if (!rec.meta.labelled)
    throw Error((fs::path(dir) / "meta.json").string() +
                ": --oracle-torque needs labelled contact points and forces");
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

// `held_out`: a calibration to use in place of --calibration's (fitted without this recording);
// `need_labels`: refuse an unlabelled recording (naming its meta.json) before detecting.
DetectedRecording detectRecording(const LocalizeArgs& a, const std::string& dir, bool show_progress,
                                  const Calibration* held_out, const char* need_labels = nullptr) {
  Recording rec = show_progress ? loadWithProgress(dir) : Recording::load(dir);
  if (need_labels && !rec.meta.labelled)
    throw Error((fs::path(dir) / "meta.json").string() + ": " + need_labels +
                " scores links against the labels; this recording has none");
  const RobotModel model = robotFor(dir, rec, a.robot);
  OfflineOptions options = makeOptions(model, a.common, rec.meta.rate_hz);
  if (held_out) options.monitor.calibration = *held_out;
  checkEstimatorInputs(dir, rec, options);
  warnIfModelMisfits(dir, rec, model, options.monitor);
  options.keep_tau_ext = true;
  OfflineResult det = show_progress ? runWithProgress(model, rec, options, "detecting")
                                    : runOffline(model, rec, options);
  const EventTorqueOptions torque = eventTorqueOptions(a, options.monitor);
  const JointVector quiet_rms = quietTorqueRms(rec, det, 0.3, 200, torque.baseline);
  if (a.oracle_torque) useOracleTorque(dir, rec, model, det);
  const JointVector th = withModelDefaults(model, options.monitor.detector).thresholds;
  return {dir, std::move(rec), model, options, std::move(det), torque, quiet_rms, th};
}

LocalizerOptions localizerOptions(const LocalizeArgs& a, double relative_noise) {
  LocalizerOptions lo;
  lo.friction = a.friction;
  lo.tangential_penalty = a.tangential_penalty;
  lo.distal_floor_nm = a.distal_floor_nm;
  lo.link_tolerance = a.link_tolerance;
  lo.posterior_temperature = a.posterior_temperature;
  lo.min_joint_noise_nm = a.min_joint_noise;
  lo.relative_noise = relative_noise;
  lo.link_temperature = a.link_temperature;
  lo.force_scale_n = a.force_scale;
  return lo;
}

// The joint noise the link choice is given: --joint-noise, else the recording's quiet RMS
// (written to the summary).
void setJointNoise(const LocalizeArgs& a, const DetectedRecording& d, LocalizerOptions& lo,
                   std::ostringstream& summary) {
  const int dof = d.model.dof();
  if (a.joint_noise.empty() && d.quiet_rms.size() == dof) {
    lo.joint_noise_nm = d.quiet_rms;
    summary << "localize: tau_ext noise per joint (RMS over the samples 0.3 s or more from "
               "any event"
            << (a.baseline_ms > 0.0 ? ", less its baseline" : "") << "), N*m:";
    for (int j = 0; j < dof; ++j) summary << " " << fmt("%.3f", d.quiet_rms[j]);
    summary << "\n";
  }
  if (!a.joint_noise.empty()) {
    if (static_cast<int>(a.joint_noise.size()) != dof)
      throw Error("--joint-noise: " + std::to_string(a.joint_noise.size()) + " values for a " +
                  std::to_string(dof) + "-joint robot (" + d.dir + ")");
    lo.joint_noise_nm.resize(dof);
    for (int j = 0; j < dof; ++j) lo.joint_noise_nm[j] = a.joint_noise[static_cast<size_t>(j)];
  }
}

// The events of run as JSON Lines; `tag_events`: each names its recording (several recordings).
std::string eventLines(const LocalizeArgs& a, const DetectedRecording& d, LocalizationMethod method,
                       const LocalizationRun& run, bool tag_events) {
  std::string lines;
  const double t_last = d.rec.samples.back().t;
  for (size_t i = 0; i < d.det.events.size(); ++i) {
    const ContactEstimate* est = i < run.estimates.size() ? &run.estimates[i] : nullptr;
    // No learned models here: the hardness is the rise's (under --hard-rise: hard).
    const EventClasses classes = riseClasses(est, d.torque.rise);
    std::string line =
        eventToJson(d.det.events[i], d.model.dof(), toString(method), a.common.estimator,
                    d.options.monitor.detector.continuous_after_s, t_last, est, &classes);
    if (tag_events) {
      nlohmann::json j = nlohmann::json::parse(line);
      j["recording"] = d.dir;
      line = j.dump();
    }
    lines += line + "\n";
  }
  return lines;
}

// --streaming: the recording through the streaming pipeline with `method`, its noise measured
// causally on the quiet samples (the whole recording's quiet RMS is not known to a stream), each
// event's estimate its final one; scored as localizeEvents scores its own. The events' lines are
// the stream's.
LocalizationRun localizeStreaming(const LocalizeArgs& a, const DetectedRecording& d,
                                  LocalizationMethod method, const LocalizerOptions& lo,
                                  std::string* lines, bool tag_events) {
  PipelineOptions po;
  po.monitor = d.options.monitor;
  po.localizer.method = method;
  po.localizer.localizer = lo;
  po.localizer.average_s = d.torque.average_s;
  po.localizer.baseline = d.torque.baseline;
  po.localizer.rise = d.torque.rise;
  AnalysisOptions ao;
  ao.reset_gap_s = d.options.reset_gap_s;
  ao.keep_tau_ext = true;
  const RecordingAnalysis r = analyzeRecording(d.model, d.rec, po, ao);
  if (lines) {
    const double t_last = d.rec.samples.back().t;
    for (size_t i = 0; i < r.events.size(); ++i) {
      std::string line = eventToJson(r.events[i], d.model.dof(), toString(method),
                                     a.common.estimator, po.monitor.detector.continuous_after_s,
                                     t_last, &r.estimates[i], &r.classes[i]);
      if (tag_events) {
        nlohmann::json j = nlohmann::json::parse(line);
        j["recording"] = d.dir;
        line = j.dump();
      }
      *lines += line + "\n";
    }
  }
  return scoreEstimates(d.model, d.rec, static_cast<long>(r.events.size()), r.estimates, r.tau_ext,
                        d.torque.rise);
}

// The second stage: the detected events localized by every --method, with this relative noise.
LocalizedRecording localizeDetected(const LocalizeArgs& a, const DetectedRecording& d,
                                    bool show_progress, bool tag_events, double relative_noise) {
  LocalizedRecording out;
  out.scenario = d.rec.meta.scenario;
  out.labelled = d.rec.meta.labelled;
  LocalizerOptions lo = localizerOptions(a, relative_noise);
  std::ostringstream summary;
  if (a.data.size() > 1) summary << "localize: " << d.dir << "\n";
  if (a.streaming) {
    if (!a.joint_noise.empty())
      setJointNoise(a, d, lo, summary);  // the noise before it is measured
    const std::vector<LocalizationMethod> methods = localizeMethods(a.method);
    for (size_t mi = 0; mi < methods.size(); ++mi) {
      out.runs.push_back(
          localizeStreaming(a, d, methods[mi], lo, mi == 0 ? &out.lines : nullptr, tag_events));
      summary << "(streaming) "
              << runSummaryLine(methods[mi], out.runs.back(), d.rec.meta.labelled);
    }
    out.summary = summary.str();
    return out;
  }
  setJointNoise(a, d, lo, summary);
  const std::vector<LocalizationMethod> methods = localizeMethods(a.method);
  for (size_t mi = 0; mi < methods.size(); ++mi) {
    const LocalizationMethod method = methods[mi];
    std::unique_ptr<Progress> p;
    if (show_progress)
      p = std::make_unique<Progress>(std::string("localizing (") + toString(method) + ")");
    out.runs.push_back(localizeEvents(d.model, d.rec, d.det, d.thresholds, method, lo, d.torque));
    if (p) p->done();
    if (mi == 0) out.lines = eventLines(a, d, method, out.runs.back(), tag_events);
    summary << runSummaryLine(method, out.runs.back(), d.rec.meta.labelled);
  }
  out.summary = summary.str();
  return out;
}

// `held_out`: a calibration to use in place of --calibration's (fitted without this recording).
LocalizedRecording localizeRecording(const LocalizeArgs& a, const std::string& dir,
                                     bool show_progress, bool tag_events,
                                     const Calibration* held_out = nullptr) {
  const DetectedRecording d = detectRecording(a, dir, show_progress, held_out);
  return localizeDetected(a, d, show_progress, tag_events, a.relative_noise);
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
    if (run.spread_evaluated > 0)
      add("localization", "point_within_2sd", run.within_2sd_fraction, std::nullopt,
          run.spread_evaluated);
    const auto& c = run.rise_confusion;
    const long rise_n = c[0][0] + c[0][1] + c[1][0] + c[1][1];
    if (rise_n > 0) {
      add("classification", "hardness_by_rise_accuracy", run.rise_hardness_accuracy, std::nullopt,
          rise_n);
      add("classification", "hardness_by_rise_balanced", run.rise_hardness_balanced, std::nullopt,
          rise_n);
    }
    add("localization", "force_angle_deg_median", run.force_angle_deg_median, std::nullopt,
        run.point_evaluated);
    for (size_t k = 1; k < run.rmse_point_cm_by_link.size(); ++k)
      if (!run.point_err2_by_link[k].empty())
        add("localization", "rmse_point_cm_link" + std::to_string(k), run.rmse_point_cm_by_link[k],
            std::nullopt, static_cast<long>(run.point_err2_by_link[k].size()));
    for (size_t k = 1; k < run.rmse_point_cm_by_link_right.size(); ++k)
      if (!run.point_err2_by_link_right[k].empty())
        add("localization", "rmse_point_cm_link" + std::to_string(k) + "_right_link",
            run.rmse_point_cm_by_link_right[k], std::nullopt,
            static_cast<long>(run.point_err2_by_link_right[k].size()));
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

using CalibrationFor = std::function<const Calibration*(size_t)>;

// Every recording of --data localized: one at a time with a progress bar, or several on both
// cores, one recording each (timing figures then share the machine, as they would beside a
// control loop); `report`: each one's summary on stderr as it finishes.
std::vector<LocalizedRecording> localizeAll(const LocalizeArgs& a,
                                            const CalibrationFor& calibration_for, bool report) {
  std::vector<LocalizedRecording> done(a.data.size());
  if (a.data.size() == 1) {
    done[0] = localizeRecording(a, a.data[0], report, false, calibration_for(0));
    if (report) std::cerr << done[0].summary;
    return done;
  }
  std::mutex io;
  size_t finished = 0;
  parallelFor(a.data.size(), [&](size_t i) {
    done[i] = localizeRecording(a, a.data[i], false, true, calibration_for(i));
    if (!report) return;
    std::lock_guard<std::mutex> lock(io);
    std::cerr << done[i].summary << "localize: " << ++finished << "/" << a.data.size()
              << " recordings\n";
  });
  return done;
}

// For --relative-noise-held-out: each recording localized with the relative noise that, of the
// candidates, does best by the link (bestByLink) on the other recordings' events. With
// --calibrate-held-out the others are scored with the same calibration as the recording (fitted
// without it), so that nothing of the recording enters the choice. Each recording is detected
// once per calibration (the relative noise changes only the localization), and localized with
// every candidate before the next is detected: two recordings in memory at a time, as without
// the option.
std::vector<LocalizedRecording> localizeWithHeldOutNoise(const LocalizeArgs& a,
                                                         const std::vector<Calibration>& held_out) {
  const size_t n = a.data.size();
  const std::vector<double>& grid = a.relative_noise_held_out;
  if (n < 2)
    throw Error("--relative-noise-held-out: needs two or more --data recordings, got " +
                std::to_string(n));
  const size_t folds = held_out.empty() ? 1 : n;
  // passes[f][c][r]: recording r localized with candidate c and fold f's calibration.
  std::vector<std::vector<std::vector<LocalizedRecording>>> passes(folds);
  std::mutex io;
  size_t finished = 0;
  for (size_t f = 0; f < folds; ++f) {
    std::cerr << "localize: " << n << " recordings with " << grid.size() << " relative noises"
              << (held_out.empty() ? "" : " (calibration without " + a.data[f] + ")") << "\n";
    passes[f].assign(grid.size(), std::vector<LocalizedRecording>(n));
    parallelFor(n, [&](size_t r) {
      const DetectedRecording d =
          detectRecording(a, a.data[r], false, held_out.empty() ? nullptr : &held_out[f],
                          "--relative-noise-held-out");
      for (size_t c = 0; c < grid.size(); ++c)
        passes[f][c][r] = localizeDetected(a, d, false, true, grid[c]);
      std::lock_guard<std::mutex> lock(io);
      std::cerr << "localize: " << ++finished << "/" << folds * n << " recordings\n";
    });
  }
  std::vector<LocalizedRecording> out(n);
  for (size_t i = 0; i < n; ++i) {
    const auto& pass = passes[held_out.empty() ? 0 : i];
    std::vector<LocalizationRun> candidates;
    for (size_t c = 0; c < grid.size(); ++c) {
      std::vector<LocalizationRun> others;
      for (size_t r = 0; r < n; ++r)
        if (r != i) others.push_back(pass[c][r].runs.front());
      candidates.push_back(combineRuns(others));
    }
    const size_t best = bestByLink(candidates);
    out[i] = pass[best][i];
    std::ostringstream line;
    line << "localize: " << a.data[i] << ": relative noise " << grid[best]
         << " chosen on the other recordings (link right for";
    for (size_t c = 0; c < grid.size(); ++c)
      line << (c ? "," : "") << " " << candidates[c].link_right << " at " << grid[c];
    line << " of " << candidates[best].evaluated << ")\n";
    out[i].summary = line.str() + out[i].summary;
    std::cerr << out[i].summary;
  }
  return out;
}

int runLocalize(const LocalizeArgs& a) {
  if (a.streaming && (a.method == "event" || a.method == "all"))
    throw Error(
        "--streaming: the streaming pipeline localizes with the surface or the paper "
        "method, not --method " +
        a.method);
  {
    std::vector<std::string> inputs = a.data;
    inputs.push_back(a.common.calibration);
    refuseInputAsOutput("--events", a.events_file, inputs);
  }
  const std::vector<Calibration> held_out =
      a.calibrate_held_out ? heldOutCalibrations(a) : std::vector<Calibration>{};
  const bool several = a.data.size() > 1;
  const std::vector<LocalizedRecording> done =
      a.relative_noise_held_out.empty()
          ? localizeAll(
                a, [&](size_t i) { return held_out.empty() ? nullptr : &held_out[i]; }, true)
          : localizeWithHeldOutNoise(a, held_out);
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
  if (!a.events_file.empty()) writeFileAtomically(a.events_file, lines);
  if (a.json)
    writeResults(std::cout, rows);
  else
    std::cout << lines;
  return 0;
}

// The surface method's options (LocalizerOptions): the force model, the link choice and the
// noise it is made in.
void addLocalizerOptions(CLI::App* c, LocalizeArgs& a) {
  c->add_option("--relative-noise", a.relative_noise,
                "Surface method: an error of tau_ext in proportion to each joint's torque "
                "(0.1 = 10 %), added to the joint noise for the link choice and the point")
      ->capture_default_str();
  c->add_option("--link-temperature", a.link_temperature,
                "Surface and event methods: the temperature T of the link probabilities, "
                "exp(-(chi^2_k - chi^2_min) / 2T) (the events' link_probabilities)")
      ->capture_default_str();
  c->add_option("--force-scale", a.force_scale,
                "Surface and event methods: a Gaussian prior on the contact force, its scale in "
                "N (a point whose torques need an implausible force fits worse; 0: none)")
      ->capture_default_str();
  c->add_option("--tangential-penalty", a.tangential_penalty,
                "With --friction: penalty on the tangential force, relative to the Jacobian's "
                "scale (0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--distal-floor", a.distal_floor_nm,
                "Surface and event methods: the most distal joint with |tau_ext| above this "
                "(N*m) bounds the contact's link from below")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--link-tolerance", a.link_tolerance,
                "Surface method: choose the most proximal link whose best fit's chi^2 (in "
                "units of --joint-noise) is within this of the best fit's (0: the best fit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--posterior-temperature", a.posterior_temperature,
                "Surface method: report the mean of the chosen link's candidate points "
                "weighted by exp(-(chi^2 - chi^2_min) / 2T), moved onto the surface (where "
                "several points fit, their middle is nearer on average; 0: the best fit)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--min-joint-noise", a.min_joint_noise,
                "Surface method: no joint's noise below this, N*m, however it was measured "
                "(0: none)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  c->add_option("--joint-noise", a.joint_noise,
                "Surface method: per joint noise of tau_ext, N*m, comma-separated, for "
                "--link-tolerance (default: --distal-floor / 2 for every joint)")
      ->delimiter(',')
      ->check(CLI::PositiveNumber);
  c->add_option("--friction", a.friction,
                "Surface method: friction coefficient of the force cone (0: normal force)")
      ->capture_default_str();
}

}  // namespace

void addLocalize(CLI::App& app, Commands& commands) {
  auto loc = std::make_shared<LocalizeArgs>();
  auto* c_loc = app.add_subcommand(
      "localize",
      "Detect every contact of one or more recordings and estimate where and how hard it hit "
      "(at each event's torque peak). stdout: the events as JSON Lines with point, force, s and "
      "link; with --json, the results object (point and force errors, link accuracy, time per "
      "estimate; per scenario with several recordings); stderr: a summary.");
  c_loc
      ->add_option("--data", loc->data,
                   "Recording directories; with several, the results per scenario (their "
                   "recordings combined) and over all, and each event tagged with its recording")
      ->required();
  c_loc->add_option("--robot", loc->robot, "Robot model overriding meta.json's");
  c_loc
      ->add_option("--method", loc->method,
                   "surface (proprio's: the collision surface, the force solved in closed form), "
                   "event (surface, fitted over up to 9 samples of each event), paper (the "
                   "skeleton line, DIRECT-L + BOBYQA), both (surface and paper) or all "
                   "(events on stdout from the first)")
      ->check(CLI::IsMember({"paper", "surface", "event", "both", "all"}))
      ->capture_default_str();
  c_loc->add_option("--events", loc->events_file, "Also write the events to this file");
  c_loc->add_flag("--json", loc->json, "stdout carries only the results object");
  c_loc
      ->add_option("--average", loc->average_ms,
                   "Estimate from the mean tau_ext over +-this many ms around the torque peak "
                   "(0: the peak sample alone)")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  c_loc
      ->add_option("--baseline", loc->baseline_ms,
                   "Subtract from each event's tau_ext its mean over this many ms before the "
                   "event (the pose's offset: the model's error, not the contact's torque; 0: "
                   "none); the noise per joint is then measured on tau_ext minus that baseline")
      ->capture_default_str();
  c_loc
      ->add_option("--baseline-gap", loc->baseline_gap_ms,
                   "The --baseline window ends this many ms before the event's first sample "
                   "over threshold (the contact's rise comes before it)")
      ->capture_default_str();
  c_loc
      ->add_option("--rise-window", loc->rise_window_ms,
                   "Each event's rise (rise_s) goes to its running torque peak's first plateau "
                   "(30 ms without 10 % more), or to its peak this many ms after its first "
                   "sample over threshold if sooner")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  c_loc
      ->add_option("--hard-rise", loc->hard_rise_ms,
                   "Hard/soft by the rise, each event's hardness (hardness_from: rise) and its "
                   "score against the labels: hard when an event's rise is under this many ms "
                   "(the simulator's force pushes: 40)")
      ->check(CLI::Range(0.0, 10000.0))
      ->capture_default_str();
  addLocalizerOptions(c_loc, *loc);
  c_loc->add_flag("--oracle-torque", loc->oracle_torque,
                  "Diagnostic: detect as usual, but localize from the exact joint torque of the "
                  "labelled contact, J(p)^T F, noise- and model-error-free: what the torques can "
                  "tell at all");
  c_loc->add_flag("--calibrate-held-out", loc->calibrate_held_out,
                  "With several recordings: localize each with a model-error calibration fitted "
                  "on all the others (leave one recording out; as proprio calibrate --holdout "
                  "0), so that no recording is scored with a correction fitted on it");
  c_loc
      ->add_option("--relative-noise-held-out", loc->relative_noise_held_out,
                   "With several labelled recordings: localize each with the --relative-noise, "
                   "of these (comma-separated), that gives the most right links (of the first "
                   "--method) on all the "
                   "others (ties: the lower log loss of the true link, then the first listed), "
                   "so that no recording is scored with a value chosen on it (leave one "
                   "recording out; with --calibrate-held-out, the others scored with the "
                   "recording's own held-out calibration)")
      ->delimiter(',')
      ->excludes("--relative-noise");
  c_loc->add_flag("--track", loc->track,
                  "Surface method: also estimate every sample of each contact, warm-started "
                  "(for the time per estimate while a contact lasts)");
  c_loc
      ->add_flag("--streaming", loc->streaming,
                 "Localize each event as the streaming pipeline does (the ROS node, the closed "
                 "loop): the tau_ext noise measured causally on the quiet samples so far, each "
                 "event's final estimate at its torque peak when it ends; scored the same way. "
                 "Surface and paper methods")
      ->excludes("--oracle-torque")
      ->excludes("--track");
  addDetectorOptions(c_loc, loc->common);
  commands.push_back({c_loc, [loc] { return runLocalize(*loc); }});
}

}  // namespace proprio::cli
