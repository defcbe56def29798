// proprio detect: the threshold detector over a recording.
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "common.h"
#include "proprio/core/atomic_file.h"
#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/core/results.h"
#include "proprio/core/robot_model.h"
#include "proprio/train/evaluation.h"

namespace proprio::cli {
namespace {

struct DetectArgs {
  std::string data;
  std::string robot;  // override meta.json's robot
  std::string events_file;
  std::string trace_file;
  int trace_digits = 5;  // significant digits of tau_ext in the trace
  bool json = false;
  CommonDetectOptions common;
};

int runDetect(const DetectArgs& a) {
  refuseInputAsOutput("--events", a.events_file, {a.data, a.common.calibration});
  refuseInputAsOutput("--trace", a.trace_file, {a.data, a.common.calibration, a.events_file});
  const Recording rec = loadWithProgress(a.data);
  const RobotModel model = robotFor(a.data, rec, a.robot);
  OfflineOptions options = makeOptions(model, a.common, rec.meta.rate_hz);
  checkEstimatorInputs(a.data, rec, options);
  warnIfModelMisfits(a.data, rec, model, options.monitor);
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
    writeFileAtomically(a.trace_file, text);
  }
  const std::string method = std::string("threshold");
  const double t_last = rec.samples.back().t;
  std::string lines;
  for (const Event& e : r.events)
    lines += eventToJson(e, model.dof(), method, a.common.estimator,
                         options.monitor.detector.continuous_after_s, t_last) +
             "\n";
  if (!a.events_file.empty()) writeFileAtomically(a.events_file, lines);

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

}  // namespace

void addDetect(CLI::App& app, Commands& commands) {
  auto detect = std::make_shared<DetectArgs>();
  auto* c_detect = app.add_subcommand(
      "detect",
      "Run the threshold detector over a recording. stdout: events as JSON Lines (or, with "
      "--json, the results object); stderr: a summary.");
  c_detect->add_option("--data", detect->data, "Recording directory (meta.json + samples.csv)")
      ->required();
  c_detect->add_option("--robot", detect->robot,
                       "Robot model overriding meta.json's: built-in name or .xml/.urdf path");
  c_detect->add_option("--events", detect->events_file,
                       "Also write the events (JSON Lines) to this file");
  c_detect->add_option("--trace", detect->trace_file,
                       "Write a per-sample CSV: t, tau_ext1..n (N*m), in_collision, link");
  c_detect
      ->add_option("--trace-digits", detect->trace_digits,
                   "Significant digits of tau_ext in --trace (17: exact doubles)")
      ->capture_default_str();
  c_detect->add_flag("--json", detect->json,
                     "stdout carries only the results object (events go to --events FILE)");
  addDetectorOptions(c_detect, detect->common);
  commands.push_back({c_detect, [detect] { return runDetect(*detect); }});
}

}  // namespace proprio::cli
