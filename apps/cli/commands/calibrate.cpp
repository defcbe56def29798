// proprio calibrate: a model-error calibration from free motion.
#include <unistd.h>

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "common.h"
#include "proprio/core/atomic_file.h"
#include "proprio/core/calibration.h"
#include "proprio/core/offline.h"
#include "proprio/core/recording.h"
#include "proprio/core/robot_model.h"
#include "proprio/train/calibration_fit.h"

namespace proprio::cli {
namespace {

struct CalibrateArgs {
  std::vector<std::string> data;
  std::string robot;
  std::string out;
  double skip_after_s = 0.3;
  double holdout_share = 0.2;
  double ridge = 1e-6;
  int trim_rounds = 3;
  bool no_inertial = false;
  bool json = false;
  CommonDetectOptions common;
};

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

}  // namespace

void addCalibrate(CLI::App& app, Commands& commands) {
  auto cal = std::make_shared<CalibrateArgs>();
  auto* c_cal = app.add_subcommand(
      "calibrate",
      "Fit the model-error calibration (per link mass, first-moment and inertia corrections, per "
      "joint a torque offset) on contact-free motion, so that the corrected tau_ext vanishes "
      "without "
      "contact; reports the residual before and after on held-out trajectories and writes the "
      "calibration file for --calibration.");
  c_cal
      ->add_option("--data", cal->data,
                   "Recording directories (labelled: the samples without contact; unlabelled: "
                   "every sample, the outliers trimmed)")
      ->required();
  c_cal->add_option("--out", cal->out, "Calibration file to write (JSON)")->required();
  c_cal->add_option("--robot", cal->robot, "Robot model overriding meta.json's");
  c_cal
      ->add_option("--skip-after", cal->skip_after_s,
                   "Seconds after each contact (and after a reset) that are not used")
      ->capture_default_str();
  c_cal
      ->add_option("--holdout", cal->holdout_share,
                   "Share of trajectories held out to report the residual on unseen motion")
      ->capture_default_str();
  c_cal
      ->add_option("--ridge", cal->ridge,
                   "Ridge weight relative to the mean diagonal of the normal equations")
      ->capture_default_str();
  c_cal
      ->add_option("--trim-rounds", cal->trim_rounds,
                   "Unlabelled recordings: rounds of setting aside outliers (contacts) and "
                   "refitting")
      ->capture_default_str();
  c_cal->add_flag("--no-inertial", cal->no_inertial,
                  "Momentum estimator: correct gravity and offsets only, not the momentum terms");
  c_cal->add_flag("--json", cal->json, "stdout: the calibration file's content");
  addDetectorOptions(c_cal, cal->common);
  c_cal->remove_option(c_cal->get_option("--calibration"));  // the fit starts from the model
  commands.push_back({c_cal, [cal] { return runCalibrate(*cal); }});
}

}  // namespace proprio::cli
