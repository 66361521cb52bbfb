// The tests' point-triangle distance (point_triangle.hpp): the nearest point in
// each Voronoi region of the triangle, and against a dense sampling of it.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#include "point_triangle.hpp"

using namespace velogrow;
using velogrow::testing::closest_point_on_triangle;
using velogrow::testing::point_triangle_distance2;

namespace {

// The smallest distance from p to points of the triangle on a barycentric
// grid of `steps` divisions (an upper bound on the true distance, above it
// by at most the grid's spacing).
double sampled_distance(const glm::dvec3 &p, const glm::dvec3 &a, const glm::dvec3 &b,
                        const glm::dvec3 &c, int steps) {
  double best = INFINITY;
  for (int u = 0; u <= steps; ++u)
    for (int v = 0; u + v <= steps; ++v) {
      const double s = static_cast<double>(u) / steps, t = static_cast<double>(v) / steps;
      best = std::min(best, glm::length(p - (a + s * (b - a) + t * (c - a))));
    }
  return best;
}

void expect_near(const glm::dvec3 &got, const glm::dvec3 &want) {
  EXPECT_NEAR(got.x, want.x, 1e-12);
  EXPECT_NEAR(got.y, want.y, 1e-12);
  EXPECT_NEAR(got.z, want.z, 1e-12);
}

} // namespace

TEST(PointTriangle, EachRegionHasItsNearestPoint) {
  const glm::dvec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  expect_near(closest_point_on_triangle({0.5, 0.5, 3}, a, b, c), {0.5, 0.5, 0}); // inside
  expect_near(closest_point_on_triangle({-1, -1, 1}, a, b, c), a);               // corners
  expect_near(closest_point_on_triangle({3, -1, 0}, a, b, c), b);
  expect_near(closest_point_on_triangle({-0.5, 4, 0}, a, b, c), c);
  expect_near(closest_point_on_triangle({1, -2, 1}, a, b, c), {1, 0, 0}); // edges
  expect_near(closest_point_on_triangle({-3, 1, -1}, a, b, c), {0, 1, 0});
  expect_near(closest_point_on_triangle({2, 2, 0}, a, b, c), {1, 1, 0});
  EXPECT_NEAR(point_triangle_distance2({0.5, 0.5, 3}, a, b, c), 9.0, 1e-12);
}

TEST(PointTriangle, AFlatTriangleIsItsEdges) {
  const glm::dvec3 a(0, 0, 0), b(1, 0, 0), c(3, 0, 0); // on a line
  expect_near(closest_point_on_triangle({2, 1, 0}, a, b, c), {2, 0, 0});
  expect_near(closest_point_on_triangle({5, 0, 1}, a, b, c), c);
  const glm::dvec3 o(1, 1, 1); // one point
  EXPECT_NEAR(point_triangle_distance2({1, 1, 3}, o, o, o), 4.0, 1e-12);
}

TEST(PointTriangle, MatchesADenseSampling) {
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto point = [&] { return glm::dvec3(u(rng), u(rng), u(rng)); };
  const int steps = 200;
  for (int trial = 0; trial < 300; ++trial) {
    glm::dvec3 a = point(), b = point(), c = point();
    if (trial % 10 == 0)
      c = a + 0.999 * (b - a) + 1e-4 * point(); // a sliver
    const glm::dvec3 p = 2.0 * point();
    const double d = std::sqrt(point_triangle_distance2(p, a, b, c));
    const double spacing = std::max({glm::length(b - a), glm::length(c - a)}) / steps;
    const double sampled = sampled_distance(p, a, b, c, steps);
    EXPECT_LE(d, sampled + 1e-12) << "trial " << trial;         // nothing nearer than the exact one
    EXPECT_GE(d, sampled - 2.0 * spacing) << "trial " << trial; // and it lies on the triangle
  }
}
