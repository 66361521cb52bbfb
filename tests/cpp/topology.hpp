#pragma once
// Topology measurements shared by the C++ tests: V, E, F, boundary loops
// (walking the edges that have one triangle) and signed volume.
#include <cstdint>
#include <map>
#include <utility>

#include <glm/geometric.hpp>
#include <gtest/gtest.h>

#include "velogrow/surface/surface.hpp"

namespace velogrow::testing {

struct Topology {
  int64_t v = 0, e = 0, f = 0;
  int boundary_loops = 0;
  int64_t euler() const { return v - e + f; }
};

/// V, E, F and boundary loops (walking the edges with one triangle).
inline Topology topology(const Surface &s) {
  const auto tris = s.triangle_list();
  std::map<std::pair<int32_t, int32_t>, int> directed;
  for (const auto &t : tris)
    for (int c = 0; c < 3; ++c)
      ++directed[{t[c], t[(c + 1) % 3]}];
  Topology out;
  out.v = s.num_points();
  out.f = static_cast<int64_t>(tris.size());
  std::map<int32_t, int32_t> next;
  int64_t twice = 0;
  for (const auto &[edge, n] : directed) {
    EXPECT_EQ(n, 1) << "directed edge " << edge.first << "->" << edge.second << " used " << n;
    const bool paired = directed.count({edge.second, edge.first}) > 0;
    twice += paired ? 1 : 2;
    if (!paired) {
      EXPECT_EQ(next.count(edge.first), 0u) << "two boundary edges leave point " << edge.first;
      next[edge.first] = edge.second;
    }
  }
  out.e = twice / 2;
  std::map<int32_t, bool> seen;
  for (const auto &[start, to] : next) {
    if (seen[start])
      continue;
    ++out.boundary_loops;
    int32_t cur = start;
    for (std::size_t guard = 0; guard <= next.size() && !seen[cur]; ++guard) {
      seen[cur] = true;
      auto it = next.find(cur);
      if (it == next.end()) {
        ADD_FAILURE() << "boundary walk broke at point " << cur;
        break;
      }
      cur = it->second;
    }
    EXPECT_EQ(cur, start) << "boundary loop does not close";
  }
  return out;
}

inline double signed_volume(const Surface &s) {
  double vol = 0.0;
  const auto &P = s.positions();
  for (const auto &t : s.triangle_list())
    vol += glm::dot(glm::dvec3(P[t[0]]), glm::cross(glm::dvec3(P[t[1]]), glm::dvec3(P[t[2]])));
  return vol / 6.0;
}

} // namespace velogrow::testing
