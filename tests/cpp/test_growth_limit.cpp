#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <array>
#include <functional>
#include <vector>
#include <stdexcept>
#include <string>

#include "fixtures.hpp"
#include "velogrow/io/binary_format.hpp"
#include "velogrow/ops/gravity.hpp"
#include "velogrow/sim/growth_limit.hpp"
#include "velogrow/sim/resample.hpp"
#include "velogrow/surface/check.hpp"

using namespace velogrow;
using velogrow::testing::icosphere;

namespace {

Surface inflating_sphere(float r, float speed, float dt) {
  Surface s = icosphere(r, 3);
  resample_to_density(s);
  Params p = s.params();
  p.dt = dt;
  s.set_params(p);
  for (int32_t i = 0; i < s.num_points(); ++i)
    s.velocities()[i] = s.normals()[i] * speed;
  return s;
}

// A flat patch of equilateral triangles of side 0.98 r_max stretched in its
// plane at rate k: its area grows (1 + k dt)^2 times and its points about
// 1.5 times more, since split edges settle finer than the coarse start.
Surface stretching_patch(float k, float dt) {
  constexpr int n = 20;
  constexpr float h = 0.98f;
  std::vector<glm::vec3> v;
  std::vector<std::array<int32_t, 3>> f;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x)
      v.push_back({(x - n / 2.0f + (y % 2 ? 0.5f : 0.0f)) * h,
                   (y - n / 2.0f) * h * std::sqrt(3.0f) / 2.0f, 0.0f});
  auto id = [](int x, int y) { return static_cast<int32_t>(y * n + x); };
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x)
      if (y % 2 == 0) {
        f.push_back({id(x, y), id(x + 1, y), id(x, y + 1)});
        f.push_back({id(x + 1, y), id(x + 1, y + 1), id(x, y + 1)});
      } else {
        f.push_back({id(x, y), id(x + 1, y + 1), id(x, y + 1)});
        f.push_back({id(x, y), id(x + 1, y), id(x + 1, y + 1)});
      }
  Params p;
  p.dt = dt;
  Surface s = Surface::from_triangles(v, f, p);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 q = s.positions()[i];
    s.velocities()[i] = {k * q.x, k * q.y, 0.0f};
  }
  return s;
}

std::string what_of(const std::function<void()> &f) {
  try {
    f();
  } catch (const PointLimitExceeded &e) {
    return e.what();
  }
  return "";
}

} // namespace

TEST(GrowthLimit, AreaGrowthOfAnInflatingSphere) {
  // Radius 4 moving out by 2: the area grows (6 / 4)^2 = 2.25 times.
  const Surface s = inflating_sphere(4.0f, 1.0f, 2.0f);
  EXPECT_NEAR(area_growth(s, 2.0), 2.25, 0.03);
  EXPECT_NEAR(area_growth(s, 0.0), 1.0, 1e-12);
  // Shrinking by half: a quarter of the area.
  EXPECT_NEAR(area_growth(s, -2.0), 0.25, 0.01);
  // The same total, bit for bit, on two workers (enough points to split).
  const Surface big = inflating_sphere(30.0f, 1.0f, 2.0f);
  ASSERT_GT(big.num_points(), 3 * 4096);
  EXPECT_EQ(area_growth(big, 2.0, 1), area_growth(big, 2.0, Workers{2}));
  EXPECT_NEAR(area_growth(big, 2.0, 1), (32.0 / 30.0) * (32.0 / 30.0), 0.01);
}

TEST(GrowthLimit, TheCheapBoundIsAboveTheGrowthOfOrdinaryAndFastSteps) {
  for (float dt : {0.1f, 1.0f, 4.0f}) {
    Surface s = inflating_sphere(4.0f, 3.0f, dt);
    const double bound = growth_bound(s.num_points(), 3.0 * dt, s.params().r_max);
    s.step();
    EXPECT_GT(bound, 2.0 * s.num_points()) << "dt " << dt;
  }
}

