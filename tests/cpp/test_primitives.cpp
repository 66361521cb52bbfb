// Invariants of the primitive constructors (sphere, disc, plane).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "topology.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

namespace velogrow {
namespace {

using velogrow::testing::Topology;
using velogrow::testing::topology;

/// The invariants every primitive must satisfy as returned.
void expect_invariants(const Surface &s) {
  const Params &p = s.params();
  const CheckReport r = measure(s);
  EXPECT_TRUE(r.ok) << r.problem;
  EXPECT_EQ(r.long_edges, 0);
  EXPECT_LE(r.max_edge, p.r_max * (1.0 + 1e-4));
  EXPECT_GE(r.min_edge, p.r_min * 0.75);
  EXPECT_LE(static_cast<double>(r.short_edges), 0.01 * static_cast<double>(r.num_edges));
  EXPECT_LE(r.max_valence, kMaxValence);
  EXPECT_EQ(s.count_components(), 1);
  EXPECT_EQ(s.initial_components(), 1);
  int interior_low = 0, interior = 0;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    if (s.is_boundary(i)) {
      EXPECT_GE(s.valence(i), 2) << "boundary point " << i;
      continue;
    }
    ++interior;
    EXPECT_GE(s.valence(i), 3) << "point " << i;
    interior_low += s.valence(i) < 4;
  }
  EXPECT_LE(interior_low, std::max(1, interior / 100)) << "interior points with valence 3";
  for (int32_t i = 0; i < s.num_points(); ++i) {
    EXPECT_NEAR(glm::length(s.normals()[i]), 1.0f, 1e-4f);
    EXPECT_GE(s.uvs()[i].x, 0.0f);
    EXPECT_LE(s.uvs()[i].x, 1.0f);
    EXPECT_GE(s.uvs()[i].y, 0.0f);
    EXPECT_LE(s.uvs()[i].y, 1.0f);
    EXPECT_EQ(s.colors()[i], glm::vec3(1.0f));
  }
}

class PrimitiveSphere : public ::testing::TestWithParam<float> {};

TEST_P(PrimitiveSphere, Invariants) {
  const float radius = GetParam();
  const Surface s = make_sphere(radius, Params{});
  expect_invariants(s);
  const Topology t = topology(s);
  EXPECT_EQ(t.boundary_loops, 0);
  EXPECT_EQ(t.euler(), 2);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    EXPECT_FALSE(s.is_boundary(i));
    EXPECT_GE(s.valence(i), 3);
    const glm::vec3 p = s.positions()[i];
    EXPECT_NEAR(glm::length(p), radius, 1e-4f * radius);
    EXPECT_GT(glm::dot(s.normals()[i], glm::normalize(p)), 0.999f) << "normal of point " << i;
  }
  // Every triangle faces outward.
  for (const auto &f : s.triangle_list()) {
    const auto &P = s.positions();
    const glm::vec3 n = glm::cross(P[f[1]] - P[f[0]], P[f[2]] - P[f[0]]);
    EXPECT_GT(glm::dot(n, P[f[0]] + P[f[1]] + P[f[2]]), 0.0f);
  }
}

INSTANTIATE_TEST_SUITE_P(PrimitiveSphereRadii, PrimitiveSphere,
                         ::testing::Values(0.75f, 1.0f, 1.6f, 3.0f, 12.0f));

TEST(PrimitiveSphereSpacing, OtherSpacingAndRatio) {
  Params p;
  p.r_min = 0.02f;
  p.r_max = 0.04f;
  expect_invariants(make_sphere(0.5f, p));
  p.r_min = 0.3f;
  p.r_max = 0.6f; // the tightest allowed ratio, 2
  const Surface s = make_sphere(2.0f, p);
  expect_invariants(s);
  EXPECT_EQ(topology(s).euler(), 2);
}

TEST(PrimitiveSphereSpacing, Deterministic) {
  const Surface a = make_sphere(2.5f, Params{});
  const Surface b = make_sphere(2.5f, Params{});
  ASSERT_EQ(a.num_points(), b.num_points());
  for (int32_t i = 0; i < a.num_points(); ++i)
    EXPECT_EQ(a.positions()[i], b.positions()[i]);
}

TEST(PrimitiveSphereSpacing, TooSmallSaysWhichSpacingFits) {
  try {
    (void)make_sphere(0.2f, Params{});
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput &e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("r_max <="), std::string::npos) << msg;
  }
}

/// The number after "r_max <= " in an error message.
float suggested_r_max(const std::string &msg) {
  const auto at = msg.find("r_max <= ");
  EXPECT_NE(at, std::string::npos) << msg;
  return at == std::string::npos ? 0.0f : std::stof(msg.substr(at + 9));
}

