// Fans folding through themselves (geom/fan.hpp): the cheap graph test and
// the exact test behind the step's fold guard.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "velogrow/geom/fan.hpp"

using namespace velogrow;

namespace {

constexpr float kPi = 3.14159265358979f;

// Ring points at the given angles (degrees) and heights, radius 1 around
// the origin.
std::vector<glm::vec3> ring(std::initializer_list<float> degrees,
                            std::initializer_list<float> heights) {
  std::vector<glm::vec3> r;
  auto h = heights.begin();
  for (float d : degrees) {
    const float a = d * kPi / 180.0f;
    r.push_back({std::cos(a), std::sin(a), *h++});
  }
  return r;
}

const glm::vec3 kO(0.0f), kUp(0.0f, 0.0f, 1.0f);

} // namespace

TEST(Fan, AFlatHexagonIsAGraphAndDoesNotFold) {
  const auto r = ring({0, 60, 120, 180, 240, 300}, {0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(fan_is_graph_over(kO, r.data(), 6, true, kUp));
  EXPECT_FALSE(fan_folds_through_itself(kO, r.data(), 6, true));
  // Seen from below, every triangle faces away.
  EXPECT_FALSE(fan_is_graph_over(kO, r.data(), 6, true, -kUp));
}

TEST(Fan, AFanGoingTwiceAroundIsNoGraphThoughEveryTriangleFacesUp) {
  // Each triangle spans 120 degrees and faces up; the ring goes twice
  // around, and its second lap crosses the first (between 120 and 240
  // degrees the first lap rises from 0 to 0.5 and the second falls).
  const auto r = ring({0, 120, 240, 360, 480, 600}, {0, 0, 0.5f, 0.5f, 0.5f, 0});
  EXPECT_FALSE(fan_is_graph_over(kO, r.data(), 6, true, kUp));
  EXPECT_TRUE(fan_folds_through_itself(kO, r.data(), 6, true));
  // A pair that met before does not count again.
  EXPECT_FALSE(fan_folds_through_itself(kO, r.data(), 6, true, &kO, r.data()));
  const auto flat = ring({0, 60, 120, 180, 240, 300}, {0, 0, 0, 0, 0, 0});
  EXPECT_TRUE(fan_folds_through_itself(kO, r.data(), 6, true, &kO, flat.data()));
}

TEST(Fan, AnOpenFanWhoseLapsPassAboveEachOtherIsNoGraphButDoesNotFold) {
  // An open fan going round one and a third times, rising: the graph test
  // cannot tell, the exact test finds no crossing. (A closed fan going
  // twice around always crosses itself: its laps must meet to close.)
  const auto r = ring({0, 120, 240, 360, 480}, {0, 0.1f, 0.2f, 1.0f, 1.1f});
  EXPECT_FALSE(fan_is_graph_over(kO, r.data(), 5, false, kUp));
  EXPECT_FALSE(fan_folds_through_itself(kO, r.data(), 5, false));
}

TEST(Fan, AnOpenFanIsAGraphUnlessItWrapsAllTheWayAround) {
  const auto half = ring({0, 60, 120, 180}, {0, 0, 0, 0});
  EXPECT_TRUE(fan_is_graph_over(kO, half.data(), 4, false, kUp));
  // 0 to 400 degrees in four steps of 100: it wraps past its start.
  const auto wrap = ring({0, 100, 200, 300, 400}, {0, 0.1f, 0.2f, 0.9f, -0.3f});
  EXPECT_FALSE(fan_is_graph_over(kO, wrap.data(), 5, false, kUp));
  // Its last triangle (300 to 400 degrees, falling from 0.9 to -0.3) is
  // above the first (0 to 100 degrees, 0 to 0.1) at 0 degrees and below it
  // at 40: it cuts through.
  EXPECT_TRUE(fan_folds_through_itself(kO, wrap.data(), 5, false));
}

TEST(Fan, ATriangleTiltedPastUprightFailsTheGraphTest) {
  // One corner pulled back over the centre: triangle (o, r0, r1) faces
  // down while the ring still goes once around.
  auto r = ring({0, 60, 120, 180, 240, 300}, {0, 0, 0, 0, 0, 0});
  r[1] = {-0.2f, 0.05f, 0.8f};
  EXPECT_FALSE(fan_is_graph_over(kO, r.data(), 6, true, kUp));
}
