// from_mesh: Blender-style polygon meshes to surfaces at the surface density.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/surface/check.hpp"
#include "topology.hpp"
#include "velogrow/surface/from_mesh.hpp"

namespace velogrow {
namespace {

constexpr float kPi = 3.14159265358979f;

/// A polygon mesh as Blender gives it: vertices, flattened loops, sizes.
struct PolyMesh {
  std::vector<glm::vec3> v;
  std::vector<int32_t> idx, sizes;

  int32_t vertex(const glm::vec3 &p) {
    v.push_back(p);
    return static_cast<int32_t>(v.size() - 1);
  }
  void face(std::initializer_list<int32_t> f) { face(std::vector<int32_t>(f)); }
  void face(const std::vector<int32_t> &f) {
    idx.insert(idx.end(), f.begin(), f.end());
    sizes.push_back(static_cast<int32_t>(f.size()));
  }
  /// Appends another mesh (a loose part).
  void append(const PolyMesh &o) {
    const auto base = static_cast<int32_t>(v.size());
    v.insert(v.end(), o.v.begin(), o.v.end());
    for (int32_t i : o.idx)
      idx.push_back(i + base);
    sizes.insert(sizes.end(), o.sizes.begin(), o.sizes.end());
  }
  Surface build(const Params &p = {}) const { return from_mesh(v, idx, sizes, p); }
};

/// Axis-aligned cube of side `size` centred at c, six quads facing outward
/// (or inward when `inward`).
PolyMesh cube(float size, glm::vec3 c = glm::vec3(0.0f), bool inward = false) {
  PolyMesh m;
  const float h = 0.5f * size;
  for (int i = 0; i < 8; ++i)
    m.vertex(c + glm::vec3(i & 1 ? h : -h, i & 2 ? h : -h, i & 4 ? h : -h));
  std::vector<std::vector<int32_t>> faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (auto f : faces) {
    if (inward)
      std::reverse(f.begin(), f.end());
    m.face(f);
  }
  return m;
}

/// Blender's UV sphere: poles with `segments`-valent triangle fans, quads
/// between.
PolyMesh uv_sphere(float radius, int segments = 32, int rings = 16) {
  PolyMesh m;
  const int32_t top = m.vertex({0, 0, radius});
  for (int r = 1; r < rings; ++r) {
    const float theta = kPi * static_cast<float>(r) / static_cast<float>(rings);
    for (int s = 0; s < segments; ++s) {
      const float phi = 2.0f * kPi * static_cast<float>(s) / static_cast<float>(segments);
      m.vertex(radius * glm::vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                  std::cos(theta)));
    }
  }
  const int32_t bottom = m.vertex({0, 0, -radius});
  auto at = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    m.face({top, at(1, s), at(1, s + 1)});
    m.face({bottom, at(rings - 1, s + 1), at(rings - 1, s)});
  }
  for (int r = 1; r + 1 < rings; ++r)
    for (int s = 0; s < segments; ++s)
      m.face({at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s + 1)});
  return m;
}

/// An nx x ny grid of cells of side h in z = 0 (faces +z); every second row
/// merges cells pairwise into hexagons and a 3-cell octagon, so there are
/// n-gons with collinear corners.
PolyMesh ngon_grid(int nx, int ny, float h) {
  PolyMesh m;
  for (int y = 0; y <= ny; ++y)
    for (int x = 0; x <= nx; ++x)
      m.vertex({(static_cast<float>(x) - 0.5f * static_cast<float>(nx)) * h,
                (static_cast<float>(y) - 0.5f * static_cast<float>(ny)) * h, 0.0f});
  auto id = [&](int x, int y) { return y * (nx + 1) + x; };
  for (int y = 0; y < ny; ++y) {
    int x = 0;
    while (x < nx) {
      const int w = (y % 2 == 0) ? 1 : std::min(nx - x, x == 0 ? 3 : 2);
      std::vector<int32_t> f;
      for (int k = 0; k <= w; ++k)
        f.push_back(id(x + k, y));
      for (int k = w; k >= 0; --k)
        f.push_back(id(x + k, y + 1));
      m.face(f);
      x += w;
    }
  }
  return m;
}

