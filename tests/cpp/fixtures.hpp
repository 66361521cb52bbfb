#pragma once
// Small surfaces built directly from triangles, so tests of the step and the
// resampling do not depend on the primitive constructors.
#include <algorithm>
#include <array>
#include <map>
#include <cmath>
#include <vector>

#include <glm/geometric.hpp>

#include "velogrow/surface/surface.hpp"

namespace velogrow::testing {

/// Octahedron of circumradius r (closed, 6 points, valence 4).
inline Surface octahedron(float r, const Params &p = {}) {
  std::vector<glm::vec3> v = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  std::vector<std::array<int32_t, 3>> f = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                           {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return Surface::from_triangles(v, f, p);
}

/// Icosphere of radius r subdivided `levels` times (closed, outward).
inline Surface icosphere(float r, int levels, const Params &p = {}) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<glm::vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                              {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                              {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<int32_t, 3>> f = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::vector<std::array<int32_t, 3>> g;
    std::map<std::pair<int32_t, int32_t>, int32_t> mid;
    auto m = [&](int32_t a, int32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end())
        return it->second;
      v.push_back(0.5f * (v[a] + v[b]));
      return mid[key] = static_cast<int32_t>(v.size() - 1);
    };
    for (auto &t3 : f) {
      const int32_t a = m(t3[0], t3[1]), b = m(t3[1], t3[2]), c = m(t3[2], t3[0]);
      g.push_back({t3[0], a, c});
      g.push_back({t3[1], b, a});
      g.push_back({t3[2], c, b});
      g.push_back({a, b, c});
    }
    f = g;
  }
  for (auto &x : v)
    x = r * glm::normalize(x);
  return Surface::from_triangles(v, f, p);
}

/// Flat square grid of nx x ny cells of side h in the plane z = z0, normals
/// +z (or -z when flip), centred at the origin.
inline Surface grid_patch(int nx, int ny, float h, float z0 = 0.0f, bool flip = false,
                          const Params &p = {}) {
  std::vector<glm::vec3> v;
  std::vector<std::array<int32_t, 3>> f;
  for (int y = 0; y <= ny; ++y)
    for (int x = 0; x <= nx; ++x)
      v.push_back({(x - nx / 2.0f) * h, (y - ny / 2.0f) * h, z0});
  auto id = [&](int x, int y) { return static_cast<int32_t>(y * (nx + 1) + x); };
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      std::array<int32_t, 3> a = {id(x, y), id(x + 1, y), id(x + 1, y + 1)};
      std::array<int32_t, 3> b = {id(x, y), id(x + 1, y + 1), id(x, y + 1)};
      if (flip) {
        std::swap(a[1], a[2]);
        std::swap(b[1], b[2]);
      }
      f.push_back(a);
      f.push_back(b);
    }
  return Surface::from_triangles(v, f, p);
}

/// Two cells x cells grids of side h facing each other at z = +-half_gap
/// (by default the thesis' figure 4.12 case): one surface of two components,
/// the lower grid's points first.
inline Surface facing_sheets(float half_gap = 2.0f, const Params &p = {}, float h = 0.7f,
                             int cells = 12) {
  Surface top = grid_patch(cells, cells, h, half_gap, true, p);
  Surface bottom = grid_patch(cells, cells, h, -half_gap, false, p);
  std::vector<glm::vec3> v;
  std::vector<std::array<int32_t, 3>> f;
  for (const Surface *s : {&bottom, &top}) {
    const auto off = static_cast<int32_t>(v.size());
    for (int32_t i = 0; i < s->num_points(); ++i)
      v.push_back(s->positions()[i]);
    for (auto t : s->triangle_list())
      f.push_back({t[0] + off, t[1] + off, t[2] + off});
  }
  return Surface::from_triangles(v, f, p);
}

/// One ring of a ring_tube: its height, radius and the angles of its three
/// points.
struct TubeRing {
  float z, radius, angle[3];
};

/// A closed tube of 3-point rings (each ring's points, in order, are points
/// 3 k .. 3 k + 2), each pair of rings joined by a band of six triangles,
/// capped by an apex at z = z_bottom (point 3 n) and z = z_top (3 n + 1).
inline Surface ring_tube(const std::vector<TubeRing> &rings, float z_bottom, float z_top,
                         const Params &p = {}) {
  std::vector<glm::vec3> v;
  for (const TubeRing &r : rings)
    for (float a : r.angle)
      v.push_back({r.radius * std::cos(a), r.radius * std::sin(a), r.z});
  const auto bottom = static_cast<int32_t>(v.size()), top = bottom + 1;
  v.push_back({0.0f, 0.0f, z_bottom});
  v.push_back({0.0f, 0.0f, z_top});
  std::vector<std::array<int32_t, 3>> f;
  const auto n = static_cast<int32_t>(rings.size());
  for (int32_t r = 0; r + 1 < n; ++r)
    for (int32_t k = 0; k < 3; ++k) {
      const int32_t a = 3 * r + k, b = 3 * r + (k + 1) % 3;
      f.push_back({a, b, b + 3});
      f.push_back({a, b + 3, a + 3});
    }
  const int32_t last = 3 * (n - 1);
  for (int32_t k = 0; k < 3; ++k) {
    f.push_back({bottom, (k + 1) % 3, k});
    f.push_back({top, last + k, last + (k + 1) % 3});
  }
  return Surface::from_triangles(v, f, p);
}

} // namespace velogrow::testing
