#include "roterr/framework/parallel_for.h"

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace roterr {
namespace {

// Every index runs exactly once, for any number of threads and chunk size.
TEST(ParallelForTest, RunsEveryIndexOnce) {
  for (int jobs : {1, 2, 7})
    for (size_t chunk : {1, 4, 100}) {
      std::vector<std::atomic<int>> seen(1000);
      ParallelFor(seen.size(), jobs, [&](size_t i) { ++seen[i]; }, nullptr, chunk);
      for (size_t i = 0; i < seen.size(); ++i)
        ASSERT_EQ(seen[i].load(), 1) << "index " << i << ", jobs " << jobs << ", chunk " << chunk;
    }
  ParallelFor(0, 2, [](size_t) { FAIL() << "no task for n = 0"; });
}

// The first exception stops the handing out and reaches the caller. The
// other tasks take 50 us each, so the other thread cannot run all 20,000
// (a second) before the failing one has stopped it, however the threads
// are scheduled.
TEST(ParallelForTest, TheFirstExceptionStopsTheRestAndIsRethrown) {
  std::atomic<int> ran{0};
  EXPECT_THROW(ParallelFor(20000, 2,
                           [&](size_t i) {
                             ++ran;
                             if (i == 10) throw std::runtime_error("task 10");
                             std::this_thread::sleep_for(std::chrono::microseconds(50));
                           }),
               std::runtime_error);
  EXPECT_LT(ran.load(), 20000);
}

// A stop flag set by a task (as a signal handler sets it) ends the loop
// without an exception.
TEST(ParallelForTest, AStopFlagEndsTheLoop) {
  std::atomic<bool> stop{false};
  std::atomic<int> ran{0};
  ParallelFor(
      20000, 2,
      [&](size_t i) {
        ++ran;
        if (i == 50) stop = true;
        std::this_thread::sleep_for(std::chrono::microseconds(50));
      },
      &stop);
  EXPECT_LT(ran.load(), 20000);
  EXPECT_GE(ran.load(), 1);
}

}  // namespace
}  // namespace roterr
