#include "velogrow/sim/thread_pool.hpp"

#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#define VELOGROW_PID() static_cast<long>(::getpid())
#else
#define VELOGROW_PID() 0L // no fork()
#endif

namespace velogrow {

struct ThreadPool::State {
  std::mutex m;
  std::condition_variable wake, done;
  void (*call)(void *, int) = nullptr;
  void *fn = nullptr;
  int active = 0, pending = 0;
  uint64_t generation = 0;
  bool busy = false, stop = false;
  std::exception_ptr error;
  std::vector<std::thread> threads;
};

ThreadPool::ThreadPool(int workers)
    : size_(workers < 1 ? 1 : workers), owner_(VELOGROW_PID()), st_(std::make_unique<State>()) {
  st_->threads.reserve(static_cast<std::size_t>(size_ - 1));
  State *st = st_.get();
  for (int w = 1; w < size_; ++w)
    st_->threads.emplace_back([st, w] { loop(*st, w); });
}

ThreadPool::~ThreadPool() {
  if (VELOGROW_PID() != owner_) {
    (void)st_.release(); // a forked child: see the member's comment
    return;
  }
  {
    std::lock_guard<std::mutex> lock(st_->m);
    st_->stop = true;
  }
  st_->wake.notify_all();
  for (auto &t : st_->threads)
    t.join();
}

void ThreadPool::loop(State &st, int w) {
  uint64_t seen = 0;
  std::unique_lock<std::mutex> lock(st.m);
  while (true) {
    st.wake.wait(lock, [&] { return st.stop || st.generation != seen; });
    if (st.stop)
      return;
    seen = st.generation;
    if (w >= st.active)
      continue; // this loop needs fewer workers
    auto *call = st.call;
    void *fn = st.fn;
    lock.unlock();
    std::exception_ptr error;
    try {
      call(fn, w);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error && !st.error)
      st.error = error;
    if (--st.pending == 0)
      st.done.notify_one();
  }
}

bool ThreadPool::dispatch(int n, void (*call)(void *, int), void *fn) {
  if (n > size_ || VELOGROW_PID() != owner_)
    return false;
  State &st = *st_;
  {
    std::lock_guard<std::mutex> lock(st.m);
    if (st.busy)
      return false;
    st.busy = true;
    st.call = call;
    st.fn = fn;
    st.active = n;
    st.pending = n - 1;
    st.error = nullptr;
    ++st.generation;
  }
  if (n > 1)
    st.wake.notify_all();
  std::exception_ptr mine;
  try {
    call(fn, 0);
  } catch (...) {
    mine = std::current_exception();
  }
  std::exception_ptr theirs;
  {
    std::unique_lock<std::mutex> lock(st.m);
    st.done.wait(lock, [&] { return st.pending == 0; });
    theirs = st.error;
    st.busy = false;
  }
  if (mine)
    std::rethrow_exception(mine);
  if (theirs)
    std::rethrow_exception(theirs);
  return true;
}

} // namespace velogrow
