#include "train/learn/learners.h"

#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

#include <filesystem>

#include "learned/features.h"
#include "proprio/core/error.h"
#include "proprio/train/learning.h"

namespace proprio::learn {
namespace fs = std::filesystem;

cv::Ptr<cv::ml::StatModel> makeLearner(const std::string& name) {
  using namespace cv::ml;
  if (name == "lr") {
    auto m = LogisticRegression::create();
    m->setLearningRate(0.1);
    m->setIterations(500);
    m->setRegularization(LogisticRegression::REG_L2);
    m->setTrainMethod(LogisticRegression::MINI_BATCH);
    m->setMiniBatchSize(256);
    return m;
  }
  if (name == "dtree") {
    auto m = DTrees::create();
    m->setMaxDepth(12);
    m->setMinSampleCount(20);
    m->setCVFolds(0);
    return m;
  }
  if (name == "knn") {
    auto m = KNearest::create();
    m->setDefaultK(7);
    m->setIsClassifier(true);
    return m;
  }
  if (name == "rf") {  // beyond the paper: a random forest of such trees
    auto m = RTrees::create();
    m->setMaxDepth(16);
    m->setMinSampleCount(10);
    m->setCalculateVarImportance(false);
    m->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, 60, 0.0));
    return m;
  }
  if (name == "svm") {
    auto m = SVM::create();
    m->setType(SVM::C_SVC);
    m->setKernel(SVM::RBF);
    m->setC(10.0);
    m->setGamma(1.0 / 15.0);
    m->setTermCriteria(
        cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 20000, 1e-3));
    return m;
  }
  auto m = ANN_MLP::create();  // "mlp"
  cv::Mat layers = (cv::Mat_<int>(1, 4) << 15, 32, 16, 2);
  m->setLayerSizes(layers);
  m->setActivationFunction(ANN_MLP::SIGMOID_SYM, 1.0, 1.0);
  m->setTrainMethod(ANN_MLP::RPROP);
  m->setTermCriteria(
      cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 300, 1e-5));
  return m;
}

// A model file of a set: NAME.yml or NAME.yml.gz (OpenCV reads and writes both); "" if absent.
std::string modelFile(const std::string& dir, const std::string& name) {
  for (const char* ext : {".yml", ".yml.gz"}) {
    const fs::path p = fs::path(dir) / (name + ext);
    if (fs::exists(p)) return p.string();
  }
  return "";
}

cv::Ptr<cv::ml::StatModel> loadLearner(const std::string& name, const std::string& path,
                                       int inputs) {
  return learn::loadDetector(name, path, inputs);
}

// Class 0/1 per row.
std::vector<char> predict(const std::string& name, const cv::Ptr<cv::ml::StatModel>& m,
                          const cv::Mat& X, double forest_share) {
  cv::Mat out;
  if (name == "rf") {
    // getVotes: row 0 the class labels, then per sample the trees' votes per class.
    cv::Mat votes;
    m.dynamicCast<cv::ml::RTrees>()->getVotes(X, votes, 0);
    int contact = -1;  // the column of class 1 (none: no tree ever says contact)
    for (int c = 0; c < votes.cols; ++c)
      if (votes.at<int>(0, c) == 1) contact = c;
    std::vector<char> cls(static_cast<size_t>(X.rows), 0);
    for (int r = 0; r < X.rows && contact >= 0; ++r) {
      double total = 0.0;
      for (int c = 0; c < votes.cols; ++c) total += votes.at<int>(r + 1, c);
      cls[static_cast<size_t>(r)] = votes.at<int>(r + 1, contact) > forest_share * total ? 1 : 0;
    }
    return cls;
  }
  if (name == "knn") {
    cv::Mat res;
    m.dynamicCast<cv::ml::KNearest>()->findNearest(X, 7, res);
    out = res;
  } else {
    m->predict(X, out);
  }
  std::vector<char> cls(static_cast<size_t>(X.rows));
  for (int r = 0; r < X.rows; ++r) {
    if (name == "mlp")
      cls[static_cast<size_t>(r)] = out.at<float>(r, 1) > out.at<float>(r, 0) ? 1 : 0;
    else if (out.type() == CV_32S)
      cls[static_cast<size_t>(r)] = out.at<int>(r, 0) > 0 ? 1 : 0;
    else
      cls[static_cast<size_t>(r)] = out.at<float>(r, 0) > 0.5f ? 1 : 0;
  }
  return cls;
}

cv::Ptr<cv::ml::ANN_MLP> hardnessNetwork(int inputs) {
  auto m = cv::ml::ANN_MLP::create();
  cv::Mat layers = (cv::Mat_<int>(1, 3) << inputs, 100, 2);  // the paper's: one hidden layer of 100
  m->setLayerSizes(layers);
  m->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 1.0, 1.0);
  m->setTrainMethod(cv::ml::ANN_MLP::RPROP);
  m->setTermCriteria(
      cv::TermCriteria(cv::TermCriteria::MAX_ITER + cv::TermCriteria::EPS, 300, 1e-5));
  return m;
}

std::vector<int> hardnessPredict(const cv::Ptr<cv::ml::StatModel>& m, const cv::Mat& X) {
  cv::Mat out;
  m->predict(X, out);
  std::vector<int> cls(static_cast<size_t>(X.rows));
  for (int r = 0; r < X.rows; ++r)
    cls[static_cast<size_t>(r)] = out.at<float>(r, 1) > out.at<float>(r, 0) ? 1 : 0;
  return cls;
}

double agreement(const std::vector<int>& a, const std::vector<int>& b) {
  if (a.empty()) return std::nan("");
  long ok = 0;
  for (size_t i = 0; i < a.size(); ++i) ok += a[i] == b[i];
  return static_cast<double>(ok) / static_cast<double>(a.size());
}

cv::Ptr<cv::ml::RTrees> eventForest() {
  auto f = cv::ml::RTrees::create();
  f->setMaxDepth(10);
  f->setMinSampleCount(3);
  f->setCalculateVarImportance(false);
  f->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, 100, 0.0));
  return f;
}

std::vector<int> forestPredict(const cv::Ptr<cv::ml::StatModel>& m, const cv::Mat& X) {
  std::vector<int> out(static_cast<size_t>(X.rows));
  if (X.rows == 0) return out;
  cv::Mat y;
  m->predict(X, y);
  for (int r = 0; r < X.rows; ++r)
    out[static_cast<size_t>(r)] = static_cast<int>(std::lround(y.at<float>(r, 0)));
  return out;
}

cv::Mat oneHot(const cv::Mat& labels, int classes, int offset) {
  cv::Mat r = cv::Mat::zeros(labels.rows, classes, CV_32F);
  for (int i = 0; i < labels.rows; ++i) r.at<float>(i, labels.at<int>(i, 0) - offset) = 1.f;
  return r;
}

}  // namespace proprio::learn

namespace proprio {

std::vector<std::string> detectionLearners() { return {"lr", "dtree", "knn", "svm", "mlp", "rf"}; }

}  // namespace proprio
