// The one parallel-for (problems/parallel.h): every item once, no more threads than asked for, a worker's
// exception carried to the caller, progress counted to the total.
#include "problems/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

namespace cellcal {
namespace {

TEST(ParallelFor, RunsEveryItemOnce) {
  std::vector<int> runs(1000, 0);
  ParallelFor(runs.size(), 0, [&](size_t i) { ++runs[i]; });
  for (int r : runs) EXPECT_EQ(r, 1);
}

TEST(ParallelFor, UsesNoMoreThreadsThanAskedFor) {
  for (int threads : {1, 2, 3}) {
    std::mutex m;
    std::set<std::thread::id> seen;
    ParallelFor(200, threads, [&](size_t) {
      std::this_thread::sleep_for(std::chrono::microseconds(200));
      const std::lock_guard<std::mutex> lock(m);
      seen.insert(std::this_thread::get_id());
    });
    EXPECT_LE(static_cast<int>(seen.size()), threads);
    EXPECT_GE(seen.size(), 1u);
  }
  EXPECT_EQ(ThreadCount(5, 2), 2);  // never more than there are items
  EXPECT_EQ(ThreadCount(3, 100), 3);
  EXPECT_GE(ThreadCount(0, 100), 1);
}

TEST(ParallelFor, CarriesAWorkersExceptionToTheCaller) {
  for (int threads : {1, 2}) {
    std::atomic<int> ran{0};
    try {
      ParallelFor(10000, threads, [&](size_t i) {
        ++ran;
        if (i == 17) throw std::runtime_error("item 17 failed");
      });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "item 17 failed");
    }
    // On one thread the handing out stops at the failed item.
    if (threads == 1) {
      EXPECT_EQ(ran.load(), 18);
    }
  }
}

TEST(ParallelFor, ReportsProgressUpToTheTotalAndCanBeStoppedByIt) {
  std::vector<size_t> done;
  ParallelFor(
      50, 2, [](size_t) {},
      [&](size_t d, size_t total) {
        EXPECT_EQ(total, 50u);
        done.push_back(d);
      });
  ASSERT_EQ(done.size(), 50u);
  for (size_t k = 0; k < done.size(); ++k) EXPECT_EQ(done[k], k + 1);
  EXPECT_THROW(ParallelFor(
                   50, 2, [](size_t) {},
                   [](size_t d, size_t) {
                     if (d == 3) throw std::runtime_error("cancelled");
                   }),
               std::runtime_error);
}

}  // namespace
}  // namespace cellcal
