#pragma once
// The Cracking operator (thesis 5.1.3): random weights on the edges around
// a seed point, a tree grown from the seed over edges heavier than a
// threshold (Prim's order: always the heaviest edge leaving the tree, never
// closing a loop), refined to the deepest branches, widened by dilation that
// narrows away from the crack's centre, and given inward velocities.
#include <cstdint>
#include <vector>

#include "velogrow/ops/support.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Defaults from thesis table 7.6 (first row).
struct CrackParams {
  float threshold = 0.55f; ///< c_t in [0, 1]: edges weighing more are crack paths
  float radius = 20.0f;    ///< c_r, the operator's area around the seed, > 0
  int32_t max_width = 5;   ///< c_w, dilation passes at the crack's centre, >= 0
  float speed = 1.0f;      ///< inward speed on the crack line (not in the thesis)
  uint64_t seed = 0;
  Blend blend = Blend::set;
};

struct CrackResult {
  std::vector<int32_t> path;  ///< the refined crack, end to end through the seed
  int32_t tree_points = 0;    ///< points of the tree before refinement
  Mask selected;              ///< path plus dilation
  std::vector<int32_t> width; ///< per point: remaining dilation (-1 if not selected)
};

/// Cracks the surface from the centre (within the mask). Velocities:
/// -normal * speed * (w + 1) / (max_width + 1), w the remaining dilation at
/// the point. Throws InvalidInput on bad parameters.
CrackResult crack(Surface &s, const Center &center, const CrackParams &p = {},
                  const Mask &mask = {});

} // namespace velogrow
