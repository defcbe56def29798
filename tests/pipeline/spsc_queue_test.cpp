// SpscQueue: first in first out, full and empty told apart, nothing lost or reordered between
// two threads, and pushing a CollisionEvent allocates nothing.
#include "proprio/pipeline/spsc_queue.h"

#include <gtest/gtest.h>

#include <thread>

#include "proprio/pipeline/pipeline.h"
#include "support/alloc_counter.h"

namespace proprio {
namespace {

TEST(SpscQueue, FirstInFirstOutAndFullIsSaid) {
  SpscQueue<int, 8> q;
  EXPECT_EQ(q.capacity(), 7u);
  EXPECT_TRUE(q.empty());
  int v = -1;
  EXPECT_FALSE(q.pop(v));
  for (int i = 0; i < 7; ++i) EXPECT_TRUE(q.push(i));
  EXPECT_FALSE(q.push(99));  // full: dropped, counted
  EXPECT_EQ(q.dropped(), 1u);
  for (int i = 0; i < 7; ++i) {
    ASSERT_TRUE(q.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_TRUE(q.empty());
  // Round the ring several times.
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE(q.push(i));
    ASSERT_TRUE(q.pop(v));
    EXPECT_EQ(v, i);
  }
}

TEST(SpscQueue, TwoThreadsLoseAndReorderNothing) {
  SpscQueue<long, 64> q;  // small: the producer meets a full queue often
  constexpr long kCount = 200000;
  std::thread producer([&] {
    for (long i = 0; i < kCount; ++i)
      while (!q.push(i)) std::this_thread::yield();
  });
  long expected = 0, v = 0;
  while (expected < kCount) {
    if (!q.pop(v)) {
      std::this_thread::yield();
      continue;
    }
    ASSERT_EQ(v, expected);
    ++expected;
  }
  producer.join();
  EXPECT_TRUE(q.empty());
}

TEST(NoAllocation, InSpscQueuePushOfACollisionEvent) {
  auto q = std::make_unique<SpscQueue<CollisionEvent, 16>>();
  CollisionEvent e;
  e.event.peak_tau_ext = JointVector::Constant(7, 1.5);
  e.located = true;
  e.estimate.link = 5;
  CollisionEvent out;
  size_t allocations = 0;
  {
    test::CountAllocations guard;
    for (int i = 0; i < 40; ++i) {
      e.event.id = i;
      q->push(e);
      if (i % 2) q->pop(out);
    }
    allocations = guard.count();
  }
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(out.estimate.link, 5);
  EXPECT_GT(q->dropped(), 0u);
}

}  // namespace
}  // namespace proprio
