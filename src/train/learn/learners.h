// The learners of a model set: OpenCV ml models made, saved, loaded and run by name (the
// per-sample detectors, the isolation models, the hard/soft network, the event forests).
// Shared by training (trainer.cpp) and evaluation (set_evaluation.cpp); not installed.
#pragma once

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <array>
#include <string>
#include <vector>

namespace proprio::learn {

cv::Ptr<cv::ml::StatModel> makeLearner(const std::string& name);

/// A model file of a set: NAME.yml or NAME.yml.gz (OpenCV reads and writes both); "" if absent.
std::string modelFile(const std::string& dir, const std::string& name);

cv::Ptr<cv::ml::StatModel> loadLearner(const std::string& name, const std::string& path,
                                       int inputs);

/// Class 0/1 per row. `forest_share`: the random forest ("rf") calls contact where more than
/// this share of its trees vote contact (0.5: the majority, OpenCV's own predict).
std::vector<char> predict(const std::string& name, const cv::Ptr<cv::ml::StatModel>& m,
                          const cv::Mat& X, double forest_share = 0.5);

/// The detection forest's vote shares to choose from on the validation split (the first is the
/// majority vote).
inline const std::array<double, 5> kForestShares = {0.5, 0.6, 0.7, 0.8, 0.9};

cv::Ptr<cv::ml::ANN_MLP> hardnessNetwork(int inputs);

std::vector<int> hardnessPredict(const cv::Ptr<cv::ml::StatModel>& m, const cv::Mat& X);

double agreement(const std::vector<int>& a, const std::vector<int>& b);

cv::Ptr<cv::ml::RTrees> eventForest();

std::vector<int> forestPredict(const cv::Ptr<cv::ml::StatModel>& m, const cv::Mat& X);

// The per-sample isolation models of a set (Table 2), the forest beyond the paper's.
inline const std::array<const char*, 4> kIsolationModels = {"iso_dtree", "iso_knn", "iso_mlp",
                                                            "iso_rf"};

cv::Mat oneHot(const cv::Mat& labels, int classes, int offset);

}  // namespace proprio::learn
