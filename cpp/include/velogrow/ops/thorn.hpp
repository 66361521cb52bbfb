#pragma once
// The Thorn operator (thesis 5.1.3, eq. 5.1): base velocities
// v(r) = (1 - r) e^(-r t) along the normals over a disc of radius R around
// the centre, plus an active trend pull (ops/active.hpp) that bends the
// thorn towards a direction harder the further a point has travelled, so
// thorns can curve (concave sections).
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "velogrow/ops/support.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Defaults from thesis 7.2.2 (the thorned tomato).
struct ThornParams {
  float radius = 6.0f;   ///< base radius R, > 0
  float thinness = 2.0f; ///< t >= 0: higher is a thinner, more pointed thorn
  float scale = 1.0f;    ///< growing speed at the centre
  /// Trend direction (normalized); zero means the centre point's normal.
  glm::vec3 trend{0.0f};
  /// Pull at full strength, as a fraction of each point's base speed; it
  /// grows with the distance d travelled as d / (d + R).
  float trend_strength = 1.0f;
  /// Seconds the trend runs (0: until detached); at its end (or on detach)
  /// the thorn's points stop when stop_at_end.
  float duration = 0.0f;
  bool stop_at_end = true;
  Blend blend = Blend::set;
};

struct ThornResult {
  std::vector<int32_t> base; ///< points of the base disc, centre first
  std::string active;        ///< name of the attached trend operator
};

/// Applies a thorn at the centre, within the mask. The base is the disc of
/// points reachable within R (figure 5.5). Throws InvalidInput for a
/// non-positive radius, negative thinness, NaN or infinite values, or a bad
/// centre.
ThornResult thorn(Surface &s, const Center &center, const ThornParams &p = {},
                  const Mask &mask = {});

} // namespace velogrow
