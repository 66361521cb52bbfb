#include "velogrow/sim/local_crossings.hpp"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "velogrow/geom/triangle_contact.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

namespace {
// Whether u lies strictly on one side of t's plane, by a margin far above
// the rounding of the float arithmetic (about 1e-6 of the products; the
// margin is 1e-4 of them): then they do not meet. The margin counts t's
// extent too: the rounded normal tilts t's own corners off its plane by a
// few float epsilons of it, so the test holds for slivers as well.
bool apart_by_plane(const PlacedTriangle &t, const PlacedTriangle &u) {
  int above = 0, below = 0;
  for (const glm::vec3 &x : u.at) {
    const glm::vec3 d = x - t.at[0];
    const float h = glm::dot(t.n, d);
    const float m = t.margin * (std::abs(d.x) + std::abs(d.y) + std::abs(d.z) + t.span);
    above += static_cast<int>(h > m);
    below += static_cast<int>(h < -m);
  }
  return above == 3 || below == 3;
}
// Whether an axis in the plane of t or u, across one of its edges,
// separates their projections by a margin far above rounding. Catches the
// pairs the plane tests cannot: triangles side by side in nearly one plane,
// as neighbouring triangles of a smooth patch are.
bool apart_in_plane(const PlacedTriangle &t, const PlacedTriangle &u) {
  const glm::vec3 o = t.at[0];
  glm::vec3 dt[3], du[3];
  float extent = 0.0f;
  for (int k = 0; k < 3; ++k) {
    dt[k] = t.at[k] - o, du[k] = u.at[k] - o;
    extent = std::max({extent, std::abs(dt[k].x) + std::abs(dt[k].y) + std::abs(dt[k].z),
                       std::abs(du[k].x) + std::abs(du[k].y) + std::abs(du[k].z)});
  }
  for (const PlacedTriangle *f : {&t, &u})
    for (int k = 0; k < 3; ++k) {
      const glm::vec3 axis = glm::cross(f->n, f->at[k == 2 ? 0 : k + 1] - f->at[k]);
      const float m = 1e-4f * (std::abs(axis.x) + std::abs(axis.y) + std::abs(axis.z)) * extent;
      float tlo = glm::dot(axis, dt[0]), thi = tlo, ulo = glm::dot(axis, du[0]), uhi = ulo;
      for (int c = 1; c < 3; ++c) {
        const float a = glm::dot(axis, dt[c]), b = glm::dot(axis, du[c]);
        tlo = std::min(tlo, a), thi = std::max(thi, a);
        ulo = std::min(ulo, b), uhi = std::max(uhi, b);
      }
      if (thi + m < ulo || uhi + m < tlo)
        return true;
    }
  return false;
}
} // namespace

void PlacedTriangle::place(const glm::vec3 &a, const glm::vec3 &b, const glm::vec3 &c) {
  at[0] = a, at[1] = b, at[2] = c;
  lo = glm::min(glm::min(a, b), c);
  hi = glm::max(glm::max(a, b), c);
  const glm::vec3 e1 = b - a, e2 = c - a;
  n = glm::cross(e1, e2);
  margin = 1e-4f * std::sqrt(glm::dot(e1, e1) * glm::dot(e2, e2));
  span = std::abs(e1.x) + std::abs(e1.y) + std::abs(e1.z) + std::abs(e2.x) + std::abs(e2.y) +
         std::abs(e2.z);
}

namespace {
// The points within `rings` edges of `seeds` into scratch.points, stamped.
void points_around(const Surface &s, std::span<const int32_t> seeds, int rings,
                   NearbyScratch &scratch) {
  auto &stamp = scratch.stamp;
  if (stamp.size() < static_cast<std::size_t>(s.num_points()))
    stamp.resize(static_cast<std::size_t>(s.num_points()), 0);
  if (++scratch.generation == 0) {
    std::fill(stamp.begin(), stamp.end(), 0);
    scratch.generation = 1;
  }
  const uint32_t gen = scratch.generation;
  auto in = [&](int32_t x) { return stamp[static_cast<std::size_t>(x)] == gen; };
  auto &pts = scratch.points;
  pts.clear();
  for (int32_t x : seeds)
    if (!in(x)) {
      stamp[static_cast<std::size_t>(x)] = gen;
      pts.push_back(x);
    }
  std::size_t begin = 0;
  for (int k = 0; k < rings; ++k) {
    const std::size_t end = pts.size();
    for (std::size_t h = begin; h < end; ++h)
      for (int32_t y : s.ring(pts[h]))
        if (!in(y)) {
          stamp[static_cast<std::size_t>(y)] = gen;
          pts.push_back(y);
        }
    begin = end;
  }
}

// The triangles of the fans of scratch.points for which keep(x, a, b) holds
// (corners sorted), each once: from the smallest of its corners in the set.
template <class Keep> void fan_triangles(const Surface &s, NearbyScratch &scratch, Keep keep) {
  const auto &stamp = scratch.stamp;
  const uint32_t gen = scratch.generation;
  auto in = [&](int32_t x) { return stamp[static_cast<std::size_t>(x)] == gen; };
  auto &tris = scratch.triangles;
  tris.clear();
  for (int32_t x : scratch.points) {
    const auto r = s.ring(x);
    const int v = static_cast<int>(r.size());
    const int faces = s.is_boundary(x) ? v - 1 : v;
    for (int k = 0; k < faces; ++k) {
      const int32_t a = r[k], b = r[k + 1 == v ? 0 : k + 1];
      if (!keep(x, a, b) || (in(a) && a < x) || (in(b) && b < x))
        continue;
      TriangleIds t{x, a, b};
      if (t[0] > t[1])
        std::swap(t[0], t[1]);
      if (t[1] > t[2])
        std::swap(t[1], t[2]);
      if (t[0] > t[1])
        std::swap(t[0], t[1]);
      tris.push_back(t);
    }
  }
}
} // namespace

