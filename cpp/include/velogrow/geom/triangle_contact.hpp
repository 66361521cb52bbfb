#pragma once
// Whether segments and triangles meet, with exact signs (predicates.hpp):
// the tests behind the bake's self-intersection finder and the step's guard
// against fans folding through themselves.
#include <glm/vec3.hpp>

namespace velogrow {

/// Whether the closed segment p-q meets the closed triangle a-b-c.
bool segment_meets_triangle(const glm::dvec3 &p, const glm::dvec3 &q, const glm::dvec3 &a,
                            const glm::dvec3 &b, const glm::dvec3 &c);

/// Whether two triangles that share no corner meet at all.
bool triangles_meet(const glm::dvec3 t[3], const glm::dvec3 u[3]);

/// Whether the triangles (o, a, b) and (o, c, d), which share only their
/// corner o, meet anywhere else: the edge of one opposite o meets the other.
bool triangles_meet_beyond_corner(const glm::dvec3 &o, const glm::dvec3 &a, const glm::dvec3 &b,
                                  const glm::dvec3 &c, const glm::dvec3 &d);

/// Whether the triangles (a, b, c) and (b, a, d), which share the edge a-b,
/// overlap: they are coplanar and c and d lie on the same side of a-b.
bool triangles_fold_onto_edge(const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c,
                              const glm::dvec3 &d);

} // namespace velogrow
