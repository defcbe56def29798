// proprio train: the learned models from labelled recordings.
#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "commands.h"
#include "common.h"
#include "proprio/core/atomic_file.h"
#include "proprio/core/calibration.h"
#include "proprio/core/robot_model.h"
#include "proprio/train/learning.h"

namespace proprio::cli {
namespace {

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

}  // namespace

void addTrain(CLI::App& app, Commands& commands) {
  auto train = std::make_shared<LearnArgs>();
  auto* c_train = app.add_subcommand(
      "train",
      "Train the learned models on labelled recordings, split by trajectory: detectors "
      "(logistic regression, decision tree, kNN, SVM, MLP; Table 1), link isolation (Table 2), "
      "point (Table 3), hard/soft from the FFT (Fig. 8) and the event classes of Fig. 7; "
      "writes MODELDIR.");
  c_train->add_option("--data", train->data, "Labelled recording directories")->required();
  c_train->add_option("--out", train->out, "Model directory to write")->required();
  c_train->add_option("--robot", train->robot, "Robot model (default: the first recording's)");
  c_train->add_option("--calibration", train->calibration,
                      "Model-error calibration applied to the estimate (from proprio calibrate; "
                      "stored in model.json)");
  c_train->add_option("--seed", train->seed, "Seed of the split by trajectory")
      ->capture_default_str();
  c_train
      ->add_option("--estimator", train->estimator,
                   "The tau_ext the features come from: momentum (proprio's observer) or "
                   "robot (the recordings' tau_ext_robot)")
      ->check(CLI::IsMember({"momentum", "direct", "robot"}))
      ->capture_default_str();
  c_train->add_flag("--compress", train->compress,
                    "Write the models gzip-compressed (NAME.yml.gz), as the shipped defaults");
  commands.push_back({c_train, [train] { return runTrain(*train); }});
}

}  // namespace proprio::cli
