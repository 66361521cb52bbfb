#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/crater.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

namespace {
// Points higher than every neighbour and than `floor`.
int local_maxima(const Surface &s, float floor) {
  int n = 0;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const float z = s.positions()[i].z;
    if (z <= floor)
      continue;
    bool top = true;
    for (int32_t j : s.ring(i))
      top &= s.positions()[j].z < z;
    n += top;
  }
  return n;
}
} // namespace

TEST(OpsCrater, DepressionRingedByAboutPeaksMaxima) {
  Surface s = make_plane(22.0f, 22.0f, Params{});
  CraterParams cp;
  cp.radius = 6.0f;
  cp.peaks = 6;
  cp.peak_radius = 1.5f;
  cp.seed = 4;
  const CraterResult r = crater(s, glm::vec3(0.0f), cp);
  ASSERT_EQ(r.peak_centres.size(), 6u);
  s.step(10); // 1 s
  EXPECT_NO_THROW(check(s));
  float centre_z = 1e9f;
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (glm::length(glm::vec2(s.positions()[i])) < 1.0f)
      centre_z = std::min(centre_z, s.positions()[i].z);
  EXPECT_LT(centre_z, -0.8f); // depth 1 for 1 s
  const int maxima = local_maxima(s, 0.5f);
  EXPECT_GE(maxima, 3); // overlapping peaks merge
  EXPECT_LE(maxima, 6);
  for (const glm::vec3 &pc : r.peak_centres) {
    const float d = glm::length(glm::vec2(pc));
    EXPECT_GE(d, 6.0f * 0.7f - 1e-4f);
    EXPECT_LE(d, 6.0f * 1.3f + 1e-4f);
  }
}

TEST(OpsCrater, PeaksAreSteeperOnTheInnerSide) {
  Surface s = make_plane(22.0f, 22.0f, Params{});
  CraterParams cp;
  cp.radius = 5.0f;
  cp.radius_variation = 0.0f;
  cp.peaks = 1;
  cp.peak_radius = 2.0f;
  cp.peak_asymmetry = 2.0f;
  cp.depth = 0.0f;
  const CraterResult r = crater(s, glm::vec3(0.0f), cp);
  const float dc = glm::length(glm::vec2(r.peak_centres[0]));
  // Velocity-weighted mean distance from the crater centre lies outside the
  // peak's centre: the outer slope is wider.
  double num = 0.0, den = 0.0;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const float v = s.velocities()[i].z;
    if (v > 0.0f) {
      num += v * glm::length(glm::vec2(s.positions()[i]));
      den += v;
    }
  }
  EXPECT_GT(num / den, dc + 0.2);
}

TEST(OpsCrater, SameSeedSameCraterAndBadParameters) {
  Surface a = make_plane(16.0f, 16.0f, Params{}), b = make_plane(16.0f, 16.0f, Params{});
  crater(a, int32_t{0}, {});
  crater(b, int32_t{0}, {});
  for (int32_t i = 0; i < a.num_points(); ++i)
    ASSERT_EQ(a.velocities()[i], b.velocities()[i]);
  CraterParams bad;
  bad.radius = -1.0f;
  EXPECT_THROW(crater(a, int32_t{0}, bad), InvalidInput);
  bad = {};
  bad.radius_variation = 120.0f;
  EXPECT_THROW(crater(a, int32_t{0}, bad), InvalidInput);
  bad = {};
  bad.peak_radius = NAN;
  EXPECT_THROW(crater(a, int32_t{0}, bad), InvalidInput);
}
