#pragma once
// Orientation predicates with exact signs: a double-precision evaluation
// with an error bound, and, when the bound cannot decide, the exact sum of
// the determinant's terms (floating-point expansions, Shewchuk 1997).
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace velogrow {

/// Sign (-1, 0, 1) of dot(cross(b - a, c - a), d - a): positive when d lies
/// on the side of the plane a-b-c that its counter-clockwise normal faces.
/// Exact for any finite double inputs (barring overflow).
int orient3d_sign(const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c,
                  const glm::dvec3 &d);

/// Sign (-1, 0, 1) of cross(b - a, c - a) in 2D: positive when a-b-c turns
/// counter-clockwise. Exact like orient3d_sign.
int orient2d_sign(const glm::dvec2 &a, const glm::dvec2 &b, const glm::dvec2 &c);

} // namespace velogrow
