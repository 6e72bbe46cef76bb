// The one parallel-for of the engine: independent work items on a given number of threads (0: every core, at
// most 8), each item once, in no particular order. The caller writes each item's result to its own place, so
// results do not depend on the scheduling. A worker's exception stops the handing out of further items and
// reaches the caller (the first one thrown), after every thread has ended; progress is reported by callback
// (which may throw to stop the work).
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cellcal {

// Called after each finished item with the number finished so far and the total, one call at a time (from
// whichever thread finished it).
using ProgressCallback = std::function<void(size_t done, size_t total)>;

// The threads a request stands for: `threads` itself when positive, else every core (at most 8); never more
// than `count` items need.
inline int ThreadCount(int threads, size_t count) {
  const int cores = static_cast<int>(std::max(1u, std::min(std::thread::hardware_concurrency(), 8u)));
  const int wanted = threads > 0 ? threads : cores;
  return static_cast<int>(std::max<size_t>(1, std::min<size_t>(static_cast<size_t>(wanted), count)));
}

template <typename Work>
void ParallelFor(size_t count, int threads, const Work& work, const ProgressCallback& progress = {}) {
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex mutex;  // guards `error`, `done` and the progress callback
  size_t done = 0;
  auto run = [&] {
    for (size_t i = next++; i < count && !failed; i = next++) {
      try {
        work(i);
        if (progress) {
          const std::lock_guard<std::mutex> lock(mutex);
          progress(++done, count);
        }
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        failed = true;
        return;
      }
    }
  };
  const int n = ThreadCount(threads, count);
  std::vector<std::thread> pool;
  for (int t = 1; t < n; ++t) pool.emplace_back(run);
  run();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace cellcal
