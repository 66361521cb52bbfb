#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include <glm/geometric.hpp>

#include "fixtures.hpp"
#include "velogrow/core/errors.hpp"
#include "velogrow/sim/resample.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;
using velogrow::testing::grid_patch;
using velogrow::testing::icosphere;

namespace {

Surface seed_sphere(float r, const Params &p = {}) {
  Surface s = icosphere(r, 3, p);
  resample_to_density(s);
  return s;
}

void inflate(Surface &s, float speed) {
  for (int32_t i = 0; i < s.num_points(); ++i)
    s.velocities()[i] = s.normals()[i] * speed;
}

double min_distance_between(const Surface &s, const std::vector<uint8_t> &side) {
  double best = 1e30;
  const auto &P = s.positions();
  for (int32_t i = 0; i < s.num_points(); ++i)
    for (int32_t j = 0; j < s.num_points(); ++j)
      if (side[i] == 0 && side[j] == 1)
        best = std::min<double>(best, glm::length(P[i] - P[j]));
  return best;
}

} // namespace

TEST(Step, IntegratesVelocityTimesDt) {
  Params p;
  p.relax = 0.0f;
  Surface s = grid_patch(4, 4, 0.7f, 0.0f, false, p);
  for (int32_t i = 0; i < s.num_points(); ++i)
    s.velocities()[i] = {0.0f, 0.0f, 2.0f};
  s.step(3);
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_NEAR(s.positions()[i].z, 0.6f, 1e-5f);
  EXPECT_NEAR(s.time(), 0.3, 1e-6);
}

TEST(Step, LargeVelocityUsesSubstepsWithoutTearing) {
  Surface s = seed_sphere(4.0f);
  inflate(s, 40.0f); // 4 units per step, 13x r_min
  const auto st = s.step(3);
  EXPECT_GT(st.substeps, 3 * 10);
  const auto rep = check(s);
  EXPECT_EQ(rep.components, 1);
  // A pure inflation keeps the sphere round: radius 4 + 3 * 4 = 16.
  double rmin = 1e9, rmax = 0;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const double r = glm::length(s.positions()[i]);
    rmin = std::min(rmin, r);
    rmax = std::max(rmax, r);
  }
  EXPECT_GT(rmin, 14.0);
  EXPECT_LT(rmax, 17.0);
}

TEST(Step, RejectsNonFiniteVelocity) {
  Surface s = seed_sphere(3.0f);
  const auto before = s.positions()[0];
  s.velocities()[5] = {NAN, 0.0f, 0.0f};
  EXPECT_THROW(s.step(), InvalidInput);
  EXPECT_EQ(s.positions()[0], before);
  EXPECT_THROW(s.step(-1), InvalidInput);
}

TEST(Step, DeterministicAcrossRunsAndThreadCounts) {
  Params one;
  one.threads = 1;
  Params two;
  two.threads = 2;
  Surface a = seed_sphere(5.0f, one), b = seed_sphere(5.0f, two);
  for (Surface *s : {&a, &b})
    for (int k = 0; k < 40; ++k) {
      for (int32_t i = 0; i < s->num_points(); ++i)
        s->velocities()[i] = s->normals()[i] * (1.0f + 0.5f * std::sin(3.0f * s->positions()[i].x));
      s->step();
    }
  ASSERT_EQ(a.num_points(), b.num_points());
  ASSERT_EQ(a.num_edges(), b.num_edges());
  for (int32_t i = 0; i < a.num_points(); ++i) {
    ASSERT_EQ(a.positions()[i], b.positions()[i]) << i;
    ASSERT_EQ(a.normals()[i], b.normals()[i]) << i;
    ASSERT_TRUE(std::equal(a.ring(i).begin(), a.ring(i).end(), b.ring(i).begin()));
  }
}

TEST(Step, TwoApproachingSheetsStopApartNeverLinked) {
  // Thesis figure 4.12: two parallel sheets driven toward each other.
  Params p;
  Surface s = velogrow::testing::facing_sheets(2.0f, p);
  ASSERT_EQ(s.initial_components(), 2);
  for (int step = 0; step < 120; ++step) {
    for (int32_t i = 0; i < s.num_points(); ++i)
      s.velocities()[i] = {0.0f, 0.0f, s.positions()[i].z < 0.0f ? 1.0f : -1.0f};
    s.step();
    ASSERT_NO_THROW(check(s)) << "step " << step;
  }
  std::vector<uint8_t> side(static_cast<std::size_t>(s.num_points()));
  for (int32_t i = 0; i < s.num_points(); ++i)
    side[i] = s.positions()[i].z > 0.0f;
  for (int32_t i = 0; i < s.num_points(); ++i)
    for (int32_t j : s.ring(i))
      ASSERT_EQ(side[i], side[j]) << "sheets linked";
  EXPECT_EQ(s.count_components(), 2);
  const double gap = min_distance_between(s, side);
  EXPECT_GT(gap, 0.35);
  EXPECT_LT(gap, 1.2); // they did come close: held, not frozen far apart
}

