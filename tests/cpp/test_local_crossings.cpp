#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <vector>

#include <glm/geometric.hpp>
#include <glm/vector_relational.hpp>

#include "fixtures.hpp"
#include "velogrow/geom/triangle_contact.hpp"
#include "velogrow/sim/local_crossings.hpp"

using namespace velogrow;

namespace {

// The points within `rings` edges of c, by breadth-first search.
std::set<int32_t> within(const Surface &s, int32_t c, int rings) {
  std::set<int32_t> seen = {c};
  std::vector<int32_t> level = {c};
  for (int k = 0; k < rings; ++k) {
    std::vector<int32_t> next;
    for (int32_t x : level)
      for (int32_t y : s.ring(x))
        if (seen.insert(y).second)
          next.push_back(y);
    level = next;
  }
  return seen;
}

bool exact_meet(const glm::vec3 a[3], const glm::vec3 b[3]) {
  const glm::dvec3 t[3] = {glm::dvec3(a[0]), glm::dvec3(a[1]), glm::dvec3(a[2])};
  const glm::dvec3 u[3] = {glm::dvec3(b[0]), glm::dvec3(b[1]), glm::dvec3(b[2])};
  return triangles_meet(t, u);
}

} // namespace

TEST(LocalCrossings, TrianglesAroundAreTheTrianglesWithACornerWithinTheRings) {
  auto check = [](const Surface &s) {
    NearbyScratch scratch;
    for (int32_t c : {0, 5, 31, s.num_points() - 1})
      for (int rings : {0, 1, 2, 3}) {
        const std::set<int32_t> near = within(s, c, rings);
        std::set<TriangleIds> expected;
        for (auto t : s.triangle_list()) {
          std::sort(t.begin(), t.end());
          if (near.count(t[0]) || near.count(t[1]) || near.count(t[2]))
            expected.insert(t);
        }
        const int32_t seed[1] = {c};
        triangles_around(s, seed, rings, scratch);
        const std::set<TriangleIds> got(scratch.triangles.begin(), scratch.triangles.end());
        EXPECT_EQ(got.size(), scratch.triangles.size()) << "listed twice, c " << c;
        EXPECT_EQ(got, expected) << "c " << c << " rings " << rings;
        EXPECT_EQ(std::set<int32_t>(scratch.points.begin(), scratch.points.end()), near);
      }
  };
  check(velogrow::testing::grid_patch(9, 7, 0.7f));
  check(velogrow::testing::icosphere(3.0f, 2));
}

TEST(LocalCrossings, TrianglesAroundABoxAreThoseWhoseBoxesMeetIt) {
  // The same triangles as the plain gather, less those whose box misses the
  // given one (touching counts); boxes around a point, an edge and nothing.
  const Surface s = velogrow::testing::icosphere(3.0f, 2);
  const auto &P = s.positions();
  NearbyScratch plain, boxed;
  const int32_t c = 5;
  const int32_t seed[1] = {c};
  const glm::vec3 e = P[s.ring(c)[0]];
  const std::pair<glm::vec3, glm::vec3> boxes[] = {
      {P[c], P[c]}, {glm::min(P[c], e), glm::max(P[c], e)}, {P[c] + 100.0f, P[c] + 101.0f}};
  for (const auto &[lo, hi] : boxes)
    for (int rings : {1, 2, 3}) {
      triangles_around(s, seed, rings, plain);
      triangles_around(s, seed, rings, lo, hi, boxed);
      std::set<TriangleIds> expected;
      for (const TriangleIds &t : plain.triangles) {
        const glm::vec3 tlo = glm::min(glm::min(P[t[0]], P[t[1]]), P[t[2]]);
        const glm::vec3 thi = glm::max(glm::max(P[t[0]], P[t[1]]), P[t[2]]);
        if (glm::all(glm::lessThanEqual(tlo, hi)) && glm::all(glm::lessThanEqual(lo, thi)))
          expected.insert(t);
      }
      const std::set<TriangleIds> got(boxed.triangles.begin(), boxed.triangles.end());
      EXPECT_EQ(got.size(), boxed.triangles.size());
      EXPECT_EQ(got, expected) << "rings " << rings;
      EXPECT_LT(got.size(), plain.triangles.size());
    }
}

