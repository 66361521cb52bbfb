#pragma once
// Calls on one surface from two Python threads run one after the other.
//
// step(), save() and to_mesh() release the GIL while they work, so without
// this a second thread could read or change the surface meanwhile (the
// process died of a corrupted heap). Every binding that takes a Surface
// starts with a SurfaceClaim, which holds the surface's use lock for the
// call (tests/python/test_threads.py).
#include <mutex>

#include <pybind11/pybind11.h>

#include "velogrow/surface/surface.hpp"

namespace velogrow::py_bind {

namespace py = pybind11;

/// Holds s's use lock; taken with the GIL held. If another thread has the
/// surface, the GIL is released while waiting so that thread can finish.
class SurfaceClaim {
public:
  explicit SurfaceClaim(const Surface &s) : lock_(s.use_lock().mutex(), std::try_to_lock) {
    if (!lock_.owns_lock()) {
      py::gil_scoped_release release;
      lock_.lock();
    }
  }

private:
  std::unique_lock<std::recursive_mutex> lock_;
};

} // namespace velogrow::py_bind
