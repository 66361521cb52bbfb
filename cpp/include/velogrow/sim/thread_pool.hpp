#pragma once
// Worker threads kept for the repeated parallel loops of a step (the step's
// workspace owns one). Starting a thread for each loop costs ~50 us here and
// a substep runs about eight loops: a tenth of a step on a small surface.
//
// run(n, fn) calls fn(w) for w in [0, n), w = 0 on the caller's thread and
// the others on the pool's, and returns when all are done (rethrowing the
// first exception). It declines (returns false, running nothing) when it
// cannot serve the call -- from inside one of its own loops, while another
// thread is using it, or in a child process after fork(), where its threads
// do not exist -- and the caller then starts threads for that loop.
#include <cstdint>
#include <memory>

namespace velogrow {

class ThreadPool {
public:
  /// `workers` - 1 threads (the caller is worker 0).
  explicit ThreadPool(int workers);
  ~ThreadPool();
  ThreadPool(const ThreadPool &) = delete;
  ThreadPool &operator=(const ThreadPool &) = delete;

  int size() const { return size_; }

  template <class Fn> bool run(int n, Fn &fn) {
    return dispatch(
        n, [](void *f, int w) { (*static_cast<Fn *>(f))(w); }, &fn);
  }

private:
  struct State; // the threads and what they wait on
  bool dispatch(int n, void (*call)(void *, int), void *fn);
  static void loop(State &st, int w);

  int size_ = 1;
  long owner_ = 0; // process id at creation
  // On the heap, so a forked child can leave it alone: the parent's threads
  // do not exist there, and joining them, or destroying the condition
  // variables they waited on, would wait forever.
  std::unique_ptr<State> st_;
};

} // namespace velogrow
