// Necks and waists (surface/neck.hpp) and check()'s exemption for waists.
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/geometric.hpp>

#include "velogrow/sim/resample.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/neck.hpp"

#include "fixtures.hpp"

using namespace velogrow;

namespace {

// A closed tube of 3-point rings 0.55 apart (radius 0.4, so every edge lies
// in [r_min, r_max] = [0.5, 1]) with an apex at each end: `below` rings,
// then a pinched ring whose points 0 and 1 are 0.2 apart, then `above`
// rings. The pinched ring is a neck with 3 below + 1 points on one side and
// 3 above + 1 on the other; points 3 below .. 3 below + 2 are its points.
Surface pinched_tube(int below, int above) {
  const float kPi = 3.14159265f;
  const float radius = 0.4f, gap = 0.55f;
  const float half = std::asin(0.1f / radius); // half the angle of a 0.2 chord
  std::vector<velogrow::testing::TubeRing> rings;
  for (int r = 0; r < below + 1 + above; ++r) {
    const float z = gap * static_cast<float>(r);
    if (r == below)
      rings.push_back({z, radius, {0.0f, 2.0f * half, kPi + half}});
    else
      rings.push_back({z, radius, {0.0f, 2.0f * kPi / 3.0f, 4.0f * kPi / 3.0f}});
  }
  return velogrow::testing::ring_tube(rings, -gap, gap * static_cast<float>(rings.size()));
}

} // namespace

TEST(Neck, ShortEdgeOnAWaistIsToleratedAndReported) {
  // 52 points on each side: more than a tip, so no fuse can take the 0.2
  // edge without cutting the tube in two.
  Surface s = pinched_tube(17, 17);
  const int32_t i = 3 * 17, j = i + 1;
  ASSERT_TRUE(s.has_edge(i, j));
  ASSERT_LT(glm::length(s.positions()[i] - s.positions()[j]), 0.5f * s.params().r_min);
  ASSERT_EQ(collapse_edge(s, i, j), CollapseVeto::Link);
  EXPECT_TRUE(on_waist(s, i, j));
  // An edge between two rings has its two opposite points as its only
  // common neighbours: no neck.
  EXPECT_FALSE(on_waist(s, i, i + 3));
  CheckReport rep;
  ASSERT_NO_THROW(rep = check(s));
  EXPECT_EQ(rep.waist_edges, 1);
  EXPECT_NEAR(rep.min_edge, 0.2, 1e-4);
  EXPECT_EQ(rep.short_edges, 1);
}

TEST(Neck, ShortEdgeNextToATipIsNotTolerated) {
  // 16 points beyond the pinched ring: a tip resampling removes, so the
  // short edge is not forced, and check() rejects it.
  Surface s = pinched_tube(17, 5);
  const int32_t i = 3 * 17, j = i + 1;
  EXPECT_FALSE(on_waist(s, i, j));
  std::vector<int32_t> side;
  EXPECT_TRUE(neck_side(s, j, i, i + 2, kMaxNeckTip, side) ||
              neck_side(s, i, j, i + 2, kMaxNeckTip, side));
  const CheckReport rep = measure(s);
  EXPECT_FALSE(rep.ok);
  EXPECT_EQ(rep.waist_edges, 0);
  EXPECT_NE(rep.problem.find("shorter than 0.5 x r_min"), std::string::npos) << rep.problem;
  // Resampling cuts the tip off and fuses the edge.
  StepStats st;
  resample(s, st);
  EXPECT_NO_THROW(check(s));
}

TEST(Neck, NeckSideCollectsTheSmallSideAndStopsAtItsLimit) {
  Surface s = pinched_tube(17, 5);
  const int32_t i = 3 * 17, j = i + 1, x = i + 2;
  std::vector<int32_t> a, b;
  const bool ok_a = neck_side(s, i, j, x, kMaxNeckTip, a);
  const bool ok_b = neck_side(s, i, x, j, kMaxNeckTip, b);
  // One side is the 5 rings and the apex above, the other is too big.
  ASSERT_NE(ok_a, ok_b);
  EXPECT_EQ(static_cast<int>((ok_a ? a : b).size()), 16);
  EXPECT_EQ(static_cast<int>((ok_a ? b : a).size()), kMaxNeckTip);
  for (int32_t p : ok_a ? a : b)
    EXPECT_GT(s.positions()[p].z, s.positions()[i].z);
}

TEST(Neck, WaistKeepsTheSurfaceWholeOverSteps) {
  // Resting, the waist cannot be fused; stepping keeps one closed surface
  // that passes check() while relaxation widens the waist (0.2 to 0.37 in
  // ten steps; above 0.5 r_min from the third).
  Surface s = pinched_tube(17, 17);
  const auto n0 = s.num_points();
  for (int k = 0; k < 10; ++k) {
    s.step();
    const CheckReport rep = check(s);
    EXPECT_EQ(rep.components, 1);
  }
  EXPECT_EQ(s.num_points() - s.num_edges() + static_cast<int64_t>(s.triangle_list().size()), 2);
  EXPECT_GE(s.num_points(), n0 - 2);
}
