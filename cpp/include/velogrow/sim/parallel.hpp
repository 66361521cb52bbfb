#pragma once
// A minimal fork-join loop. Work is split into fixed contiguous ranges, so a
// loop whose iterations write only their own outputs is deterministic for
// any thread count.
#include <algorithm>
#include <cstdint>
#include <thread>
#include <vector>

#include "velogrow/sim/thread_pool.hpp"

namespace velogrow {

/// Number of workers for Params::threads (0 = all cores).
inline int resolve_threads(int requested) {
  if (requested > 0)
    return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// Where a parallel loop runs: `count` workers, on `pool`'s threads when
/// there is a pool that can take the loop, else on threads started for it.
/// Converts from and to a plain worker count.
struct Workers {
  int count = 1;
  ThreadPool *pool = nullptr;
  Workers(int n) : count(n) {} // NOLINT(google-explicit-constructor)
  Workers(int n, ThreadPool *p) : count(n), pool(p) {}
  operator int() const { return count; } // NOLINT(google-explicit-constructor)
};

/// Runs fn(w) for w in [0, workers) (w = 0 on the caller's thread).
template <class Fn> void run_workers(Workers workers, Fn &&fn) {
  if (workers.count > 1 && workers.pool && workers.pool->run(workers.count, fn))
    return;
  std::vector<std::jthread> threads;
  for (int w = 1; w < workers.count; ++w)
    threads.emplace_back([&fn, w] { fn(w); });
  fn(0);
}

/// Calls fn(begin, end, worker) on `workers` contiguous slices of [0, n).
/// Small loops run inline.
template <class Fn> void parallel_for(int64_t n, Workers workers, Fn &&fn) {
  constexpr int64_t kMinPerWorker = 4096;
  const int w = static_cast<int>(std::clamp<int64_t>(n / kMinPerWorker, 1, workers.count));
  if (w <= 1) {
    fn(int64_t{0}, n, 0);
    return;
  }
  const int64_t chunk = (n + w - 1) / w;
  run_workers(Workers{w, workers.pool},
              [&](int k) { fn(std::min(n, k * chunk), std::min(n, (k + 1) * chunk), k); });
}

} // namespace velogrow
