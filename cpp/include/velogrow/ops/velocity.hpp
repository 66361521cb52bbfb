#pragma once
// Simple velocity operators (thesis 5.1.2) and the paint operators. Each
// touches only the points in the mask (empty = all) and combines its
// velocity with the current one by a Blend mode.
#include <string>

#include <glm/vec3.hpp>

#include "velogrow/ops/support.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Constant speed along each point's normal (negative deflates).
void inflate(Surface &s, float speed = 1.0f, const Mask &mask = {}, Blend blend = Blend::set);

/// A weight that falls off with the distance from a point (axis = 0) or
/// from the line through `origin` along `axis`.
struct Falloff {
  enum class Shape {
    none,    ///< weight 1 everywhere
    linear,  ///< 1 - d / radius, 0 beyond
    smooth,  ///< (1 + cos(pi d / radius)) / 2, 0 beyond
    gaussian ///< exp(-d^2 / (2 radius^2))
  };
  Shape shape = Shape::none;
  glm::vec3 origin{0.0f};
  glm::vec3 axis{0.0f}; ///< zero: distance from the point `origin`
  float radius = 1.0f;  ///< > 0 unless shape is none
  /// Throws InvalidInput for a bad radius or non-finite origin/axis.
  void validate() const;
  float weight(const glm::vec3 &p) const;
};
/// Parses "none", "linear", "smooth", "gaussian".
Falloff::Shape falloff_from_string(const std::string &name);

/// Velocity `speed` along a constant direction, weighted by a falloff.
/// Throws InvalidInput for a zero or non-finite direction.
void pull(Surface &s, const glm::vec3 &direction, float speed = 1.0f, const Falloff &falloff = {},
          const Mask &mask = {}, Blend blend = Blend::set);

/// Velocity `speed` straight away from the line through `origin` along
/// `axis` (negative: towards it), weighted by a falloff. Points on the axis
/// get no velocity from it.
void radial(Surface &s, const glm::vec3 &origin, const glm::vec3 &axis, float speed = 1.0f,
            const Falloff &falloff = {}, const Mask &mask = {}, Blend blend = Blend::set);

/// Sets the velocities of the masked points to zero.
void erase_velocities(Surface &s, const Mask &mask = {});

/// Colors points by speed (thesis 5.1.2: intensity proportional to the
/// velocity): lerp(low, high, |v| / max_speed), clamped. max_speed <= 0 uses
/// the fastest masked point.
void color_by_speed(Surface &s, float max_speed = 0.0f, const glm::vec3 &low = {0.0f, 0.0f, 0.0f},
                    const glm::vec3 &high = {1.0f, 1.0f, 1.0f}, const Mask &mask = {});

/// Sets the color of the masked points. Throws InvalidInput outside [0, 1].
void paint_color(Surface &s, const glm::vec3 &color, const Mask &mask = {});

/// Writes `value` to a channel at the masked points (created as a float
/// channel if missing; an int channel receives the rounded value). Blend:
/// set, add, max, or subtract_from_unit (1 - value).
void paint_channel(Surface &s, const std::string &channel, float value, const Mask &mask = {},
                   Blend blend = Blend::set);

} // namespace velogrow
