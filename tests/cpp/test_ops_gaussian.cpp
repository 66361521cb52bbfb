#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/gaussian.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

TEST(OpsGaussian, BumpHeightFollowsTheGaussianAfterSteps) {
  Surface s = make_plane(24.0f, 24.0f, Params{});
  const GaussianParams gp; // sigma 2.25, d 8, thesis figure 5.6
  const auto pts = scaled_unitary_gaussian(s, glm::vec3(0.0f), gp);
  EXPECT_GT(pts.size(), 100u);
  const int32_t c = pts[0];
  const glm::vec3 o = s.positions()[c];
  const int steps = 20; // 2 s
  s.step(steps);
  const float t = steps * s.params().dt;
  double worst = 0.0;
  int inside = 0;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 p = s.positions()[i];
    const float r = glm::length(glm::vec2(p.x - o.x, p.y - o.y));
    if (r > 7.0f)
      continue; // the reach boundary at d = 8 is a small step
    ++inside;
    const double expect = t * std::exp(-r * r / (2.0 * 2.25 * 2.25));
    worst = std::max(worst, std::abs(p.z - expect));
  }
  EXPECT_GT(inside, 200);
  EXPECT_LT(worst, 0.08 * t); // within 8% of the peak height everywhere
  EXPECT_NO_THROW(check(s));
}

TEST(OpsGaussian, RadiallySymmetricAndSignedAndSubtractFromUnit) {
  Surface s = make_plane(24.0f, 24.0f, Params{});
  GaussianParams gp;
  gp.scale = -0.5f;
  const auto pts = scaled_unitary_gaussian(s, int32_t{0}, gp);
  for (int32_t i : pts)
    EXPECT_LE(s.velocities()[i].z, 0.0f);
  Surface u = make_plane(24.0f, 24.0f, Params{});
  gp.scale = 1.0f;
  gp.blend = Blend::subtract_from_unit;
  const auto q = scaled_unitary_gaussian(u, glm::vec3(0.0f), gp);
  EXPECT_NEAR(u.velocities()[q[0]].z, 0.0f, 1e-6f); // 1 - 1 at the centre
  const glm::vec3 o = u.positions()[q[0]];
  for (int32_t i : q) {
    const float r = glm::length(u.positions()[i] - o);
    EXPECT_NEAR(u.velocities()[i].z, 1.0f - std::exp(-r * r / (2.0f * 2.25f * 2.25f)), 1e-5f);
    EXPECT_LT(r, 8.0f);
  }
  EXPECT_THROW(scaled_unitary_gaussian(u, int32_t{0}, {0.0f}), InvalidInput);
  EXPECT_THROW(scaled_unitary_gaussian(u, int32_t{0}, {1.0f, -1.0f}), InvalidInput);
  EXPECT_THROW(scaled_unitary_gaussian(u, u.num_points(), {}), InvalidInput);
}