/// Torus of major radius R, minor radius r, quads.
PolyMesh torus(float R, float r, int nu, int nv) {
  PolyMesh m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const float u = 2.0f * kPi * static_cast<float>(i) / static_cast<float>(nu);
      const float w = 2.0f * kPi * static_cast<float>(j) / static_cast<float>(nv);
      m.vertex({(R + r * std::cos(w)) * std::cos(u), (R + r * std::cos(w)) * std::sin(u),
                r * std::sin(w)});
    }
  auto id = [&](int i, int j) { return (i % nu) * nv + (j % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j)
      m.face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return m;
}

using velogrow::testing::signed_volume;
using velogrow::testing::Topology;
using velogrow::testing::topology;

void expect_invariants(const Surface &s) {
  const Params &p = s.params();
  const CheckReport r = measure(s);
  EXPECT_TRUE(r.ok) << r.problem;
  EXPECT_EQ(r.long_edges, 0);
  EXPECT_LE(r.max_edge, p.r_max * (1.0 + 1e-4));
  EXPECT_GE(r.min_edge, p.r_min * 0.5);
  EXPECT_LE(static_cast<double>(r.short_edges), 0.01 * static_cast<double>(r.num_edges) + 1.0);
  EXPECT_LE(r.max_valence, kMaxValence);
  EXPECT_EQ(s.count_components(), s.initial_components());
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_GE(s.valence(i), s.is_boundary(i) ? 2 : 3) << "point " << i;
}

std::string error_of(const PolyMesh &m, const Params &p = {}) {
  try {
    (void)m.build(p);
  } catch (const InvalidInput &e) {
    return e.what();
  } catch (const std::exception &e) {
    return std::string("WRONG EXCEPTION TYPE: ") + e.what();
  }
  return "";
}

TEST(FromMesh, CubeOfQuadsStaysClosedGenusZeroOutward) {
  for (bool inward : {false, true}) {
    const Surface s = cube(4.0f, glm::vec3(0.0f), inward).build();
    expect_invariants(s);
    const Topology t = topology(s);
    EXPECT_EQ(t.boundary_loops, 0);
    EXPECT_EQ(t.euler(), 2);
    EXPECT_EQ(s.count_components(), 1);
    EXPECT_GT(signed_volume(s), 0.0) << "inward input " << inward;
    // The shape stays close to the cube.
    for (const glm::vec3 &p : s.positions()) {
      const float m = std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
      EXPECT_GT(m, 1.5f);
      EXPECT_LT(m, 2.01f);
    }
    // Normals point outward.
    int outward = 0;
    for (int32_t i = 0; i < s.num_points(); ++i)
      outward += glm::dot(s.normals()[i], s.positions()[i]) > 0.0f;
    EXPECT_EQ(outward, s.num_points());
  }
}

class FromMeshUvSphere : public ::testing::TestWithParam<float> {};

TEST_P(FromMeshUvSphere, HighValencePolesAreReduced) {
  const float radius = GetParam();
  const PolyMesh m = uv_sphere(radius);
  const Surface s = m.build();
  expect_invariants(s);
  const Topology t = topology(s);
  EXPECT_EQ(t.boundary_loops, 0);
  EXPECT_EQ(t.euler(), 2);
  EXPECT_EQ(s.count_components(), 1);
  EXPECT_GT(signed_volume(s), 0.0);
  for (const glm::vec3 &p : s.positions()) {
    EXPECT_LT(glm::length(p), radius * 1.001f);
    EXPECT_GT(glm::length(p), radius * 0.9f);
  }
}