TEST(LocalCrossings, TrianglesCrossAgreesWithTheExactTest) {
  // Random pairs, many nearly in one plane or side by side (the float tests
  // must never decide wrongly where the exact one says they meet), at a
  // scale and far from the origin, pairs that only touch and pairs with a
  // corner next to a corner of the other.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int met = 0, apart = 0;
  for (float scale : {0.02f, 1.0f, 50.0f})
    for (float offset : {0.0f, 1000.0f})
      for (int k = 0; k < 3000; ++k) {
        const float flat = k % 3 == 0 ? 1.0f : k % 3 == 1 ? 1e-3f : 0.0f;
        const glm::vec3 o(offset, -offset, 0.5f * offset);
        glm::vec3 a[3], b[3];
        for (int c = 0; c < 3; ++c) {
          a[c] = o + scale * glm::vec3(u(rng), u(rng), flat * u(rng));
          b[c] = o + scale * glm::vec3(u(rng) + 0.8f, u(rng), flat * u(rng));
        }
        if (k % 7 == 0) // b's corner on a's edge: they touch
          b[0] = 0.5f * (a[0] + a[1]);
        if (k % 11 == 0) // b's corner next to one of a's (rounding decides)
          b[0] = a[0] + 1e-6f * scale * glm::vec3(u(rng), u(rng), u(rng));
        const bool exact = exact_meet(a, b);
        EXPECT_EQ(triangles_cross(a, b), exact) << "scale " << scale << " k " << k;
        (exact ? met : apart) += 1;
      }
  // Both answers are well represented.
  EXPECT_GT(met, 3000);
  EXPECT_GT(apart, 3000);
}

TEST(LocalCrossings, PatchCrossingsFindsAMoveThatPushesATriangleThroughAnother) {
  Surface s = velogrow::testing::grid_patch(8, 8, 0.7f);
  const int32_t c = 4 * 9 + 4; // the middle point
  const auto r = s.ring(c);
  const int32_t q = r[0], x = r[1]; // triangle (c, q, x)
  NearbyScratch scratch;
  const int32_t seed[1] = {c};
  triangles_around(s, seed, 2, scratch);
  // A triangle of the patch sharing no point with (c, q, x) or their rings.
  const std::set<int32_t> close = within(s, c, 1);
  TriangleIds target{-1, -1, -1};
  for (const auto &t : scratch.triangles)
    if (!close.count(t[0]) && !close.count(t[1]) && !close.count(t[2]))
      target = t;
  ASSERT_GE(target[0], 0);
  const std::vector<glm::vec3> before(s.positions().begin(), s.positions().end());
  const glm::vec3 mid = (before[target[0]] + before[target[1]] + before[target[2]]) / 3.0f;
  // q goes above the target's middle and x below: edge q-x passes through it.
  std::vector<glm::vec3> after = before;
  after[q] = mid + glm::vec3(0.0f, 0.0f, 0.1f);
  after[x] = mid - glm::vec3(0.0f, 0.0f, 0.1f);
  std::vector<int32_t> out;
  patch_crossings(s, c, before.data(), after.data(), scratch, out);
  const std::set<int32_t> flagged(out.begin(), out.end());
  for (int32_t y : {q, x, target[0], target[1], target[2]})
    EXPECT_TRUE(flagged.count(y)) << y;
  // The same crossing already there is not flagged by a further move.
  std::vector<glm::vec3> later = after;
  later[c] += glm::vec3(0.0f, 0.0f, 0.01f);
  out.clear();
  patch_crossings(s, c, after.data(), later.data(), scratch, out);
  EXPECT_TRUE(std::find(out.begin(), out.end(), target[0]) == out.end());
  // A small lift crosses nothing.
  std::vector<glm::vec3> lifted = before;
  lifted[q].z += 0.1f;
  out.clear();
  patch_crossings(s, c, before.data(), lifted.data(), scratch, out);
  EXPECT_TRUE(out.empty());
}
