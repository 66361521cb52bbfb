#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/select.hpp"
#include "velogrow/ops/velocity.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

TEST(OpsVelocity, BlendModesCombineAsDocumented) {
  glm::vec3 v(0, 0, 2);
  blend_velocity(v, {1, 0, 0}, 0.5f, 2.0f, Blend::add);
  EXPECT_EQ(v, glm::vec3(1, 0, 2));
  blend_velocity(v, {1, 0, 0}, 0.5f, 2.0f, Blend::max); // slower: kept
  EXPECT_EQ(v, glm::vec3(1, 0, 2));
  blend_velocity(v, {1, 0, 0}, 2.0f, 2.0f, Blend::max);
  EXPECT_EQ(v, glm::vec3(4, 0, 0));
  blend_velocity(v, {0, 1, 0}, 0.25f, 2.0f, Blend::subtract_from_unit);
  EXPECT_EQ(v, glm::vec3(0, 1.5f, 0));
  blend_velocity(v, {0, 0, 1}, 1.0f, 3.0f, Blend::set);
  EXPECT_EQ(v, glm::vec3(0, 0, 3));
  EXPECT_THROW(blend_from_string("mix"), InvalidInput);
}

TEST(OpsVelocity, InflateSphereGrowsRadiusBySpeedTimesTime) {
  Surface s = make_sphere(3.0f, Params{});
  inflate(s, 1.0f);
  s.step(10); // 1 s
  double mean = 0.0;
  for (int32_t i = 0; i < s.num_points(); ++i)
    mean += glm::length(s.positions()[i]);
  mean /= s.num_points();
  EXPECT_NEAR(mean, 4.0, 0.05);
  EXPECT_NO_THROW(check(s));
}

TEST(OpsVelocity, MaskedInflateAndEraseTouchOnlyTheMask) {
  Surface s = make_sphere(3.0f, Params{});
  const Mask top = select_half_space(s, {0, 0, 0}, {0, 0, 1});
  inflate(s, 2.0f, top);
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_NEAR(glm::length(s.velocities()[i]), top[i] ? 2.0f : 0.0f, 1e-5f);
  erase_velocities(s, top);
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_EQ(s.velocities()[i], glm::vec3(0.0f));
}

TEST(OpsVelocity, PullFalloffAndRadialDirections) {
  Surface s = make_plane(10.0f, 10.0f, Params{});
  Falloff f;
  f.shape = Falloff::Shape::linear;
  f.radius = 4.0f;
  pull(s, {0, 0, 2}, 1.0f, f);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const float d = glm::length(s.positions()[i]);
    EXPECT_NEAR(s.velocities()[i].z, std::max(0.0f, 1.0f - d / 4.0f), 1e-5f);
  }
  EXPECT_THROW(pull(s, {0, 0, 0}), InvalidInput);
  EXPECT_THROW(pull(s, {NAN, 0, 0}), InvalidInput);
  radial(s, {0, 0, 0}, {0, 0, 1}, 0.5f);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 p = s.positions()[i];
    if (glm::length(p) < 1e-3f)
      continue;
    EXPECT_NEAR(glm::dot(s.velocities()[i], glm::normalize(glm::vec3(p.x, p.y, 0))), 0.5f, 1e-5f);
  }
}

TEST(OpsVelocity, ColorBySpeedIsProportionalAndPaintWritesChannels) {
  Surface s = make_plane(10.0f, 10.0f, Params{});
  for (int32_t i = 0; i < s.num_points(); ++i)
    s.velocities()[i] = glm::vec3(0, 0, s.positions()[i].x + 5.0f);
  color_by_speed(s);
  float vmax = 0.0f;
  for (int32_t i = 0; i < s.num_points(); ++i)
    vmax = std::max(vmax, s.velocities()[i].z);
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_NEAR(s.colors()[i].x, s.velocities()[i].z / vmax, 1e-5f);
  paint_color(s, {0.2f, 0.4f, 0.6f}, select_half_space(s, {0, 0, 0}, {1, 0, 0}));
  EXPECT_THROW(paint_color(s, {2.0f, 0, 0}), InvalidInput);
  paint_channel(s, "w", 0.25f);
  paint_channel(s, "w", 0.5f, {}, Blend::add);
  EXPECT_FLOAT_EQ(s.float_channel("w")[0], 0.75f);
  EXPECT_NO_THROW(check(s));
}
