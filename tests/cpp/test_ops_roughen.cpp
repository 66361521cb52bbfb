#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/roughen.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

TEST(OpsRoughen, ThreeOctavesOfBumpsAtDistinctScales) {
  Surface s = make_plane(30.0f, 30.0f, Params{});
  RoughenParams rp;
  rp.regions = 5;
  rp.multiplier = 3;
  rp.seed = 2;
  const RoughenResult r = roughen(s, rp);
  ASSERT_EQ(r.octaves.size(), 3u);
  int regions = 5;
  float h = 1.0f;
  for (std::size_t k = 0; k < 3; ++k) {
    const auto &o = r.octaves[k];
    // One bump per region: its top (the centre point) at full height and
    // zero on the borders.
    std::set<int32_t> labels(r.labels[k].begin(), r.labels[k].end());
    EXPECT_EQ(static_cast<int>(labels.size()), regions);
    int tops = 0;
    float top = 0.0f;
    for (int32_t i = 0; i < s.num_points(); ++i) {
      top = std::max(top, o[i]);
      tops += o[i] > 0.999f * h;
      bool border = false;
      for (int32_t j : s.ring(i))
        border |= r.labels[k][j] != r.labels[k][i];
      if (border) {
        EXPECT_NEAR(o[i], 0.0f, 1e-5f);
      }
    }
    EXPECT_NEAR(top, h, 1e-5f);
    EXPECT_EQ(tops, regions);
    regions *= 3;
    h /= 3.0f;
  }
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_NEAR(s.velocities()[i].z, r.octaves[0][i] + r.octaves[1][i] + r.octaves[2][i], 1e-5f);
  s.step(10);
  EXPECT_NO_THROW(check(s));
}

TEST(OpsRoughen, BadParameters) {
  Surface s = make_plane(8.0f, 8.0f, Params{});
  RoughenParams rp;
  rp.regions = 100; // 400 regions in the third octave
  EXPECT_THROW(roughen(s, rp), InvalidInput);
  rp.regions = 0;
  EXPECT_THROW(roughen(s, rp), InvalidInput);
  rp.regions = 3;
  rp.height = NAN;
  EXPECT_THROW(roughen(s, rp), InvalidInput);
}