TEST(Step, PinchedSphereNeverBlends) {
  // Opposite velocities squash a sphere from both poles.
  Surface s = seed_sphere(5.0f);
  for (int step = 0; step < 80; ++step) {
    for (int32_t i = 0; i < s.num_points(); ++i) {
      const float z = s.positions()[i].z;
      s.velocities()[i] = {0.0f, 0.0f, z > 0.0f ? -1.5f : 1.5f};
    }
    s.step();
    ASSERT_NO_THROW(check(s)) << "step " << step;
  }
  // Top and bottom caps (points above/below the rim band) stay apart.
  const auto &P = s.positions();
  const auto &N = s.normals();
  double gap = 1e30;
  for (int32_t i = 0; i < s.num_points(); ++i)
    for (int32_t j = 0; j < s.num_points(); ++j)
      if (N[i].z > 0.7f && N[j].z < -0.7f)
        gap = std::min<double>(gap, glm::length(P[i] - P[j]));
  EXPECT_GT(gap, 0.35);
  EXPECT_EQ(s.count_components(), 1);
}

TEST(Step, LongInflationPassesCheckEveryStep) {
  Surface s = seed_sphere(6.0f);
  int64_t spawned = 0;
  for (int step = 0; step < 2000; ++step) {
    // A slow inflation (0.005 per step) so 2,000 steps stay small enough
    // for a test: the radius grows from 6 to 16 and the points ~7x.
    inflate(s, 0.05f);
    spawned += s.step().spawned;
    const auto rep = measure(s);
    ASSERT_TRUE(rep.ok) << "step " << step << ": " << rep.problem;
  }
  const auto rep = check(s);
  EXPECT_GT(spawned, 1000);
  EXPECT_LE(rep.max_valence, 16);
  EXPECT_GE(rep.mean_valence, 5.0);
  EXPECT_LE(rep.mean_valence, 7.0);
  EXPECT_EQ(rep.boundary_points, 0);
  EXPECT_GE(rep.min_valence, 3);
}

TEST(Step, RefusesAStepThatWouldGrowWithoutBound) {
  // A point moved far away (as a corrupted file or a bad positions array
  // could do) makes edges of ~1e6 r_max; the step must refuse, not allocate.
  Surface s = seed_sphere(3.0f);
  s.positions()[0] = {6e5f, 0.0f, 0.0f};
  const auto before = s.num_points();
  try {
    s.step();
    FAIL() << "step() accepted an edge of 6e5 x r_max";
  } catch (const InvalidInput &e) {
    EXPECT_NE(std::string(e.what()).find("r_max"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.num_points(), before);
  EXPECT_EQ(s.positions()[0].x, 6e5f);
  // A moderately long edge (a user lowering r_max) is still resampled.
  s.positions()[0] = glm::normalize(s.positions()[1]) * 3.0f;
  Params p = s.params();
  p.r_max = 0.8f;
  p.r_min = 0.4f;
  s.set_params(p);
  EXPECT_NO_THROW(s.step());
}

namespace {
// Edges whose two triangles' normals are more than acos(-0.55) = 123 degrees
// apart: the surface folds back within one edge there.
int creased_edges(const Surface &s) {
  const auto &P = s.positions();
  std::map<std::pair<int32_t, int32_t>, glm::vec3> seen;
  int creased = 0;
  for (const auto &t : s.triangle_list()) {
    const glm::vec3 n = glm::normalize(glm::cross(P[t[1]] - P[t[0]], P[t[2]] - P[t[0]]));
    for (int k = 0; k < 3; ++k) {
      const auto key = std::minmax(t[k], t[(k + 1) % 3]);
      const auto [it, fresh] = seen.emplace(key, n);
      if (!fresh)
        creased += glm::dot(it->second, n) < -0.55f;
    }
  }
  return creased;
}
} // namespace

TEST(Step, CreasedFansAreSmoothedOut) {
  // A plane crumpled at the sampling scale (random heights up to 1.2 r_max)
  // that slides sideways. Tangential relaxation alone kept its creases and
  // made more (45 -> 41 after three steps; each can fold a fan through
  // itself under strain); relaxation along the normal on creased fans takes
  // them out (45 -> 2).
  Surface s = make_plane(14.0f, 14.0f, Params{});
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> height(-1.2f, 1.2f);
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (!s.is_boundary(i))
      s.positions()[i].z = height(rng);
  s.recompute_normals();
  const int before = creased_edges(s);
  ASSERT_GT(before, 30);
  for (int step = 0; step < 3; ++step) {
    for (int32_t i = 0; i < s.num_points(); ++i)
      s.velocities()[i] = {0.3f, 0.0f, 0.0f};
    s.step();
  }
  const int after = creased_edges(s);
  std::printf("[ crease ] %d creased edges -> %d\n", before, after);
  EXPECT_LT(after, before / 4);
  // A thorn's tip stays sharp (OpsThorn's tests): the bound is past the
  // creases around a tip of valence 3.
}