TEST(GrowthLimit, AStepThatWouldPassMaxPointsIsRefusedBeforeItStarts) {
  // From radius 4 out by 1000 in one step: about 60,000 times the area.
  Surface s = inflating_sphere(4.0f, 1.0f, 1000.0f);
  const std::string before = serialize_binary(s);
  StepLimits limits;
  limits.max_points = 1'000'000;
  const std::string msg = what_of([&] { s.step(1, limits); });
  EXPECT_NE(msg.find("would grow the surface from"), std::string::npos) << msg;
  EXPECT_NE(msg.find("more than max_points (1000000)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("lower dt"), std::string::npos) << msg;
  EXPECT_EQ(serialize_binary(s), before);
  // The same with an active operator: its work at the step's start is put
  // back too.
  GravityParams gp;
  gp.strength = 0.1f;
  gravity(s, gp);
  const std::string with_op = serialize_binary(s);
  EXPECT_FALSE(what_of([&] { s.step(1, limits); }).empty());
  EXPECT_EQ(serialize_binary(s), with_op);
}

TEST(GrowthLimit, AnOrdinaryStepUnderTheLimitRuns) {
  Surface s = inflating_sphere(4.0f, 3.0f, 0.1f);
  StepLimits limits;
  limits.max_points = s.num_points() * 2;
  const StepStats st = s.step(5, limits);
  EXPECT_EQ(st.steps, 5);
  EXPECT_LE(s.num_points(), limits.max_points);
  // A limit below the area's growth refuses the step.
  limits.max_points = s.num_points() + 1;
  const int32_t n = s.num_points();
  EXPECT_FALSE(what_of([&] { s.step(1, limits); }).empty());
  EXPECT_EQ(s.num_points(), n);
  // A surface already past the limit says so, even at rest.
  for (auto &v : s.velocities())
    v = glm::vec3(0.0f);
  limits.max_points = n - 1;
  const std::string msg = what_of([&] { s.step(1, limits); });
  EXPECT_NE(msg.find("the surface has " + std::to_string(n) + " points, more than max_points"),
            std::string::npos)
      << msg;
}

TEST(GrowthLimit, AStepThatPassesTheLimitAsItRunsIsUndone) {
  // The estimate (area ratio x points) is under the limit, the real growth
  // over it: the step runs on a kept copy and is undone at the substep that
  // passes the limit.
  const float k = 0.5f, dt = 1.0f;
  Surface probe = stretching_patch(k, dt);
  const double estimate = probe.num_points() * area_growth(probe, dt);
  // The most points it has between substeps: its first substep splits
  // nearly every edge, and relaxation and fusing then settle it.
  int32_t peak = 0;
  StepLimits watch;
  watch.stop = [&] {
    peak = std::max(peak, probe.num_points());
    return false;
  };
  probe.step(1, watch);
  peak = std::max(peak, probe.num_points());
  ASSERT_GT(peak, 1.2 * estimate) << "the patch no longer grows past its estimate";

  Surface s = stretching_patch(k, dt);
  const std::string before = serialize_binary(s);
  StepLimits limits;
  limits.max_points = static_cast<int64_t>(0.5 * (estimate + peak));
  const std::string msg = what_of([&] { s.step(1, limits); });
  EXPECT_NE(msg.find("and was undone"), std::string::npos) << msg;
  EXPECT_EQ(serialize_binary(s), before);
  // With room for it, the same step gives the same surface as the probe.
  limits.max_points = peak;
  s.step(1, limits);
  EXPECT_EQ(serialize_binary(s), serialize_binary(probe));
}

TEST(GrowthLimit, StopUndoesALongStepAndEndsTheCall) {
  Surface s = inflating_sphere(4.0f, 1.0f, 6.0f); // 20 substeps
  GravityParams gp;
  gp.strength = 0.1f;
  gravity(s, gp);
  const std::string before = serialize_binary(s);
  int polls = 0;
  StepLimits limits;
  limits.stop = [&] { return ++polls == 5; }; // once before, then per substep
  const StepStats st = s.step(3, limits);
  EXPECT_EQ(st.steps, 0);
  EXPECT_EQ(polls, 5);
  EXPECT_EQ(serialize_binary(s), before);
  // A throwing stop: undone the same way, and the exception passes on.
  polls = 0;
  limits.stop = [&] {
    if (++polls == 3)
      throw std::runtime_error("stop failed");
    return false;
  };
  EXPECT_THROW(s.step(1, limits), std::runtime_error);
  EXPECT_EQ(serialize_binary(s), before);
  // A stop that never fires changes nothing about the step.
  Surface a = s, b = s;
  limits.stop = [] { return false; };
  a.step(2, limits);
  b.step(2);
  EXPECT_EQ(serialize_binary(a), serialize_binary(b));
}

TEST(GrowthLimit, AShortStepIsFinishedNotUndone) {
  // Under kStoppableSubsteps substeps no copy is kept: a stop request is
  // seen before the next step.
  Surface s = inflating_sphere(4.0f, 3.0f, 0.1f);
  int polls = 0;
  StepLimits limits;
  limits.stop = [&] { return ++polls == 2; };
  const StepStats st = s.step(5, limits);
  EXPECT_EQ(st.steps, 1);
  EXPECT_EQ(s.steps_done(), 1);
}

TEST(GrowthLimit, MaxPointsMustBeInRange) {
  Surface s = inflating_sphere(4.0f, 1.0f, 0.1f);
  for (int64_t bad : {int64_t{0}, int64_t{-5}, kMaxPoints + 1}) {
    StepLimits limits;
    limits.max_points = bad;
    EXPECT_THROW(s.step(1, limits), InvalidInput) << bad;
  }
  EXPECT_EQ(s.steps_done(), 0);
}
