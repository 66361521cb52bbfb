#include "velogrow/geom/fan.hpp"

#include <glm/geometric.hpp>

#include "velogrow/geom/triangle_contact.hpp"

namespace velogrow {

bool fan_is_graph_over(const glm::vec3 &o, const glm::vec3 *ring, int v, bool closed,
                       const glm::vec3 &n) {
  const int faces = closed ? v : v - 1;
  if (faces <= 0)
    return true;
  const glm::vec3 a0 = ring[0] - o;
  FanGraphTest test(n, a0, glm::dot(a0, a0));
  glm::vec3 a = a0;
  for (int k = 0; k < faces; ++k) {
    const bool closing = k + 1 == v;
    const glm::vec3 c = closing ? a0 : ring[k + 1] - o;
    test.add(glm::cross(a, c), c, glm::dot(c, c), closing);
    a = c;
  }
  return test.holds(closed);
}

bool fan_folds_through_itself(const glm::vec3 &o, const glm::vec3 *ring, int v, bool closed,
                              const glm::vec3 *o_before, const glm::vec3 *ring_before) {
  const int faces = closed ? v : v - 1;
  const glm::dvec3 c(o);
  auto at = [](const glm::vec3 *r, int k) { return glm::dvec3(r[k]); };
  for (int f = 0; f < faces; ++f)
    for (int g = f + 2; g < faces; ++g) {
      if (closed && f == 0 && g == v - 1)
        continue; // they share the edge to ring[0]
      const int f1 = f + 1 == v ? 0 : f + 1, g1 = g + 1 == v ? 0 : g + 1;
      if (!triangles_meet_beyond_corner(c, at(ring, f), at(ring, f1), at(ring, g), at(ring, g1)))
        continue;
      if (!o_before || !triangles_meet_beyond_corner(glm::dvec3(*o_before), at(ring_before, f),
                                                     at(ring_before, f1), at(ring_before, g),
                                                     at(ring_before, g1)))
        return true;
    }
  return false;
}

} // namespace velogrow