INSTANTIATE_TEST_SUITE_P(FromMeshRadii, FromMeshUvSphere, ::testing::Values(8.0f, 2.0f, 1.2f));

TEST(FromMesh, OpenGridWithNgonsKeepsOneBoundaryLoop) {
  for (float h : {0.3f, 0.8f, 2.5f}) {
    const Surface s = ngon_grid(8, 7, h).build();
    expect_invariants(s);
    const Topology t = topology(s);
    EXPECT_EQ(t.boundary_loops, 1) << "cell " << h;
    EXPECT_EQ(t.euler(), 1) << "cell " << h;
    EXPECT_EQ(s.count_components(), 1);
    for (int32_t i = 0; i < s.num_points(); ++i) {
      EXPECT_NEAR(s.positions()[i].z, 0.0f, 1e-5f);
      EXPECT_GT(s.normals()[i].z, 0.99f) << "the input faces +z";
      EXPECT_GE(s.uvs()[i].x, 0.0f);
      EXPECT_LE(s.uvs()[i].x, 1.0f);
    }
  }
}

TEST(FromMesh, DuplicateAndUnusedVerticesAreWelded) {
  // Every face of the cube has its own four vertices (split normals), plus
  // unused vertices far away.
  const PolyMesh c = cube(3.0f);
  PolyMesh m;
  std::size_t at = 0;
  for (int32_t size : c.sizes) {
    std::vector<int32_t> f;
    for (int32_t k = 0; k < size; ++k)
      f.push_back(m.vertex(c.v[static_cast<std::size_t>(c.idx[at + static_cast<std::size_t>(k)])] +
                           glm::vec3(1e-8f, 0.0f, 0.0f) * static_cast<float>(k)));
    at += static_cast<std::size_t>(size);
    m.face(f);
  }
  m.vertex({1000.0f, 0.0f, 0.0f});
  m.vertex({0.0f, -500.0f, 7.0f});
  const Surface s = m.build();
  expect_invariants(s);
  const Topology t = topology(s);
  EXPECT_EQ(t.boundary_loops, 0);
  EXPECT_EQ(t.euler(), 2);
  EXPECT_EQ(s.count_components(), 1);
  for (const glm::vec3 &p : s.positions())
    EXPECT_LT(glm::length(p), 3.0f);
}

TEST(FromMesh, LoosePartsStaySeparate) {
  PolyMesh m = cube(3.0f, {-5.0f, 0.0f, 0.0f});
  m.append(cube(2.0f, {5.0f, 0.0f, 0.0f}, true));
  const Surface s = m.build();
  expect_invariants(s);
  EXPECT_EQ(s.count_components(), 2);
  EXPECT_EQ(s.initial_components(), 2);
  const Topology t = topology(s);
  EXPECT_EQ(t.boundary_loops, 0);
  EXPECT_EQ(t.euler(), 4);
  EXPECT_GT(signed_volume(s), 0.0);
}

TEST(FromMesh, TorusKeepsGenusAndTubeKeepsTwoLoops) {
  const Surface s = torus(4.0f, 1.5f, 24, 12).build();
  expect_invariants(s);
  EXPECT_EQ(topology(s).euler(), 0);
  EXPECT_EQ(topology(s).boundary_loops, 0);
  EXPECT_GT(signed_volume(s), 0.0);
  // An open tube (cylinder without caps).
  PolyMesh tube;
  const int n = 12;
  for (int z = 0; z <= 4; ++z)
    for (int i = 0; i < n; ++i) {
      const float a = 2.0f * kPi * static_cast<float>(i) / n;
      tube.vertex({2.0f * std::cos(a), 2.0f * std::sin(a), 1.5f * static_cast<float>(z)});
    }
  for (int z = 0; z < 4; ++z)
    for (int i = 0; i < n; ++i)
      tube.face({z * n + i, z * n + (i + 1) % n, (z + 1) * n + (i + 1) % n, (z + 1) * n + i});
  const Surface t = tube.build();
  expect_invariants(t);
  EXPECT_EQ(topology(t).boundary_loops, 2);
  EXPECT_EQ(topology(t).euler(), 0);
}

