#include "velogrow/surface/check.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/geom/self_intersections.hpp"
#include "velogrow/surface/neck.hpp"

namespace velogrow {

namespace {
bool finite3(const glm::vec3 &v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
} // namespace

CheckReport measure(const Surface &s, bool crossings) {
  CheckReport r;
  std::ostringstream why;
  auto fail = [&](auto &&...parts) {
    if (!r.ok)
      return;
    r.ok = false;
    (why << ... << parts);
  };
  const int32_t n = s.num_points();
  r.num_points = n;
  r.num_edges = s.num_edges();
  const auto &P = s.positions();
  const auto &N = s.normals();
  const auto &V = s.velocities();
  const auto &C = s.colors();
  const auto &U = s.uvs();
  const Params &prm = s.params();
  if (n == 0)
    fail("the surface has no points");
  r.min_valence = n ? kMaxValence + 1 : 0;
  double sum_len = 0.0;
  r.min_edge = n ? std::numeric_limits<double>::infinity() : 0.0;
  int64_t valence_sum = 0;
  // The shortest edge off a waist (the floor applies to it); the edges below
  // the floor are judged once every ring has been checked.
  double min_off_waist = std::numeric_limits<double>::infinity();
  struct Below {
    int32_t i, j;
    double l;
  };
  std::vector<Below> below_floor;
  for (int32_t i = 0; i < n; ++i) {
    if (!finite3(P[i]))
      fail("point ", i, " has a non-finite position");
    if (!finite3(V[i]))
      fail("point ", i, " has a non-finite velocity");
    if (!finite3(N[i]) || std::abs(glm::length(N[i]) - 1.0f) > kUnitNormalTolerance)
      fail("point ", i, " has a normal of length ", glm::length(N[i]), " (must be unit)");
    for (int c = 0; c < 3; ++c)
      if (!(C[i][c] >= 0.0f && C[i][c] <= 1.0f))
        fail("point ", i, " has color component ", C[i][c], " outside [0, 1]");
    if (!std::isfinite(U[i].x) || !std::isfinite(U[i].y))
      fail("point ", i, " has a non-finite uv");
    const auto ring = s.ring(i);
    const int v = static_cast<int>(ring.size());
    valence_sum += v;
    r.max_valence = std::max(r.max_valence, v);
    r.min_valence = std::min(r.min_valence, v);
    if (s.is_boundary(i))
      ++r.boundary_points;
    if (v > kMaxValence)
      fail("point ", i, " has valence ", v, " > ", kMaxValence);
    if (!s.is_boundary(i) && v < 3)
      fail("point ", i, " is not on a boundary but has valence ", v, " < 3");
    if (s.is_boundary(i) && v < 2)
      fail("boundary point ", i, " has valence ", v, " < 2");
    for (int k = 0; k < v; ++k) {
      const int32_t j = ring[k];
      if (j < 0 || j >= n) {
        fail("point ", i, " links to index ", j, " out of range");
        continue;
      }
      if (j == i)
        fail("point ", i, " links to itself");
      for (int q = k + 1; q < v; ++q)
        if (ring[q] == j)
          fail("edge ", i, "-", j, " is duplicated");
      if (!s.has_edge(j, i))
        fail("edge ", i, "-", j, " is not in ", j, "'s ring (asymmetric)");
      if (i < j && r.ok) {
        const double l = glm::length(P[i] - P[j]);
        sum_len += l;
        r.min_edge = std::min(r.min_edge, l);
        r.max_edge = std::max(r.max_edge, l);
        if (l < prm.r_min)
          ++r.short_edges;
        if (l < kShortEdgeFloor * prm.r_min)
          below_floor.push_back({i, j, l});
        else
          min_off_waist = std::min(min_off_waist, l);
        if (l > prm.r_max * (1.0 + kLongTolerance))
          ++r.long_edges;
      }
      // Triangle (i, j, next) must read the same way around j.
      const bool has_face = k + 1 < v || !s.is_boundary(i);
      if (has_face && r.ok) {
        const int32_t c = ring[(k + 1) % v];
        if (s.left_of(j, c) != i)
          fail("triangle (", i, ", ", j, ", ", c, ") is not consistently oriented");
      }
    }
  }
  if (r.ok)
    for (const Below &e : below_floor) {
      if (on_waist(s, e.i, e.j))
        ++r.waist_edges;
      else
        min_off_waist = std::min(min_off_waist, e.l);
    }
  // The links are sound: components can be counted even if an edge length
  // fails below (measure() reported 0 components for such a surface).
  const bool sound = r.ok;
  if (r.ok && r.num_edges > 0) {
    r.mean_edge = sum_len / static_cast<double>(r.num_edges);
    r.mean_valence = static_cast<double>(valence_sum) / n;
    if (r.long_edges > 0)
      fail(r.long_edges, " edges are longer than r_max = ", prm.r_max, " (longest ", r.max_edge,
           ")");
    if (min_off_waist < kShortEdgeFloor * prm.r_min)
      fail("an edge of length ", min_off_waist, " is shorter than ", kShortEdgeFloor,
           " x r_min = ", kShortEdgeFloor * prm.r_min);
    if (r.num_edges >= kSmallSurfaceEdges &&
        static_cast<double>(r.short_edges) > kShortEdgeFraction * static_cast<double>(r.num_edges))
      fail(r.short_edges, " of ", r.num_edges, " edges are shorter than r_min = ", prm.r_min,
           " (more than ", 100.0 * kShortEdgeFraction, "%)");
  }
  if (sound) {
    r.components = s.count_components();
    if (s.initial_components() > 0 && r.components != s.initial_components())
      fail("the surface has ", r.components, " connected components but started with ",
           s.initial_components());
  }
  if (r.ok && crossings) {
    const auto tris = s.triangle_list();
    const auto pairs =
        find_self_intersections(std::span<const glm::vec3>(P.data(), P.size()), tris);
    r.crossing_pairs = static_cast<int64_t>(pairs.size());
    if (!pairs.empty()) {
      const auto &a = tris[static_cast<std::size_t>(pairs[0][0])];
      const auto &b = tris[static_cast<std::size_t>(pairs[0][1])];
      const glm::vec3 at = (P[a[0]] + P[a[1]] + P[a[2]]) / 3.0f;
      fail("the surface passes through itself: ", r.crossing_pairs,
           " pairs of triangles cross, the first (", a[0], ", ", a[1], ", ", a[2], ") and (", b[0],
           ", ", b[1], ", ", b[2], ") near (", at.x, ", ", at.y, ", ", at.z, ")");
    }
  }
  if (r.min_edge == std::numeric_limits<double>::infinity())
    r.min_edge = 0.0;
  r.problem = why.str();
  return r;
}

CheckReport check(const Surface &s, bool crossings) {
  CheckReport r = measure(s, crossings);
  if (!r.ok)
    throw InvariantError("surface invariant failed: " + r.problem);
  return r;
}

} // namespace velogrow
