#pragma once
// Pairs of triangles of a mesh that intersect other than along the edge or
// vertex they share.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

namespace velogrow {

/// Returns the intersecting face pairs (i < j), at most `max_pairs` of them.
/// Faces sharing an edge intersect when they fold onto each other (coplanar,
/// third points on the same side); faces sharing a vertex when the edge of
/// one opposite the vertex meets the other; other faces when they touch at
/// all. A repeated face intersects its twin. Predicates are evaluated in
/// double precision on the float coordinates.
std::vector<std::array<int32_t, 2>>
find_self_intersections(std::span<const glm::vec3> points,
                        std::span<const std::array<int32_t, 3>> faces,
                        std::size_t max_pairs = SIZE_MAX);

} // namespace velogrow