TEST(FromMesh, TriangleOverloadOrientsAnInconsistentOctahedron) {
  const float r = 3.0f;
  std::vector<glm::vec3> v = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  // Consistent octahedron with every other triangle flipped.
  std::vector<std::array<int32_t, 3>> f = {{0, 2, 4}, {2, 4, 1}, {1, 3, 4}, {3, 4, 0},
                                           {2, 0, 5}, {1, 5, 2}, {3, 1, 5}, {0, 5, 3}};
  const Surface s = from_mesh(v, f, Params{});
  expect_invariants(s);
  EXPECT_EQ(topology(s).euler(), 2);
  EXPECT_GT(signed_volume(s), 0.0);
}

/// The number after "r_max <= " in an error message.
float suggested_r_max(const std::string &msg) {
  const auto at = msg.find("r_max <= ");
  EXPECT_NE(at, std::string::npos) << msg;
  return at == std::string::npos ? 0.0f : std::stof(msg.substr(at + 9));
}

TEST(FromMesh, TinyMeshSaysWhichSpacingFits) {
  for (float size : {0.01f, 0.05f, 0.3f, 0.4f}) {
    const PolyMesh m = cube(size);
    const std::string msg = error_of(m);
    if (size > 0.35f && msg.empty())
      continue; // borderline: it may fit
    ASSERT_FALSE(msg.empty()) << "a cube of " << size << " did not throw";
    EXPECT_NE(msg.find("too small"), std::string::npos) << msg;
    Params p;
    p.r_max = suggested_r_max(msg);
    p.r_min = 0.5f * p.r_max;
    const Surface s = m.build(p);
    expect_invariants(s);
    EXPECT_EQ(topology(s).euler(), 2) << "cube " << size << " at r_max " << p.r_max;
  }
  // A tiny loose part next to a good one is named.
  PolyMesh two = cube(3.0f);
  two.append(cube(0.05f, {4.0f, 0.0f, 0.0f}));
  const std::string msg = error_of(two);
  EXPECT_NE(msg.find("part 1 of 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("r_max <="), std::string::npos) << msg;
}

TEST(FromMesh, BadInputThrowsWithTheOffendingValue) {
  PolyMesh nan = cube(3.0f);
  nan.v[3].y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(error_of(nan).find("vertex 3"), std::string::npos) << error_of(nan);

  PolyMesh range = cube(3.0f);
  range.idx[5] = 42;
  EXPECT_NE(error_of(range).find("42"), std::string::npos) << error_of(range);
  range.idx[5] = -1;
  EXPECT_NE(error_of(range).find("-1"), std::string::npos) << error_of(range);

  EXPECT_NE(error_of(PolyMesh{}).find("empty"), std::string::npos) << error_of(PolyMesh{});
  PolyMesh no_faces = cube(3.0f);
  no_faces.idx.clear();
  no_faces.sizes.clear();
  EXPECT_NE(error_of(no_faces).find("empty"), std::string::npos);

  PolyMesh two_gon = cube(3.0f);
  two_gon.face({0, 1});
  EXPECT_NE(error_of(two_gon).find("at least 3"), std::string::npos) << error_of(two_gon);

  PolyMesh sizes = cube(3.0f);
  sizes.sizes.back() = 5;
  EXPECT_NE(error_of(sizes).find("add up"), std::string::npos) << error_of(sizes);

  PolyMesh flat; // all corners at one point
  for (int i = 0; i < 3; ++i)
    flat.vertex({1, 1, 1});
  flat.face({0, 1, 2});
  EXPECT_FALSE(error_of(flat).empty());

  Params bad;
  bad.r_max = -1.0f;
  EXPECT_THROW((void)cube(3.0f).build(bad), InvalidInput);
}

TEST(FromMesh, NonManifoldInputThrows) {
  // Three triangles on one edge.
  PolyMesh fin;
  for (glm::vec3 p : {glm::vec3(0, 0, 0), glm::vec3(3, 0, 0), glm::vec3(1.5f, 3, 0),
                      glm::vec3(1.5f, -3, 0), glm::vec3(1.5f, 0, 3)})
    fin.vertex(p);
  fin.face({0, 1, 2});
  fin.face({1, 0, 3});
  fin.face({0, 1, 4});
  std::string msg = error_of(fin);
  EXPECT_NE(msg.find("manifold"), std::string::npos) << msg;
  EXPECT_NE(msg.find("more than two"), std::string::npos) << msg;

  // Two cubes sharing one corner point (a non-manifold vertex) are not an
  // error: the vertex is split, one per fan, and each cube is its own part.
  PolyMesh bow = cube(3.0f, {0, 0, 0});
  bow.append(cube(3.0f, {3, 3, 3}));
  const Surface s = bow.build();
  EXPECT_NO_THROW(check(s));
  int at_corner = 0;
  for (int32_t i = 0; i < s.num_points(); ++i)
    at_corner += glm::length(s.positions()[i] - glm::vec3(1.5f, 1.5f, 1.5f)) < 1e-4f;
  EXPECT_EQ(at_corner, 2);

  // A Moebius strip is not orientable.
  PolyMesh mob;
  const int n = 16;
  for (int i = 0; i < n; ++i) {
    const float a = 2.0f * kPi * static_cast<float>(i) / n;
    for (float w : {-1.0f, 1.0f}) {
      const float s = w * std::cos(0.5f * a), h = w * std::sin(0.5f * a);
      mob.vertex({(5.0f + s) * std::cos(a), (5.0f + s) * std::sin(a), h});
    }
  }
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    if (j == 0)
      mob.face({2 * i, 2 * i + 1, 0, 1}); // the half twist joins the strip crosswise
    else
      mob.face({2 * i, 2 * i + 1, 2 * j + 1, 2 * j});
  }
  msg = error_of(mob);
  EXPECT_NE(msg.find("orientable"), std::string::npos) << msg;
}

TEST(FromMesh, CheckWithCrossingsFindsTwoPartsThroughEachOther) {
  // from_mesh keeps loose parts, even when they pass through each other:
  // the ordinary check cannot tell, check(s, true) can.
  for (const float offset : {2.0f, 7.0f}) {
    const float r = 3.0f;
    std::vector<glm::vec3> v = {{r, 0, 0},  {-r, 0, 0}, {0, r, 0},
                                {0, -r, 0}, {0, 0, r},  {0, 0, -r}};
    std::vector<std::array<int32_t, 3>> f = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                             {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    for (int k = 0; k < 6; ++k)
      v.push_back(v[static_cast<std::size_t>(k)] + glm::vec3(offset, 0.0f, 0.0f));
    for (int k = 0; k < 8; ++k) {
      const auto &t = f[static_cast<std::size_t>(k)];
      f.push_back({t[0] + 6, t[1] + 6, t[2] + 6});
    }
    const Surface s = from_mesh(v, f, Params{});
    ASSERT_EQ(s.count_components(), 2);
    EXPECT_TRUE(check(s).ok);
    EXPECT_EQ(measure(s).crossing_pairs, -1);
    const CheckReport m = measure(s, true);
    if (offset < 2.0f * r) {
      EXPECT_FALSE(m.ok);
      EXPECT_GT(m.crossing_pairs, 0);
      EXPECT_NE(m.problem.find("passes through itself"), std::string::npos) << m.problem;
      EXPECT_THROW(check(s, true), InvariantError);
    } else {
      EXPECT_TRUE(m.ok) << m.problem;
      EXPECT_EQ(m.crossing_pairs, 0);
    }
  }
}

} // namespace
} // namespace velogrow
