#pragma once
// Distance from a point to a triangle (the closed set, interior and edges),
// for tests that measure how far a mesh lies from points: the point of
// triangle (a, b, c) nearest to p, by the Voronoi region of p (inside, on an
// edge, at a corner). A degenerate triangle (corners on a line or at one
// point) is taken as the union of its edges.
#include <algorithm>

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

namespace velogrow::testing {

inline glm::dvec3 closest_on_segment(const glm::dvec3 &p, const glm::dvec3 &a,
                                     const glm::dvec3 &b) {
  const glm::dvec3 ab = b - a;
  const double l2 = glm::dot(ab, ab);
  if (!(l2 > 0.0))
    return a;
  return a + std::clamp(glm::dot(p - a, ab) / l2, 0.0, 1.0) * ab;
}

inline double distance2(const glm::dvec3 &p, const glm::dvec3 &q) {
  const glm::dvec3 d = p - q;
  return glm::dot(d, d);
}

inline glm::dvec3 closest_point_on_triangle(const glm::dvec3 &p, const glm::dvec3 &a,
                                            const glm::dvec3 &b, const glm::dvec3 &c) {
  // The regions, in terms of the projections of p - a, p - b, p - c on the
  // edge vectors ab and ac: a corner's region where both edges leaving it
  // point away from p; an edge's where p projects inside the edge and lies
  // outside the triangle across it (a signed area); else the interior.
  const glm::dvec3 ab = b - a, ac = c - a;
  const glm::dvec3 ap = p - a, bp = p - b, cp = p - c;
  const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0)
    return a;
  const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3)
    return b;
  const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6)
    return c;
  const double vc = d1 * d4 - d3 * d2; // p's side of ab
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0)
    return a + (d1 / (d1 - d3)) * ab;
  const double vb = d5 * d2 - d1 * d6; // of ac
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0)
    return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4; // of bc
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double sum = va + vb + vc; // |ab x ac|^2: zero only for a flat triangle
  if (!(sum > 0.0)) {
    // Degenerate: the nearest of the three edges' nearest points.
    const glm::dvec3 q[3] = {closest_on_segment(p, a, b), closest_on_segment(p, b, c),
                             closest_on_segment(p, c, a)};
    int best = 0;
    for (int k = 1; k < 3; ++k)
      if (distance2(p, q[k]) < distance2(p, q[best]))
        best = k;
    return q[best];
  }
  return a + (vb / sum) * ab + (vc / sum) * ac;
}

inline double point_triangle_distance2(const glm::dvec3 &p, const glm::dvec3 &a,
                                       const glm::dvec3 &b, const glm::dvec3 &c) {
  return distance2(p, closest_point_on_triangle(p, a, b, c));
}

} // namespace velogrow::testing
