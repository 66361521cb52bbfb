#include <gtest/gtest.h>

#include <set>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/voronoi.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

namespace {
// Components of the points holding `label`, over edges between such points.
int region_components(const Surface &s, const std::vector<int32_t> &lab, int32_t label) {
  std::vector<uint8_t> seen(lab.size(), 0);
  int comps = 0;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    if (lab[i] != label || seen[i])
      continue;
    ++comps;
    std::vector<int32_t> st = {i};
    seen[i] = 1;
    while (!st.empty()) {
      const int32_t v = st.back();
      st.pop_back();
      for (int32_t j : s.ring(v))
        if (lab[j] == label && !seen[j]) {
          seen[j] = 1;
          st.push_back(j);
        }
    }
  }
  return comps;
}
} // namespace

TEST(OpsVoronoi, CoversEveryPointWithMConnectedRegions) {
  for (const Surface &s : {make_plane(20.0f, 20.0f, Params{}), make_sphere(5.0f, Params{})}) {
    const VoronoiResult r = voronoi_regions(s, {17, 6, 3});
    std::set<int32_t> used(r.labels.begin(), r.labels.end());
    EXPECT_EQ(used.size(), 17u);
    EXPECT_EQ(*used.begin(), 1);
    EXPECT_EQ(*used.rbegin(), 17);
    for (int32_t j = 1; j <= 17; ++j)
      EXPECT_EQ(region_components(s, r.labels, j), 1) << "region " << j;
    for (int32_t i = 0; i < s.num_points(); ++i) {
      bool other = false;
      for (int32_t k : s.ring(i))
        other |= r.labels[k] != r.labels[i];
      EXPECT_EQ(r.border[i] != 0, other);
    }
  }
}

TEST(OpsVoronoi, LloydPassesReduceCentroidMotion) {
  const Surface s = make_plane(20.0f, 20.0f, Params{});
  const VoronoiResult r = voronoi_regions(s, {7, 10, 1});
  ASSERT_EQ(r.shifts.size(), 10u);
  EXPECT_LT(r.shifts.back(), 0.5 * r.shifts.front());
  EXPECT_LT(r.shifts[9], r.shifts[1]);
}

TEST(OpsVoronoi, SameSeedSameLabelsAndBadParameters) {
  const Surface s = make_plane(10.0f, 10.0f, Params{});
  EXPECT_EQ(voronoi_regions(s, {5, 3, 9}).labels, voronoi_regions(s, {5, 3, 9}).labels);
  EXPECT_NE(voronoi_regions(s, {5, 3, 9}).labels, voronoi_regions(s, {5, 3, 10}).labels);
  EXPECT_THROW(voronoi_regions(s, {s.num_points() + 1, 3, 0}), InvalidInput);
  EXPECT_THROW(voronoi_regions(s, {0, 3, 0}), InvalidInput);
  EXPECT_THROW(voronoi_regions(s, {3, 0, 0}), InvalidInput);
}