TEST(PrimitiveSphereSpacing, SuggestedSpacingFits) {
  for (float radius : {0.05f, 0.2f, 0.3f}) {
    std::string msg;
    try {
      (void)make_sphere(radius, Params{});
    } catch (const InvalidInput &e) {
      msg = e.what();
    }
    ASSERT_FALSE(msg.empty()) << "radius " << radius << " did not throw";
    Params p;
    p.r_max = suggested_r_max(msg);
    p.r_min = p.r_max / 2.0f;
    const Surface s = make_sphere(radius, p);
    expect_invariants(s);
    EXPECT_EQ(topology(s).euler(), 2);
  }
}

TEST(PrimitiveSphereSpacing, BadRadiusThrows) {
  for (float r : {0.0f, -1.0f, std::numeric_limits<float>::quiet_NaN(),
                  std::numeric_limits<float>::infinity()})
    EXPECT_THROW((void)make_sphere(r, Params{}), InvalidInput) << r;
  Params bad;
  bad.r_min = -1.0f;
  EXPECT_THROW((void)make_sphere(3.0f, bad), InvalidInput);
  EXPECT_THROW((void)make_sphere(1e6f, Params{}), InvalidInput); // far too many points
}

class PrimitiveDisc : public ::testing::TestWithParam<float> {};

TEST_P(PrimitiveDisc, Invariants) {
  const float radius = GetParam();
  const Surface s = make_disc(radius, Params{});
  expect_invariants(s);
  const Topology t = topology(s);
  EXPECT_EQ(t.boundary_loops, 1);
  EXPECT_EQ(t.euler(), 1);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 p = s.positions()[i];
    EXPECT_EQ(p.z, 0.0f);
    const float r = std::sqrt(p.x * p.x + p.y * p.y);
    EXPECT_LE(r, radius * (1.0f + 1e-5f));
    if (s.is_boundary(i)) {
      EXPECT_NEAR(r, radius, 1e-4f * radius);
    }
    EXPECT_GT(s.normals()[i].z, 0.9999f);
  }
  for (const auto &f : s.triangle_list()) {
    const auto &P = s.positions();
    EXPECT_GT(glm::cross(P[f[1]] - P[f[0]], P[f[2]] - P[f[0]]).z, 0.0f);
  }
}

INSTANTIATE_TEST_SUITE_P(PrimitiveDiscRadii, PrimitiveDisc,
                         ::testing::Values(0.5f, 0.8f, 1.3f, 2.0f, 7.5f, 25.0f));

TEST(PrimitiveDiscSpacing, TooSmallAndBadRadius) {
  try {
    (void)make_disc(0.3f, Params{});
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput &e) {
    EXPECT_NE(std::string(e.what()).find("r_max <="), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)make_disc(-2.0f, Params{}), InvalidInput);
  EXPECT_THROW((void)make_disc(std::numeric_limits<float>::quiet_NaN(), Params{}), InvalidInput);
}

class PrimitivePlane : public ::testing::TestWithParam<std::pair<float, float>> {};

TEST_P(PrimitivePlane, Invariants) {
  const auto [sx, sy] = GetParam();
  const Surface s = make_plane(sx, sy, Params{});
  expect_invariants(s);
  const Topology t = topology(s);
  EXPECT_EQ(t.boundary_loops, 1);
  EXPECT_EQ(t.euler(), 1);
  glm::vec3 lo(1e30f), hi(-1e30f);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 p = s.positions()[i];
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
    EXPECT_EQ(p.z, 0.0f);
    EXPECT_GT(s.normals()[i].z, 0.9999f);
  }
  EXPECT_NEAR(lo.x, -0.5f * sx, 1e-4f * sx);
  EXPECT_NEAR(hi.x, 0.5f * sx, 1e-4f * sx);
  EXPECT_NEAR(lo.y, -0.5f * sy, 1e-4f * sy);
  EXPECT_NEAR(hi.y, 0.5f * sy, 1e-4f * sy);
  for (const auto &f : s.triangle_list()) {
    const auto &P = s.positions();
    EXPECT_GT(glm::cross(P[f[1]] - P[f[0]], P[f[2]] - P[f[0]]).z, 0.0f);
  }
}

INSTANTIATE_TEST_SUITE_P(PrimitivePlaneSizes, PrimitivePlane,
                         ::testing::Values(std::make_pair(4.0f, 3.0f), std::make_pair(10.0f, 2.0f),
                                           std::make_pair(0.7f, 0.7f), std::make_pair(1.0f, 20.0f),
                                           std::make_pair(0.5f, 3.3f),
                                           std::make_pair(31.0f, 17.0f)));

TEST(PrimitivePlaneSpacing, TooSmallAndBadSize) {
  try {
    (void)make_plane(5.0f, 0.2f, Params{});
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput &e) {
    EXPECT_NE(std::string(e.what()).find("r_max <="), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)make_plane(0.0f, 3.0f, Params{}), InvalidInput);
  EXPECT_THROW((void)make_plane(3.0f, std::numeric_limits<float>::infinity(), Params{}),
               InvalidInput);
}

} // namespace
} // namespace velogrow
