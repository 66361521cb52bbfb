#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/active.hpp"
#include "velogrow/ops/thorn.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

namespace {
struct Shape {
  float height = 0.0f;
  glm::vec3 tip{0.0f};
  float width = 0.0f; // height-weighted RMS distance from the axis
};

Shape measure_thorn(const Surface &s) {
  Shape r;
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (s.positions()[i].z > r.height) {
      r.height = s.positions()[i].z;
      r.tip = s.positions()[i];
    }
  double zr2 = 0.0, z = 0.0;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 p = s.positions()[i];
    if (p.z > 0.0f) {
      zr2 += p.z * (p.x * p.x + p.y * p.y);
      z += p.z;
    }
  }
  r.width = static_cast<float>(std::sqrt(zr2 / z));
  return r;
}

Shape grow(float thinness, const glm::vec3 &trend, int steps) {
  Surface s = make_plane(14.0f, 14.0f, Params{});
  ThornParams tp;
  tp.radius = 4.0f;
  tp.thinness = thinness;
  tp.trend = trend;
  thorn(s, glm::vec3(0.0f), tp);
  s.step(steps);
  EXPECT_NO_THROW(check(s));
  return measure_thorn(s);
}
} // namespace

TEST(OpsThorn, BaseFollowsEquation51) {
  Surface s = make_plane(14.0f, 14.0f, Params{});
  ThornParams tp;
  tp.radius = 4.0f;
  tp.thinness = 3.0f;
  tp.scale = 2.0f;
  const ThornResult r = thorn(s, glm::vec3(0.0f), tp);
  const glm::vec3 o = s.positions()[r.base[0]];
  for (int32_t i : r.base) {
    const float rr = glm::length(s.positions()[i] - o) / 4.0f;
    EXPECT_NEAR(s.velocities()[i].z, 2.0f * (1.0f - rr) * std::exp(-3.0f * rr), 1e-5f);
  }
  EXPECT_EQ(r.active, "thorn1");
  EXPECT_EQ(active_names(s), std::vector<std::string>{"thorn1"});
}

TEST(OpsThorn, HeightToBaseRatioGrowsWithThinness) {
  // Thinness 5 and more grow needles the engine cannot yet resample cleanly
  // (check() finds edges under r_min / 2 after ~25 steps).
  const Shape a = grow(0.0f, {0, 0, 0}, 25);
  const Shape b = grow(2.0f, {0, 0, 0}, 25);
  const Shape c = grow(4.0f, {0, 0, 0}, 25);
  const float ra = a.height / a.width, rb = b.height / b.width, rc = c.height / c.width;
  EXPECT_GT(rb, 1.1f * ra);
  EXPECT_GT(rc, 1.2f * rb);
  EXPECT_GT(a.height, 2.4f); // 2.5 s at speed 1 at the centre
}

TEST(OpsThorn, TipMovesTowardTheTrend) {
  // 5 s: a straight thorn of this size grown for 6 s leaves edges the
  // engine's check() rejects (engine limitation, reported).
  const Shape straight = grow(2.0f, {0, 0, 0}, 50);
  const Shape bent = grow(2.0f, {1, 0, 0}, 50);
  EXPECT_LT(glm::length(glm::vec2(straight.tip)), 0.15f * straight.height);
  EXPECT_GT(bent.tip.x, 0.3f * bent.height);
  EXPECT_GT(bent.tip.x, 3.0f * std::abs(straight.tip.x));
}

TEST(OpsThorn, MembershipFollowsSpawnedPointsAndEndStopsTheThorn) {
  Surface s = make_plane(14.0f, 14.0f, Params{});
  ThornParams tp;
  tp.radius = 4.0f;
  tp.trend = {1, 0, 0};
  tp.duration = 3.0f;
  const ThornResult r = thorn(s, glm::vec3(0.0f), tp);
  const int32_t n0 = s.num_points();
  s.step(20);
  EXPECT_GT(s.num_points(), n0);
  // Every point on the thorn, spawned ones included, belongs to it.
  const auto &m = s.int_channel(r.active);
  int raised = 0;
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (s.positions()[i].z > 0.2f) {
      ++raised;
      EXPECT_EQ(m[i], 1) << i;
    }
  EXPECT_GT(raised, 20);
  s.step(15); // past the duration
  EXPECT_TRUE(s.active_operators().empty());
  EXPECT_FALSE(s.int_channels().count(r.active));
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_EQ(s.velocities()[i], glm::vec3(0.0f));
  EXPECT_NO_THROW(check(s));
}

TEST(OpsThorn, BadParametersThrow) {
  Surface s = make_plane(8.0f, 8.0f, Params{});
  ThornParams tp;
  tp.radius = -1.0f;
  EXPECT_THROW(thorn(s, int32_t{0}, tp), InvalidInput);
  tp.radius = 2.0f;
  tp.trend = {NAN, 0, 0};
  EXPECT_THROW(thorn(s, int32_t{0}, tp), InvalidInput);
  tp.trend = {0, 0, 0};
  EXPECT_THROW(thorn(s, s.num_points(), tp), InvalidInput);
  EXPECT_TRUE(s.active_operators().empty());
}
