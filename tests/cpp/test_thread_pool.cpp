// The step's worker threads: every worker runs once per loop, slices are
// those of a loop without a pool, exceptions reach the caller, and the pool
// declines what it cannot serve (nested loops, a forked child), so the loop
// still runs.
#include <algorithm>
#include <atomic>
#include <mutex>
#include <stdexcept>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "velogrow/sim/parallel.hpp"
#include "velogrow/sim/thread_pool.hpp"

#if defined(__unix__)
#include <sys/wait.h>
#include <unistd.h>
#endif

using namespace velogrow;

namespace {

using Slices = std::vector<std::tuple<int64_t, int64_t, int>>;

Slices slices_of(int64_t n, Workers workers) {
  Slices out;
  std::mutex m;
  parallel_for(n, workers, [&](int64_t b, int64_t e, int w) {
    std::lock_guard<std::mutex> lock(m);
    out.emplace_back(b, e, w);
  });
  std::sort(out.begin(), out.end());
  return out;
}

} // namespace

TEST(ThreadPool, EveryWorkerRunsOncePerLoop) {
  ThreadPool pool(3);
  EXPECT_EQ(pool.size(), 3);
  for (int round = 0; round < 200; ++round) {
    const int n = 1 + round % 3;
    std::vector<std::atomic<int>> hits(3);
    auto fn = [&](int w) { hits[static_cast<std::size_t>(w)]++; };
    ASSERT_TRUE(pool.run(n, fn));
    for (int w = 0; w < 3; ++w)
      ASSERT_EQ(hits[static_cast<std::size_t>(w)].load(), w < n ? 1 : 0) << "round " << round;
  }
  auto too_many = [](int) {};
  EXPECT_FALSE(pool.run(4, too_many)); // more workers than it has
}

TEST(ThreadPool, SlicesAreThoseOfALoopWithoutAPool) {
  ThreadPool pool(2);
  for (int64_t n : {int64_t{0}, int64_t{100}, int64_t{8191}, int64_t{8192}, int64_t{100001}}) {
    const Slices with = slices_of(n, Workers{2, &pool}), without = slices_of(n, 2);
    EXPECT_EQ(with, without) << n;
    int64_t covered = 0;
    for (const auto &[b, e, w] : with)
      covered += e - b;
    EXPECT_EQ(covered, n);
  }
  EXPECT_EQ(slices_of(100001, Workers{2, &pool}).size(), 2u);
}

TEST(ThreadPool, ExceptionsReachTheCallerAndThePoolStaysUsable) {
  ThreadPool pool(2);
  for (int thrower : {0, 1}) {
    auto fn = [&](int w) {
      if (w == thrower)
        throw std::runtime_error("worker failed");
    };
    EXPECT_THROW(pool.run(2, fn), std::runtime_error) << "thrower " << thrower;
  }
  std::atomic<int> ran{0};
  auto fn = [&](int) { ++ran; };
  EXPECT_TRUE(pool.run(2, fn));
  EXPECT_EQ(ran.load(), 2);
}

TEST(ThreadPool, ANestedLoopIsDeclinedAndStillRuns) {
  ThreadPool pool(2);
  std::atomic<int> inner{0};
  std::atomic<int> declined{0};
  auto outer = [&](int) {
    auto probe = [](int) {};
    if (!pool.run(2, probe))
      ++declined;
    // parallel_for falls back to threads of its own.
    parallel_for(10000, Workers{2, &pool},
                 [&](int64_t b, int64_t e, int) { inner += static_cast<int>(e - b); });
  };
  ASSERT_TRUE(pool.run(2, outer));
  EXPECT_EQ(declined.load(), 2);
  EXPECT_EQ(inner.load(), 20000);
}

#if defined(__unix__)
TEST(ThreadPool, AForkedChildRunsItsLoopsWithoutThePoolsThreads) {
  auto pool = std::make_unique<ThreadPool>(2);
  std::atomic<int> warm{0};
  auto fn = [&](int) { ++warm; };
  ASSERT_TRUE(pool->run(2, fn)); // its threads exist and have run
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    alarm(20); // a hang fails the test instead of stalling it
    auto probe = [](int) {};
    const bool declined = !pool->run(2, probe);
    int64_t total = 0;
    std::mutex m;
    parallel_for(100000, Workers{2, pool.get()}, [&](int64_t b, int64_t e, int) {
      std::lock_guard<std::mutex> lock(m);
      total += e - b;
    });
    pool.reset(); // must not wait for the parent's threads
    _exit(declined && total == 100000 ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0)
      << "child status " << status << (WIFSIGNALED(status) ? " (killed by a signal)" : "");
  ASSERT_TRUE(pool->run(2, fn)); // the parent's pool is unaffected
  EXPECT_EQ(warm.load(), 4);
}
#endif
