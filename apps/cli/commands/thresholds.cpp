// proprio thresholds: per-joint thresholds from free-motion recordings.
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "proprio/core/error.h"
#include "proprio/core/offline.h"
#include "proprio/core/parallel.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"

namespace proprio::cli {
namespace fs = std::filesystem;
namespace {

struct ThresholdArgs {
  std::vector<std::string> data;
  std::string robot;
  double skip_after_s = 0.3;
  double margin = 1.0;
  CommonDetectOptions common;
};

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
    warnIfModelMisfits(dir, rec, model, options.monitor);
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

}  // namespace

void addThresholds(CLI::App& app, Commands& commands) {
  auto thr = std::make_shared<ThresholdArgs>();
  auto* c_thr = app.add_subcommand(
      "thresholds",
      "The paper's rule for thresholds: per joint, the largest |tau_ext| seen without contact, "
      "over labelled recordings; prints it per recording and overall, and margin * overall as "
      "the suggested --thresholds.");
  c_thr->add_option("--data", thr->data, "Labelled recording directories")->required();
  c_thr->add_option("--robot", thr->robot, "Robot model overriding meta.json's");
  c_thr
      ->add_option("--skip-after", thr->skip_after_s,
                   "Seconds after each contact that are not counted (the estimate decays)")
      ->capture_default_str();
  c_thr->add_option("--margin", thr->margin, "Factor applied to the peaks for the suggestion")
      ->capture_default_str();
  addDetectorOptions(c_thr, thr->common);
  commands.push_back({c_thr, [thr] { return runThresholds(*thr); }});
}

}  // namespace proprio::cli
