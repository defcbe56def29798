// Learned collision detection, link isolation and contact point (the paper's Tables 1-3):
// per-sample models from OpenCV's ml module (logistic regression, decision tree, kNN, SVM, MLP)
// on features of the external-torque estimate, trained and tested on splits by trajectory,
// never by frame.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "proprio/core/calibration.h"
#include "proprio/core/estimator.h"
#include "proprio/core/results.h"
#include "proprio/core/robot_model.h"

namespace proprio {

struct LearningOptions {
  std::uint64_t seed = 1;
  /// Trajectories go to train / validation / test by a seeded hash: these are the shares of
  /// train and validation (the rest is test).
  double train_share = 0.6, validation_share = 0.2;
  /// Training samples drawn (evenly over the training split) for each learner; kNN and the SVM
  /// take fewer, their cost grows faster with the data.
  std::size_t max_train_samples = 60000;
  std::size_t max_train_samples_knn_svm = 15000;
  /// The feature window: τ_ext now and its change over this many seconds.
  double window_s = 0.02;
  /// The external-torque estimate the features are computed from (momentum: proprio's
  /// observer; robot: the recording's tau_ext_robot, for data whose model-based estimate is
  /// off, such as the real Panda without its hand in the model).
  EstimatorKind estimator = EstimatorKind::kMomentum;
  /// Model-error calibration applied to the estimate (calibration.h; empty: none). train
  /// stores it in model.json, and evaluate applies the stored one unless it is given another.
  Calibration calibration;
  /// Choose the SVM's C and γ on the validation split (a grid of six: the most validation events
  /// found with no more validation false alarms than C = 10, γ = 1/15); false: that default.
  bool select_svm = true;
  /// Write the models gzip-compressed (NAME.yml.gz; about a fifth of the size).
  bool compress = false;
};

/// @return the names of the per-sample detectors trained, in order: lr, dtree, knn, svm, mlp
///   (the paper's Table 1), then rf (a random forest, beyond it)
std::vector<std::string> detectionLearners();

/// Builds the dataset from recordings, trains every detection learner, the isolation and point
/// models, the hard/soft networks and the event-class forests, on every core, and writes them
/// with model.json (docs/guide/formats.md) into a directory beside `out_dir` that replaces it only
/// once the set is complete and loads.
/// @param model the robot
/// @param dirs labelled recording directories
/// @param out_dir the model set's directory (new, empty, or a former set)
/// @param options split, estimator, calibration, sample limits, compression
/// @param progress if given, called with a message after each stage
/// @throws proprio::Error naming the recording or the directory on bad input, and when a task
///   has too few samples or classes to train (the former set is then left as it was)
void trainDetectors(const RobotModel& model, const std::vector<std::string>& dirs,
                    const std::string& out_dir, const LearningOptions& options,
                    const std::function<void(const std::string&)>& progress = {});

/// Evaluates the models of a set and the threshold method on the test split of the recordings:
/// detection frame accuracy and event figures, link accuracy, RMSE of l = s·L, hard/soft,
/// event classes.
/// @param model the robot
/// @param dirs labelled recording directories
/// @param models_dir the model set
/// @param progress if given, called with a message after each stage
/// @param all_test every sample of `dirs` is test data (recordings the models never saw, e.g.
///   real ones); the rows say split "all"
/// @param calibration when not null, replaces the set's own (e.g. real recordings of another
///   robot than the simulated one the set was trained on)
/// @param validation the validation split instead of the test split (rows say "validation"):
///   for choosing between variants of the models without looking at the test split
/// @return the result rows
/// @throws proprio::Error naming model.json (or a model file) for a set trained for another
///   robot or feature set, and naming the recording on bad input
std::vector<ResultRow> evaluateDetectors(
    const RobotModel& model, const std::vector<std::string>& dirs, const std::string& models_dir,
    const std::function<void(const std::string&)>& progress = {}, bool all_test = false,
    const Calibration* calibration = nullptr, bool validation = false);

}  // namespace proprio
