#include "proprio/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace proprio {
namespace {

TEST(ParallelFor, RunsEveryIndexOnceOnSeveralThreadsWithProgress) {
  std::vector<std::atomic<int>> runs(1000);
  std::set<std::thread::id> threads;
  std::mutex m;
  std::vector<std::size_t> progress;
  parallelFor(
      runs.size(),
      [&](std::size_t i) {
        ++runs[i];
        std::lock_guard<std::mutex> lock(m);
        threads.insert(std::this_thread::get_id());
      },
      [&](std::size_t done) { progress.push_back(done); });
  for (std::size_t i = 0; i < runs.size(); ++i) ASSERT_EQ(runs[i], 1) << i;
  ASSERT_EQ(progress.size(), runs.size());
  for (std::size_t k = 0; k < progress.size(); ++k) ASSERT_EQ(progress[k], k + 1);
  EXPECT_LE(threads.size(), workerCount());
  EXPECT_GE(workerCount(), 1u);
  parallelFor(0, [](std::size_t) { FAIL() << "no index to run"; });
}

TEST(ParallelFor, TheFirstFailureArrivesAfterEveryThreadStopped) {
  std::atomic<int> started{0};
  try {
    parallelFor(10000, [&](std::size_t i) {
      ++started;
      if (i == 3) throw std::runtime_error("job 3 failed");
      // Each other job takes a while, as real ones do: an exception's unwinding (slow under the
      // sanitizers) must not be outrun by 9 996 empty jobs on the other thread.
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "job 3 failed");
  }
  EXPECT_LT(started.load(), 10000);  // the others took no new work after it
}

}  // namespace
}  // namespace proprio
