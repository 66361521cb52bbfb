#pragma once
// Twist: rotates a selection around a pivot (the cactus branch turned
// upwards, thesis 7.3). An active operator (ops/active.hpp) adding the
// rigid-rotation velocity omega * (axis x (p - pivot)) to its members every
// step, for angle / angular_speed seconds.
#include <string>

#include <glm/vec3.hpp>

#include "velogrow/ops/support.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

struct TwistParams {
  glm::vec3 pivot{0.0f};
  glm::vec3 axis{0.0f, 0.0f, 1.0f}; ///< rotation axis (right-handed), non-zero
  float angular_speed = 0.2f;       ///< radians per second (sign flips the sense)
  /// Total angle in radians; 0 rotates until detached.
  float angle = 0.0f;
};

/// Attaches the twist operator to the masked points (empty = all) and
/// returns its name. Throws InvalidInput for a zero axis, non-finite values,
/// a negative angle, or a zero angular speed with a non-zero angle.
std::string twist(Surface &s, const TwistParams &p = {}, const Mask &mask = {});

} // namespace velogrow
