#pragma once
// Distance from a point to a triangle (the closed set, interior and edges).
#include <glm/vec3.hpp>

namespace velogrow {

/// The point of triangle (a, b, c) nearest to p: inside, on an edge or at a
/// corner (by the Voronoi region of p). A degenerate triangle (its corners
/// on a line or at one point) is taken as the union of its edges.
glm::dvec3 closest_point_on_triangle(const glm::dvec3 &p, const glm::dvec3 &a, const glm::dvec3 &b,
                                     const glm::dvec3 &c);

/// |p - closest_point_on_triangle(p, a, b, c)|^2.
double point_triangle_distance2(const glm::dvec3 &p, const glm::dvec3 &a, const glm::dvec3 &b,
                                const glm::dvec3 &c);

} // namespace velogrow
