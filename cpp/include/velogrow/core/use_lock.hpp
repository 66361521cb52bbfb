#pragma once
// A lock an object keeps to itself: a copy of the object gets a fresh one.
#include <mutex>

namespace velogrow {

/// The core never takes it. The Python bindings do, around each call on a
/// surface, so that calls from two threads (step, save and to_mesh run
/// without the GIL) come one after the other. Recursive: a call that runs
/// Python code (an object's __array__, say) may call on the same surface.
class UseLock {
public:
  UseLock() = default;
  UseLock(const UseLock &) noexcept {}
  UseLock &operator=(const UseLock &) noexcept { return *this; }
  std::recursive_mutex &mutex() { return mutex_; }

private:
  std::recursive_mutex mutex_;
};

} // namespace velogrow
