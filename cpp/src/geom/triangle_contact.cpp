#include "velogrow/geom/triangle_contact.hpp"

#include <algorithm>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>

#include "velogrow/geom/predicates.hpp"

namespace velogrow {

namespace {

using D3 = glm::dvec3;

// Signs come from exact predicates: on a flat region the faces of a fan are
// coplanar up to float rounding, where orientations evaluated in double
// alone had random signs (a from_mesh'd tetrahedron at 5k points showed 258
// pairs of touching fan faces that CGAL's exact test does not find).
int orient(const D3 &a, const D3 &b, const D3 &c, const D3 &d) {
  return orient3d_sign(a, b, c, d);
}

int orient2(const glm::dvec2 &a, const glm::dvec2 &b, const glm::dvec2 &c) {
  return orient2d_sign(a, b, c);
}

// The 2D coordinates of a point projected along the largest axis of n.
glm::dvec2 project(const D3 &v, const D3 &n) {
  const D3 m = glm::abs(n);
  if (m.x >= m.y && m.x >= m.z)
    return {v.y, v.z};
  return m.y >= m.z ? glm::dvec2(v.x, v.z) : glm::dvec2(v.x, v.y);
}

bool on_segment2(const glm::dvec2 &p, const glm::dvec2 &q, const glm::dvec2 &r) {
  return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
         r.y <= std::max(p.y, q.y);
}

bool segments_meet2(const glm::dvec2 &p, const glm::dvec2 &q, const glm::dvec2 &a,
                    const glm::dvec2 &b) {
  const int o1 = orient2(p, q, a), o2 = orient2(p, q, b);
  const int o3 = orient2(a, b, p), o4 = orient2(a, b, q);
  if (o1 * o2 < 0 && o3 * o4 < 0)
    return true;
  return (o1 == 0 && on_segment2(p, q, a)) || (o2 == 0 && on_segment2(p, q, b)) ||
         (o3 == 0 && on_segment2(a, b, p)) || (o4 == 0 && on_segment2(a, b, q));
}

bool in_triangle2(const glm::dvec2 &p, const glm::dvec2 &a, const glm::dvec2 &b,
                  const glm::dvec2 &c) {
  const int s1 = orient2(a, b, p), s2 = orient2(b, c, p), s3 = orient2(c, a, p);
  return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
}

} // namespace

bool segment_meets_triangle(const D3 &p, const D3 &q, const D3 &a, const D3 &b, const D3 &c) {
  const int sp = orient(a, b, c, p), sq = orient(a, b, c, q);
  if (sp * sq > 0)
    return false;
  if (sp == 0 && sq == 0) {
    // Coplanar: drop the normal's largest axis and test in 2D.
    const D3 n = glm::cross(b - a, c - a);
    const auto P = project(p, n), Q = project(q, n), A = project(a, n), B = project(b, n),
               C = project(c, n);
    return in_triangle2(P, A, B, C) || in_triangle2(Q, A, B, C) || segments_meet2(P, Q, A, B) ||
           segments_meet2(P, Q, B, C) || segments_meet2(P, Q, C, A);
  }
  const int s1 = orient(p, q, a, b), s2 = orient(p, q, b, c), s3 = orient(p, q, c, a);
  return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
}

bool triangles_meet(const D3 t[3], const D3 u[3]) {
  for (int k = 0; k < 3; ++k)
    if (segment_meets_triangle(t[k], t[(k + 1) % 3], u[0], u[1], u[2]) ||
        segment_meets_triangle(u[k], u[(k + 1) % 3], t[0], t[1], t[2]))
      return true;
  return false;
}

bool triangles_meet_beyond_corner(const D3 &o, const D3 &a, const D3 &b, const D3 &c, const D3 &d) {
  return segment_meets_triangle(a, b, o, c, d) || segment_meets_triangle(c, d, o, a, b);
}

bool triangles_fold_onto_edge(const D3 &a, const D3 &b, const D3 &c, const D3 &d) {
  if (orient(a, b, c, d) != 0)
    return false;
  const D3 n = glm::cross(b - a, c - a);
  const glm::dvec2 A = project(a, n), B = project(b, n);
  return orient2(A, B, project(c, n)) * orient2(A, B, project(d, n)) > 0;
}

} // namespace velogrow
