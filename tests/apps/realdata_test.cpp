// The real Franka Panda recordings of ../shared/realdata/ (absent from a user's clone: skipped).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "apps/cli_helpers.h"

namespace proprio {
namespace {
namespace fs = std::filesystem;

TEST(RealPandaData, RobotEstimateDetectsTheTouches) {
  const fs::path root = fs::path(PROPRIO_TEST_SHARED_DIR) / "realdata";
  if (!fs::exists(root)) GTEST_SKIP() << root << " is absent (it is not part of a user's clone)";
  int recordings = 0;
  for (const auto& entry : fs::directory_iterator(root)) {
    if (!fs::exists(entry.path() / "meta.json")) continue;
    const auto r = test::runCli("detect --estimator robot --json --data " + entry.path().string());
    ASSERT_EQ(r.code, 0) << entry.path() << ": " << r.err;
    double recall = -1;
    const auto results = nlohmann::json::parse(r.out);
    for (const auto& row : results.at("rows"))
      if (row["metric"] == "event_recall") recall = row["value"].get<double>();
    EXPECT_GT(recall, 0.6) << entry.path();
    ++recordings;
  }
  EXPECT_GT(recordings, 0);
}

// Which link a person touched, from the robot's own estimate: the surface method (the noise
// measured on the quiet samples, Occam's link rule) against the paper's method, over all
// recordings. Measured: 84/91 against 59/91.
TEST(RealPandaData, SurfaceMethodFindsTheTouchedLink) {
  const fs::path root = fs::path(PROPRIO_TEST_SHARED_DIR) / "realdata";
  if (!fs::exists(root)) GTEST_SKIP() << root << " is absent (it is not part of a user's clone)";
  double right[2] = {0, 0};
  long total[2] = {0, 0};
  for (const auto& entry : fs::directory_iterator(root)) {
    if (!fs::exists(entry.path() / "meta.json")) continue;
    const auto r = test::runCli("localize --estimator robot --method both --json --data " +
                                entry.path().string());
    ASSERT_EQ(r.code, 0) << entry.path() << ": " << r.err;
    const auto results = nlohmann::json::parse(r.out);
    for (const auto& row : results.at("rows")) {
      if (row["metric"] != "link_accuracy") continue;
      const int m = row["method"] == "surface" ? 0 : 1;
      const long n = row["n"].get<long>();
      right[m] += row["value"].get<double>() * static_cast<double>(n);
      total[m] += n;
    }
  }
  ASSERT_GT(total[0], 0);
  ASSERT_EQ(total[0], total[1]);
  EXPECT_GE(right[0] / static_cast<double>(total[0]), 0.8);
  EXPECT_GT(right[0], right[1] + 0.1 * static_cast<double>(total[0]));
}

}  // namespace
}  // namespace proprio
