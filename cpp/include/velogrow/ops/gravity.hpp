#pragma once
// Gravity proportional to the distance from an axis (thesis 7.1, figure
// 7.36: pulling a mushroom cap down): an active operator (ops/active.hpp)
// adding strength * distance-from-axis along `direction` to its members'
// velocities every step.
#include <string>

#include <glm/vec3.hpp>

#include "velogrow/ops/support.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

struct GravityParams {
  glm::vec3 axis_origin{0.0f};
  glm::vec3 axis{0.0f, 0.0f, 1.0f};       ///< axis direction, non-zero
  glm::vec3 direction{0.0f, 0.0f, -1.0f}; ///< pull direction, non-zero
  float strength = 0.1f;                  ///< speed per unit of distance from the axis
  float duration = 0.0f;                  ///< seconds; 0 until detached
};

/// Attaches the gravity operator to the masked points (empty = all) and
/// returns its name. Throws InvalidInput for zero/non-finite vectors or a
/// negative duration.
std::string gravity(Surface &s, const GravityParams &p = {}, const Mask &mask = {});

} // namespace velogrow
