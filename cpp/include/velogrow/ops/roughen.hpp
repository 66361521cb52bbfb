#pragma once
// The Roughening operator (thesis 5.1.3, eq. 5.4): octaves of cosine bumps,
// one per Voronoi region, each octave with m_v times the regions and 1/m_v
// the height of the previous one. Bumps meet their neighbours with zero
// slope on the region borders (C1 transitions).
#include <cstdint>
#include <vector>

#include "velogrow/ops/support.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Defaults from thesis 7.2.2 (the roughened tomato and pear).
struct RoughenParams {
  int32_t regions = 10;   ///< n_v, regions of the first octave, >= 1
  int32_t multiplier = 2; ///< m_v >= 1: regions x m_v, height / m_v per octave
  float height = 1.0f;    ///< h_1, the first octave's bump speed
  int32_t octaves = 3;    ///< the thesis' three steps, >= 1
  int32_t iterations = 4; ///< Voronoi passes per octave (not given in the thesis)
  uint64_t seed = 0;
  Blend blend = Blend::set;
};

struct RoughenResult {
  /// Per octave, the bump speed of every point (their sum is the velocity).
  std::vector<std::vector<float>> octaves;
  /// Per octave, the region label of every point (1..regions).
  std::vector<std::vector<int32_t>> labels;
};

/// Roughens the masked points (empty = all): velocity = sum of the octaves
/// along the normal, blended. Throws InvalidInput on bad parameters or when
/// an octave needs more regions than there are points.
RoughenResult roughen(Surface &s, const RoughenParams &p = {}, const Mask &mask = {});

} // namespace velogrow
