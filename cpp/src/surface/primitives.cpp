#include "velogrow/surface/primitives.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/core/number_text.hpp"
#include "velogrow/sim/growth_limit.hpp"
#include "velogrow/surface/from_mesh.hpp"
#include "velogrow/surface/precision.hpp"

namespace velogrow {

namespace {

constexpr double kPi = 3.14159265358979323846;

using Tri = std::array<int32_t, 3>;

/// A triangle soup with shared vertices, before it becomes a Surface.
struct Mesh {
  std::vector<glm::vec3> pos;
  std::vector<Tri> tris;
};

struct EdgeRange {
  float min = std::numeric_limits<float>::max();
  float max = 0.0f;
};

EdgeRange edge_range(const Mesh &m) {
  EdgeRange r;
  for (const Tri &t : m.tris)
    for (int c = 0; c < 3; ++c) {
      const float l = glm::length(m.pos[t[c]] - m.pos[t[(c + 1) % 3]]);
      r.min = std::min(r.min, l);
      r.max = std::max(r.max, l);
    }
  return r;
}

/// How far the edge lengths stray from [r_min, r_max] (<= 1: inside). The
/// smallest score centres the range on a log scale.
double fit_score(const EdgeRange &e, const Params &p) {
  return std::max(static_cast<double>(p.r_min) / std::max(e.min, 1e-30f),
                  static_cast<double>(e.max) / p.r_max);
}

void check_length(const char *what, float v) {
  if (!std::isfinite(v) || !(v > 0.0f))
    throw InvalidInput(std::string(what) + " = " + six_digits(v) +
                       " is invalid: it must be a positive finite length");
}

/// Throws the "too small for this spacing" error. `fit_edge` is the edge
/// length the coarsest possible mesh of this size would have; scaling the
/// spacing so that r_min equals it (keeping r_max / r_min) fits.
[[noreturn]] void throw_too_small(const std::string &what, double fit_edge, const Params &p) {
  const double ratio = static_cast<double>(p.r_max) / p.r_min;
  const double fit_min = 0.98 * fit_edge; // a little margin below the exact fit
  throw InvalidInput(
      what + " is too small to hold a surface at the spacing r_min = " + six_digits(p.r_min) +
      ", r_max = " + six_digits(p.r_max) + " (its coarsest mesh has edges of " +
      six_digits(fit_edge) + "); use r_max <= " + six_digits(fit_min * ratio) +
      " with r_min <= " + six_digits(fit_min) + ", or make it larger");
}

/// A primitive reaching `reach` from the origin (its centre) where float32
/// positions are too coarse for r_min (surface/precision.hpp) is refused by
/// size: it was built, then its first step asked to move it nearer the origin.
void check_reach(const std::string &what, double reach, const Params &p) {
  const double limit = max_coordinate_for(p.r_min);
  if (reach <= limit)
    return;
  throw InvalidInput(
      what + " reaches " + six_digits(reach) + " from its centre, where float32 positions are " +
      six_digits(std::ldexp(1.0, std::ilogb(reach) - 23)) +
      " apart: too coarse for r_min = " + six_digits(p.r_min) + "; make it at most " +
      six_digits(2.0 * limit) + " across, or raise r_min and r_max together");
}

void check_point_count(const std::string &what, double points, double area, const Params &p) {
  if (points <= static_cast<double>(kMaxPoints))
    return;
  // Points scale with area / r^2.
  const double r_fit = p.r_max * std::sqrt(points / static_cast<double>(kMaxPoints));
  throw InvalidInput(what + " would need about " + six_digits(points) +
                     " points at r_max = " + six_digits(p.r_max) + " (area " + six_digits(area) +
                     "); use r_max >= " + six_digits(r_fit));
}

// --- sphere -------------------------------------------------------------------

Mesh octahedron(float radius) {
  Mesh m;
  m.pos = {{radius, 0, 0},  {-radius, 0, 0}, {0, radius, 0},
           {0, -radius, 0}, {0, 0, radius},  {0, 0, -radius}};
  m.tris = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

/// A class-I geodesic sphere: each icosahedron face split into n^2
/// triangles with points placed by spherical (sin-weighted) interpolation of
/// the face's corners; edge lengths vary by about 1.2x. (Laplacian smoothing
/// would make them less even, not more.)
Mesh icosphere(int n, float radius) {
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  const std::array<glm::dvec3, 12> corner = {{{-1, phi, 0},
                                              {1, phi, 0},
                                              {-1, -phi, 0},
                                              {1, -phi, 0},
                                              {0, -1, phi},
                                              {0, 1, phi},
                                              {0, -1, -phi},
                                              {0, 1, -phi},
                                              {phi, 0, -1},
                                              {phi, 0, 1},
                                              {-phi, 0, -1},
                                              {-phi, 0, 1}}};
  std::array<Tri, 20> faces = {{{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}}};
  for (Tri &f : faces) {
    const glm::dvec3 a = corner[f[0]], b = corner[f[1]], c = corner[f[2]];
    if (glm::dot(glm::cross(b - a, c - a), a + b + c) < 0.0)
      std::swap(f[1], f[2]);
  }
  Mesh m;
  // Points on shared corners and edges are keyed by the icosahedron vertices
  // they interpolate, so neighbouring faces reuse them.
  std::map<std::array<int64_t, 4>, int32_t> ids;
  auto vertex = [&](int face, int i, int j) -> int32_t {
    const Tri &f = faces[face];
    const std::array<int, 3> w = {n - i - j, i, j};
    // Canonical key: the (corner, weight) pairs with a non-zero weight.
    std::array<std::pair<int64_t, int64_t>, 3> nz{};
    int count = 0;
    for (int c = 0; c < 3; ++c)
      if (w[c] != 0)
        nz[count++] = {f[c], w[c]};
    if (count == 2 && nz[1].first < nz[0].first)
      std::swap(nz[0], nz[1]);
    std::array<int64_t, 4> key{};
    if (count == 1)
      key = {0, nz[0].first, 0, 0};
    else if (count == 2)
      key = {1, nz[0].first, nz[1].first, nz[1].second};
    else
      key = {2, face, i, j};
    auto it = ids.find(key);
    if (it != ids.end())
      return it->second;
    // Weights sin(w alpha) make the points equally spaced in arc along the
    // icosahedron's edges (slerp) and much more even inside than a plain
    // projection of the flat subdivision.
    const double alpha = std::acos(1.0 / std::sqrt(5.0));
    glm::dvec3 p(0.0);
    for (int c = 0; c < 3; ++c)
      p += glm::normalize(corner[f[c]]) * std::sin(alpha * w[c] / n);
    const auto id = static_cast<int32_t>(m.pos.size());
    m.pos.push_back(glm::vec3(glm::normalize(p) * static_cast<double>(radius)));
    ids.emplace(key, id);
    return id;
  };
  for (int face = 0; face < 20; ++face)
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        m.tris.push_back({vertex(face, i, j), vertex(face, i + 1, j), vertex(face, i, j + 1)});
        if (i + j < n - 1)
          m.tris.push_back(
              {vertex(face, i + 1, j), vertex(face, i + 1, j + 1), vertex(face, i, j + 1)});
      }
  return m;
}

// --- disc and plane -------------------------------------------------------------

/// Triangulates the strip between two point rows by always taking the shorter
/// diagonal. Walking along the rows, `left` lies to the left of `right`, so
/// the triangles are counter-clockwise seen from the side where walking
/// direction x left-offset points. `closed` joins the ends (rings).
void zip(Mesh &m, const std::vector<int32_t> &right, const std::vector<int32_t> &left,
         bool closed) {
  const std::size_t a = right.size(), b = left.size();
  const std::size_t a_end = closed ? a : a - 1, b_end = closed ? b : b - 1;
  auto R = [&](std::size_t i) { return right[i % a]; };
  auto L = [&](std::size_t j) { return left[j % b]; };
  std::size_t i = 0, j = 0;
  while (i < a_end || j < b_end) {
    bool advance_right;
    if (i == a_end)
      advance_right = false;
    else if (j == b_end)
      advance_right = true;
    else
      advance_right =
          glm::length(m.pos[R(i + 1)] - m.pos[L(j)]) <= glm::length(m.pos[R(i)] - m.pos[L(j + 1)]);
    if (advance_right) {
      m.tris.push_back({R(i), R(i + 1), L(j)});
      ++i;
    } else {
      m.tris.push_back({R(i), L(j + 1), L(j)});
      ++j;
    }
  }
}

/// Concentric rings: ring k (radius k * radius / rings) has 6k points; edge
/// lengths vary by about 1.45x (radial h, chords ~1.05 h, diagonals where the
/// rings' points line up ~1.45 h).
Mesh disc_mesh(int rings, float radius) {
  Mesh m;
  m.pos.push_back(glm::vec3(0.0f));
  std::vector<int32_t> inner = {0}, outer;
  for (int k = 1; k <= rings; ++k) {
    const double r = static_cast<double>(radius) * k / rings;
    outer.clear();
    for (int q = 0; q < 6 * k; ++q) {
      const double a = 2.0 * kPi * q / (6.0 * k);
      outer.push_back(static_cast<int32_t>(m.pos.size()));
      m.pos.push_back(glm::vec3(static_cast<float>(r * std::cos(a)),
                                static_cast<float>(r * std::sin(a)), 0.0f));
    }
    if (k == 1) {
      for (int q = 0; q < 6; ++q)
        m.tris.push_back({0, outer[q], outer[(q + 1) % 6]});
    } else {
      // Walking counter-clockwise, the inner ring is on the left.
      zip(m, outer, inner, true);
    }
    inner.swap(outer);
  }
  return m;
}

/// How the odd rows of the plane lattice place their interior points.
struct PlaneLayout {
  int nx = 1;           ///< segments of the even rows
  int ny = 1;           ///< rows - 1
  int odd_inner = 0;    ///< interior points of an odd row
  double odd_gap = 0.0; ///< distance from a side to the first interior point
};

/// Rows of a triangular lattice with straight sides: even rows have nx + 1
/// evenly spaced points, odd rows both side points plus `odd_inner` points
/// set between, so the rows interleave.
Mesh plane_mesh(const PlaneLayout &l, float sx, float sy, int rows_limit) {
  Mesh m;
  const int ny = std::min(l.ny, rows_limit);
  std::vector<int32_t> below, row;
  for (int j = 0; j <= ny; ++j) {
    const float y = -0.5f * sy + sy * static_cast<float>(j) / static_cast<float>(l.ny);
    row.clear();
    std::vector<double> xs;
    if (j % 2 == 0) {
      for (int i = 0; i <= l.nx; ++i)
        xs.push_back(static_cast<double>(sx) * i / l.nx);
    } else {
      xs.push_back(0.0);
      if (l.odd_inner == 1) {
        xs.push_back(0.5 * sx);
      } else if (l.odd_inner > 1) {
        const double step = (sx - 2.0 * l.odd_gap) / (l.odd_inner - 1);
        for (int i = 0; i < l.odd_inner; ++i)
          xs.push_back(l.odd_gap + step * i);
      }
      xs.push_back(sx);
    }
    for (double x : xs) {
      row.push_back(static_cast<int32_t>(m.pos.size()));
      m.pos.push_back(glm::vec3(static_cast<float>(x - 0.5 * sx), y, 0.0f));
    }
    if (j > 0)
      zip(m, below, row, false); // walking +x, the upper row is on the left
    below.swap(row);
  }
  return m;
}

// --- finishing -------------------------------------------------------------

/// Builds the surface and restores the exact shape, normals and uv. A mesh
/// with every edge in [r_min, r_max] is used as it is: resample_to_density
/// would relax it at least once, which un-evens the disc's rings and can
/// leave short edges. Otherwise (no regular layout fits this size and
/// spacing, e.g. a small sphere with r_max = 1.5 r_min) the mesh goes
/// through from_mesh's topology-preserving remeshing.
template <class Fix> Surface finish(const Mesh &m, const Params &params, Fix fix) {
  Surface s = fit_score(edge_range(m), params) <= 1.0 + 1e-4
                  ? Surface::from_triangles(m.pos, m.tris, params)
                  : from_mesh(m.pos, m.tris, params);
  auto &pos = s.positions();
  auto &nrm = s.normals();
  auto &uv = s.uvs();
  for (int32_t i = 0; i < s.num_points(); ++i)
    fix(pos[i], nrm[i], uv[i], s.is_boundary(i));
  s.set_initial_components(s.count_components());
  return s;
}

} // namespace

Surface make_sphere(float radius, const Params &params) {
  params.validate();
  check_length("sphere radius", radius);
  const double area = 4.0 * kPi * radius * radius;
  // The coarsest closed surface kept at valence >= 4 is the octahedron.
  const double octa_edge = std::sqrt(2.0) * radius;
  if (octa_edge < params.r_min)
    throw_too_small("a sphere of radius " + six_digits(radius), octa_edge, params);
  check_reach("a sphere of radius " + six_digits(radius), radius, params);
  const double target = 0.5 * (params.r_min + params.r_max);
  // 20 n^2 near-equilateral triangles of side `target` cover the area.
  const double n_est = std::sqrt(area / (20.0 * std::sqrt(3.0) / 4.0 * target * target));
  check_point_count("a sphere of radius " + six_digits(radius), 10.0 * n_est * n_est + 2.0, area,
                    params);
  const int n0 = std::max(1, static_cast<int>(std::lround(n_est)));
  Mesh best = octahedron(radius);
  double best_score = fit_score(edge_range(best), params);
  for (int n = std::max(1, n0 - 1); n <= n0 + 1; ++n) {
    Mesh m = icosphere(n, radius);
    const double score = fit_score(edge_range(m), params);
    if (score < best_score) {
      best_score = score;
      best = std::move(m);
    }
  }
  return finish(best, params, [&](glm::vec3 &p, glm::vec3 &nrm, glm::vec2 &uv, bool) {
    const float l = glm::length(p);
    const glm::vec3 d = l > 0.0f ? p / l : glm::vec3(0.0f, 0.0f, 1.0f);
    p = d * radius;
    nrm = d;
    const double lon = std::atan2(static_cast<double>(d.y), static_cast<double>(d.x));
    const double lat = std::asin(std::clamp(static_cast<double>(d.z), -1.0, 1.0));
    uv =
        glm::vec2(static_cast<float>(lon / (2.0 * kPi) + 0.5), static_cast<float>(lat / kPi + 0.5));
  });
}

Surface make_disc(float radius, const Params &params) {
  params.validate();
  check_length("disc radius", radius);
  // The coarsest disc is a hexagon with edges of length `radius`.
  if (radius < params.r_min)
    throw_too_small("a disc of radius " + six_digits(radius), radius, params);
  check_reach("a disc of radius " + six_digits(radius), radius, params);
  const double area = kPi * radius * radius;
  // Ring spacing h gives edges in about [h, 1.45 h].
  const double h_target = std::sqrt(params.r_min * params.r_max / 1.45);
  const double rings_est = radius / h_target;
  check_point_count("a disc of radius " + six_digits(radius), 3.0 * rings_est * rings_est + 1.0,
                    area, params);
  const int r0 = std::max(1, static_cast<int>(std::lround(rings_est)));
  Mesh best;
  double best_score = std::numeric_limits<double>::max();
  for (int rings = std::max(1, r0 - 1); rings <= r0 + 1; ++rings) {
    Mesh m = disc_mesh(rings, radius);
    const double score = fit_score(edge_range(m), params);
    if (score < best_score) {
      best_score = score;
      best = std::move(m);
    }
  }
  return finish(best, params, [&](glm::vec3 &p, glm::vec3 &nrm, glm::vec2 &uv, bool boundary) {
    p.z = 0.0f;
    const float l = std::sqrt(p.x * p.x + p.y * p.y);
    if (boundary && l > 0.0f) {
      p.x *= radius / l;
      p.y *= radius / l;
    }
    nrm = glm::vec3(0.0f, 0.0f, 1.0f);
    uv = glm::vec2(0.5f + 0.5f * p.x / radius, 0.5f + 0.5f * p.y / radius);
  });
}

Surface make_plane(float size_x, float size_y, const Params &params) {
  params.validate();
  check_length("plane size_x", size_x);
  check_length("plane size_y", size_y);
  // The coarsest plane is two triangles with sides size_x and size_y.
  const float smaller = std::min(size_x, size_y);
  if (smaller < params.r_min)
    throw_too_small("a plane of " + six_digits(size_x) + " x " + six_digits(size_y), smaller,
                    params);
  check_reach("a plane of " + six_digits(size_x) + " x " + six_digits(size_y),
              0.5 * std::max(size_x, size_y), params);
  const double area = static_cast<double>(size_x) * size_y;
  const double target = 0.5 * (params.r_min + params.r_max);
  const double row_height = target * std::sqrt(3.0) / 2.0;
  check_point_count("a plane of " + six_digits(size_x) + " x " + six_digits(size_y),
                    (size_x / target + 1.0) * (size_y / row_height + 1.0), area, params);
  // Rows run along x, or (transposed) along y; every row pair of the lattice
  // is alike, so three rows score a layout.
  PlaneLayout best;
  bool best_transposed = false;
  double best_score = std::numeric_limits<double>::max();
  for (bool transposed : {false, true}) {
    const float along = transposed ? size_y : size_x, across = transposed ? size_x : size_y;
    const int nx0 = std::max(1, static_cast<int>(std::lround(along / target)));
    const int ny0 = std::max(1, static_cast<int>(std::lround(across / row_height)));
    for (int nx = std::max(1, nx0 - 1); nx <= nx0 + 1; ++nx)
      for (int ny = std::max(1, ny0 - 1); ny <= ny0 + 1; ++ny) {
        const double dx = static_cast<double>(along) / nx;
        std::vector<PlaneLayout> layouts;
        layouts.push_back({nx, ny, nx - 1, dx});                     // aligned columns
        layouts.push_back({nx, ny, nx, along / (nx + 1.0)});         // evenly spread
        for (double g : {0.75, 0.85})                                // interleaved,
          if (nx >= 2 && (along - 2.0 * g * dx) / (nx - 1) > g * dx) // taper at sides
            layouts.push_back({nx, ny, nx, g * dx});
        for (const PlaneLayout &l : layouts) {
          const double score = fit_score(edge_range(plane_mesh(l, along, across, 2)), params);
          if (score < best_score - 1e-9) {
            best_score = score;
            best = l;
            best_transposed = transposed;
          }
        }
      }
  }
  Mesh m = best_transposed ? plane_mesh(best, size_y, size_x, best.ny)
                           : plane_mesh(best, size_x, size_y, best.ny);
  if (best_transposed) {
    // Swapping x and y mirrors the plane; reverse the triangles to keep +z.
    for (glm::vec3 &p : m.pos)
      std::swap(p.x, p.y);
    for (Tri &t : m.tris)
      std::swap(t[1], t[2]);
  }
  return finish(m, params, [&](glm::vec3 &p, glm::vec3 &nrm, glm::vec2 &uv, bool) {
    p.z = 0.0f;
    nrm = glm::vec3(0.0f, 0.0f, 1.0f);
    uv = glm::vec2(p.x / size_x + 0.5f, p.y / size_y + 0.5f);
  });
}

} // namespace velogrow
