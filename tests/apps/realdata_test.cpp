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

}  // namespace
}  // namespace proprio