void triangles_around(const Surface &s, std::span<const int32_t> seeds, int rings,
                      NearbyScratch &scratch) {
  points_around(s, seeds, rings, scratch);
  fan_triangles(s, scratch, [](int32_t, int32_t, int32_t) { return true; });
}

void triangles_around(const Surface &s, std::span<const int32_t> seeds, int rings, glm::vec3 lo,
                      glm::vec3 hi, NearbyScratch &scratch) {
  points_around(s, seeds, rings, scratch);
  const glm::vec3 *P = s.positions().data();
  fan_triangles(s, scratch, [&](int32_t x, int32_t a, int32_t b) {
    return boxes_meet(glm::min(glm::min(P[x], P[a]), P[b]), glm::max(glm::max(P[x], P[a]), P[b]),
                      lo, hi);
  });
}

bool triangles_cross(const PlacedTriangle &a, const PlacedTriangle &b) {
  // Closed boxes: triangles that touch share a box face.
  if (!boxes_meet(a.lo, a.hi, b.lo, b.hi))
    return false;
  if (apart_by_plane(a, b) || apart_by_plane(b, a) || apart_in_plane(a, b))
    return false;
  const glm::dvec3 t[3] = {glm::dvec3(a.at[0]), glm::dvec3(a.at[1]), glm::dvec3(a.at[2])};
  const glm::dvec3 u[3] = {glm::dvec3(b.at[0]), glm::dvec3(b.at[1]), glm::dvec3(b.at[2])};
  return triangles_meet(t, u);
}

bool triangles_cross(const glm::vec3 a[3], const glm::vec3 b[3]) {
  PlacedTriangle t, u;
  t.place(a[0], a[1], a[2]);
  u.place(b[0], b[1], b[2]);
  return triangles_cross(t, u);
}

void patch_crossings(const Surface &s, int32_t centre, const glm::vec3 *before,
                     const glm::vec3 *after, NearbyScratch &scratch, std::vector<int32_t> &out) {
  const int32_t seed[1] = {centre};
  triangles_around(s, seed, 2, scratch);
  const auto &tris = scratch.triangles;
  auto &placed = scratch.placed;
  auto &moves = scratch.moves;
  placed.resize(tris.size());
  moves.resize(tris.size());
  bool any = false;
  for (std::size_t k = 0; k < tris.size(); ++k) {
    const auto &t = tris[k];
    placed[k].place(after[t[0]], after[t[1]], after[t[2]]);
    moves[k] =
        after[t[0]] != before[t[0]] || after[t[1]] != before[t[1]] || after[t[2]] != before[t[2]];
    any |= moves[k] != 0;
  }
  if (!any)
    return;
  for (std::size_t a = 0; a < tris.size(); ++a)
    for (std::size_t b = a + 1; b < tris.size(); ++b) {
      if (!(moves[a] || moves[b]) || share_a_corner(tris[a], tris[b]) ||
          !triangles_cross(placed[a], placed[b]))
        continue;
      glm::vec3 t0[3], u0[3];
      for (int c = 0; c < 3; ++c) {
        t0[c] = before[tris[a][static_cast<std::size_t>(c)]];
        u0[c] = before[tris[b][static_cast<std::size_t>(c)]];
      }
      if (triangles_cross(t0, u0))
        continue; // met before: not made by this move
      out.insert(out.end(), tris[a].begin(), tris[a].end());
      out.insert(out.end(), tris[b].begin(), tris[b].end());
    }
}

} // namespace velogrow
