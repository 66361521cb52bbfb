#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/active.hpp"
#include "velogrow/ops/gravity.hpp"
#include "velogrow/ops/select.hpp"
#include "velogrow/ops/support.hpp"
#include "velogrow/ops/thorn.hpp"
#include "velogrow/ops/twist.hpp"
#include "velogrow/ops/velocity.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

TEST(OpsActive, GravityPullsInProportionToDistanceFromTheAxis) {
  Surface s = make_plane(12.0f, 12.0f, Params{});
  auto &id = s.float_channel("r0");
  for (int32_t i = 0; i < s.num_points(); ++i)
    id[i] = glm::length(s.positions()[i]);
  GravityParams gp;
  gp.strength = 0.1f;
  const std::string name = gravity(s, gp);
  EXPECT_EQ(name, "gravity1");
  s.step(10); // 1 s
  const auto &r0 = s.float_channel("r0");
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_NEAR(s.positions()[i].z, -0.1f * r0[i], 0.02f + 0.02f * r0[i]);
  detach_active(s, name);
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_NEAR(glm::length(s.velocities()[i]), 0.0f, 1e-5f);
  EXPECT_FALSE(s.int_channels().count(name));
  EXPECT_THROW(detach_active(s, name), InvalidInput);
}

TEST(OpsActive, ContributionsComposeWithOneShotVelocities) {
  Surface s = make_plane(10.0f, 10.0f, Params{});
  inflate(s, 0.5f);
  GravityParams gp;
  gp.strength = 0.05f;
  gp.duration = 0.5f;
  gravity(s, gp);
  s.step(3);
  EXPECT_EQ(s.active_operators().size(), 1u);
  s.step(5);
  EXPECT_TRUE(s.active_operators().empty());
  for (int32_t i = 0; i < s.num_points(); ++i) // the inflation is back, alone
    EXPECT_NEAR(glm::length(s.velocities()[i]), 0.5f, 1e-4f);
}

TEST(OpsActive, TwistRotatesASelectionAroundThePivot) {
  Surface s = make_disc(5.0f, Params{});
  auto &tag = s.int_channel("tag");
  const int32_t probe = resolve_center(s, glm::vec3(3.5f, 0.0f, 0.0f));
  tag[probe] = 1;
  const glm::vec3 p0 = s.positions()[probe];
  double rim0 = 0.0;
  int nrim0 = 0;
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (s.is_boundary(i)) {
      rim0 += glm::length(s.positions()[i]);
      ++nrim0;
    }
  rim0 /= nrim0;
  TwistParams tw;
  tw.angular_speed = 0.5f;
  tw.angle = static_cast<float>(M_PI / 2);
  twist(s, tw);
  s.step(40);
  EXPECT_TRUE(s.active_operators().empty());
  // Points spawned next to the probe share its tag (max rule): average them.
  // Resampling may hand the tag to a neighbour along the radius (max rule):
  // check the angle of every tagged point and the closest radius.
  int found = 0;
  float closest = 1e9f;
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (s.int_channel("tag")[i]) {
      const glm::vec3 p1 = s.positions()[i];
      EXPECT_NEAR(std::atan2(p1.y, p1.x) - std::atan2(p0.y, p0.x), M_PI / 2, 0.12);
      closest = std::min(closest, std::abs(glm::length(p1) - glm::length(p0)));
      ++found;
    }
  ASSERT_GE(found, 1);
  EXPECT_LT(closest, 0.5f);
  // The rim stays on its circle (the operator moves along chords, not
  // tangents, so it does not spiral outwards).
  double rim = 0.0;
  int nrim = 0;
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (s.is_boundary(i)) {
      rim += glm::length(s.positions()[i]);
      ++nrim;
    }
  EXPECT_NEAR(rim / nrim, rim0, 0.05);
  EXPECT_NO_THROW(check(s));
}

TEST(OpsActive, CopiedOperatorsRunIndependently) {
  Surface s = make_plane(12.0f, 12.0f, Params{});
  ThornParams tp;
  tp.radius = 3.0f;
  tp.trend = {1, 0, 0};
  thorn(s, glm::vec3(0.0f), tp);
  s.step(5);
  Surface c(s); // the copy clones the active operators
  ASSERT_EQ(active_names(c), active_names(s));
  ASSERT_NE(c.active_operators()[0].get(), s.active_operators()[0].get());
  s.step(5);
  c.step(5);
  ASSERT_EQ(s.num_points(), c.num_points());
  for (int32_t i = 0; i < s.num_points(); ++i)
    ASSERT_EQ(s.positions()[i], c.positions()[i]);
  detach_active(c);
  EXPECT_TRUE(c.active_operators().empty());
  EXPECT_EQ(s.active_operators().size(), 1u);
}

TEST(OpsActive, BadParametersThrow) {
  Surface s = make_plane(8.0f, 8.0f, Params{});
  GravityParams gp;
  gp.axis = {0, 0, 0};
  EXPECT_THROW(gravity(s, gp), InvalidInput);
  TwistParams tw;
  tw.axis = {0, NAN, 1};
  EXPECT_THROW(twist(s, tw), InvalidInput);
  tw.axis = {0, 0, 1};
  tw.angle = -1.0f;
  EXPECT_THROW(twist(s, tw), InvalidInput);
  EXPECT_TRUE(s.active_operators().empty());
}

TEST(OpsActive, OverlappingThornsDoNotFeedOnEachOther) {
  // Each thorn's pull grows with |base|, and its base held the other's share where they
  // overlapped: two thorns four spacings apart went from 1.1 to 7.3 in 10 s, three clicked
  // on a tomato reached 929 spacings per second. Each adds at most trend_strength * |base|.
  Surface s = make_sphere(6.0f, Params{});
  ThornParams tp; // radius 6, scale 1, trend_strength 1: their bases reach 1
  const glm::vec3 a =
      s.positions()[static_cast<std::size_t>(resolve_center(s, glm::vec3(0.0f, 0.0f, 6.0f)))];
  int32_t b = 0;
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (std::abs(glm::length(s.positions()[i] - a) - 4.0f) <
        std::abs(glm::length(s.positions()[b] - a) - 4.0f))
      b = i;
  thorn(s, a, tp);
  thorn(s, b, tp);
  float fastest = 0.0f;
  for (int k = 0; k < 100; ++k) {
    s.step(1);
    for (const glm::vec3 &v : s.velocities())
      fastest = std::max(fastest, glm::length(v));
  }
  EXPECT_LE(fastest, 3.0f + 1e-4f); // base 1 plus two shares of at most 1
  EXPECT_GT(fastest, 1.2f);         // the pull is there
  EXPECT_NO_THROW(check(s));
}
