#pragma once
// The Cratering operator (thesis 5.1.3, eqs. 5.2 and 5.3): a depression
// inside an irregular base outline, ringed by randomly placed cosine peaks
// that are steeper on the side facing the crater's centre. Velocities are
// along the normals; where peaks overlap the highest one wins.
#include <cstdint>
#include <vector>

#include <glm/vec3.hpp>

#include "velogrow/ops/support.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Upper bounds on the outline's segments and the peaks (each peak costs a
/// pass over the points in reach).
inline constexpr int32_t kMaxCraterSegments = 10000;
inline constexpr int32_t kMaxCraterPeaks = 10000;

/// Defaults from thesis 7.2.2 (the deformed tomato).
struct CraterParams {
  float radius = 4.0f;            ///< base radius R, > 0
  float radius_variation = 30.0f; ///< Rv, percent of R the outline may vary, in [0, 100)
  int32_t base_segments = 8;      ///< S inflection points of the outline, 1..kMaxCraterSegments
  int32_t peaks = 16;             ///< wall peaks, 0..kMaxCraterPeaks
  float peak_height = 1.0f;       ///< h, the peaks' speed
  float peak_asymmetry = 2.0f;    ///< s >= 0: the inner slope is (1 + s) times steeper
  float peak_radius = 1.8f;       ///< r_p, > 0
  /// Sinking speed at the centre of the depression (not in the thesis,
  /// which gives only the wall; 0 leaves the floor in place).
  float depth = 1.0f;
  uint64_t seed = 0;
  Blend blend = Blend::set;
};

struct CraterResult {
  std::vector<int32_t> points;         ///< points given a velocity
  std::vector<glm::vec3> peak_centres; ///< on the base outline
  std::vector<float> outline;          ///< D_i, the outline radius at each inflection point
};

/// Applies the crater around the centre (within the mask), measuring angles
/// and radii in the centre's tangent plane over the points reachable within
/// the outline plus a peak radius. Throws InvalidInput on bad parameters.
CraterResult crater(Surface &s, const Center &center, const CraterParams &p = {},
                    const Mask &mask = {});

} // namespace velogrow
