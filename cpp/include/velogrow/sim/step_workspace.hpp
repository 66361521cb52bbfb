#pragma once
// The stateful half of Surface::step: scratch buffers and the spatial hash
// kept between steps so a step allocates nothing in proportion to the surface
// once it has warmed up.
#include <cstdint>
#include <memory>
#include <vector>

#include <glm/vec3.hpp>

#include "velogrow/sim/evolution_control.hpp"
#include "velogrow/sim/grid.hpp"
#include "velogrow/sim/growth_limit.hpp"
#include "velogrow/sim/parallel.hpp"
#include "velogrow/sim/thread_pool.hpp"
#include "velogrow/sim/step_stats.hpp"

namespace velogrow {

class Surface;

/// Most substeps one step may take; a faster velocity field is an error.
inline constexpr int kMaxSubsteps = 4096;

class StepWorkspace {
public:
  /// One step: substeps of (evolution-controlled move, resample, normals),
  /// then time advance and, when due, a Morton re-sort. All or nothing: a
  /// step refused before anything moves (a non-finite or too fast velocity,
  /// growth past limits.max_points) leaves the surface as it was, including
  /// what its active operators had done at the step's start; so does a step
  /// run on a kept copy (growth_limit.hpp) and then stopped or undone.
  StepStats advance(Surface &s, const StepLimits &limits);

private:
  /// advance without the put-back; sets `moving` once the surface changes
  /// beyond its velocities, channels and active operators.
  StepStats advance_unguarded(Surface &s, const StepLimits &limits, bool &moving);
  void recompute_normals(Surface &s, Workers workers);
  std::unique_ptr<ThreadPool> pool_; // kept between steps (see thread_pool.hpp)
  SpatialHash grid_;
  EvolutionScratch scratch_;
  std::vector<glm::vec3> disp_, vel_disp_;
  std::vector<float> worker_max_;
  std::vector<std::vector<double>> long_edges_; // per worker, first substep
  std::vector<uint8_t> held_;
  std::vector<int32_t> scan_; // points whose edges resampling must look at
};

} // namespace velogrow
