#pragma once
// A minimal fork-join loop. Work is split into fixed contiguous ranges, so a
// loop whose iterations write only their own outputs is deterministic for
// any thread count.
#include <algorithm>
#include <cstdint>
#include <thread>
#include <vector>

namespace velogrow {

/// Number of workers for Params::threads (0 = all cores).
inline int resolve_threads(int requested) {
  if (requested > 0)
    return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

/// Runs fn(w) for w in [0, workers) on that many threads (w = 0 on the caller's).
template <class Fn> void run_workers(int workers, Fn &&fn) {
  std::vector<std::jthread> pool;
  for (int w = 1; w < workers; ++w)
    pool.emplace_back([&fn, w] { fn(w); });
  fn(0);
}

/// Calls fn(begin, end, worker) on `workers` contiguous slices of [0, n).
/// Small loops run inline.
template <class Fn> void parallel_for(int64_t n, int workers, Fn &&fn) {
  constexpr int64_t kMinPerWorker = 4096;
  workers = static_cast<int>(std::clamp<int64_t>(n / kMinPerWorker, 1, workers));
  if (workers <= 1) {
    fn(int64_t{0}, n, 0);
    return;
  }
  std::vector<std::jthread> pool;
  pool.reserve(static_cast<std::size_t>(workers - 1));
  const int64_t chunk = (n + workers - 1) / workers;
  for (int w = 1; w < workers; ++w) {
    const int64_t b = std::min(n, w * chunk), e = std::min(n, (w + 1) * chunk);
    pool.emplace_back([&fn, b, e, w] { fn(b, e, w); });
  }
  fn(int64_t{0}, std::min(n, chunk), 0);
}

} // namespace velogrow
