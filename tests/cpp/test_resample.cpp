#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <random>
#include <string>

#include <glm/geometric.hpp>

#include "fixtures.hpp"
#include "velogrow/geom/self_intersections.hpp"
#include "velogrow/core/errors.hpp"
#include "velogrow/io/surface_file.hpp"
#include "velogrow/sim/resample.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;
using velogrow::testing::grid_patch;
using velogrow::testing::icosphere;
using velogrow::testing::octahedron;
using velogrow::testing::ring_tube;

TEST(Resample, SplitInterpolatesAttributesAndKeepsTriangulation) {
  Surface s = grid_patch(2, 2, 0.8f);
  s.colors()[4] = {1, 0, 0};
  s.colors()[5] = {0, 0, 1};
  s.velocities()[4] = {2, 0, 0};
  s.velocities()[5] = {0, 4, 0};
  s.uvs()[4] = {0, 0};
  s.uvs()[5] = {1, 1};
  s.float_channel("w")[4] = 1.0f;
  s.int_channel("label")[5] = 7;
  ASSERT_TRUE(s.has_edge(4, 5));
  const auto before = s.triangle_list().size();
  const int32_t m = split_edge(s, 4, 5);
  ASSERT_GE(m, 0);
  EXPECT_FALSE(s.has_edge(4, 5));
  EXPECT_TRUE(s.has_edge(4, m));
  EXPECT_TRUE(s.has_edge(5, m));
  EXPECT_EQ(s.valence(m), 4); // i, j and the two opposite corners
  EXPECT_EQ(s.triangle_list().size(), before + 2);
  const glm::vec3 mid = 0.5f * (s.positions()[4] + s.positions()[5]);
  EXPECT_NEAR(glm::length(s.positions()[m] - mid), 0.0f, 1e-6f);
  EXPECT_NEAR(s.colors()[m].x, 0.5f, 1e-6f);
  EXPECT_NEAR(s.colors()[m].z, 0.5f, 1e-6f);
  EXPECT_NEAR(s.velocities()[m].x, 1.0f, 1e-6f);
  EXPECT_NEAR(s.velocities()[m].y, 2.0f, 1e-6f);
  EXPECT_NEAR(s.uvs()[m].x, 0.5f, 1e-6f);
  EXPECT_NEAR(s.float_channel("w")[m], 0.5f, 1e-6f);
  EXPECT_EQ(s.int_channel("label")[m], 7); // integer channels take the max
  EXPECT_TRUE(measure(s).problem.find("oriented") == std::string::npos);
}

TEST(Resample, SpawnNormalFollowsThesisRule) {
  // Two points whose normals lean along the edge: the averaged normal
  // projected on the plane perpendicular to the edge, normalized (4.1.2).
  Surface s = grid_patch(1, 1, 1.0f);
  const int32_t i = 0, j = 1; // edge along x
  ASSERT_TRUE(s.has_edge(i, j));
  s.normals()[i] = glm::normalize(glm::vec3(0.6f, 0.0f, 0.8f));
  s.normals()[j] = glm::normalize(glm::vec3(0.6f, 0.3f, 0.7f));
  const glm::vec3 e = glm::normalize(s.positions()[j] - s.positions()[i]);
  glm::vec3 n1e = glm::normalize(s.normals()[i] + s.normals()[j]);
  const glm::vec3 expect = glm::normalize(n1e - glm::dot(n1e, e) * e);
  const int32_t m = split_edge(s, i, j);
  ASSERT_GE(m, 0);
  const glm::vec3 got = s.normals()[m];
  EXPECT_NEAR(glm::dot(got, e), 0.0f, 1e-6f);
  EXPECT_NEAR(glm::length(got - expect), 0.0f, 1e-5f);
  // Plain interpolation would have kept the x lean.
  EXPECT_GT(glm::length(n1e - expect), 0.1f);
}

TEST(Resample, ThresholdsSpawnAboveRmaxAndFuseBelowRmin) {
  Params p;
  p.relax = 0.0f;
  // Edge 0.99 stays; stretched to 1.01 it splits.
  {
    Surface s = grid_patch(1, 1, 0.6f, 0.0f, false, p);
    StepStats st;
    resample(s, st);
    EXPECT_EQ(st.spawned, 0);
    EXPECT_EQ(st.fused, 0);
  }
  {
    Surface s = grid_patch(4, 4, 0.72f, 0.0f, false, p); // diagonals 1.018 > r_max
    StepStats st;
    resample(s, st);
    EXPECT_GT(st.spawned, 0);
    const auto rep = measure(s);
    EXPECT_LE(rep.max_edge, p.r_max * (1 + 1e-5));
  }
  {
    // A short edge of 0.3 inside a fine patch is fused.
    Surface s = grid_patch(6, 6, 0.7f, 0.0f, false, p);
    auto &P = s.positions();
    const int32_t a = 24, b = 25; // centre row, x neighbours
    ASSERT_TRUE(s.has_edge(a, b));
    P[b] = P[a] + glm::vec3(0.3f, 0, 0);
    const int before = s.num_points();
    StepStats st;
    resample(s, st);
    EXPECT_GE(st.fused, 1);
    EXPECT_LT(s.num_points(), before + st.spawned);
    EXPECT_GE(measure(s).min_edge, 0.5 * p.r_min);
  }
}

TEST(Resample, CollapseKeepsAClosedSurfaceDownToATetrahedron) {
  // Fusing an octahedron's edges keeps a closed 2-manifold (chi = 2) until
  // a tetrahedron is left, whose collapses the valence guard (>= 3) refuses.
  Surface s = octahedron(0.3f);
  for (auto &p : s.positions())
    p.z *= 2.0f; // poles far, so a fuse never makes an edge shorter than it removes
  EXPECT_EQ(collapse_edge(s, 0, 1), CollapseVeto::NotAnEdge);
  ASSERT_EQ(collapse_edge(s, 0, 2), CollapseVeto::None);
  s.compact();
  ASSERT_EQ(s.num_points(), 5);
  EXPECT_EQ(s.num_points() - s.num_edges() + static_cast<int64_t>(s.triangle_list().size()), 2);
  // Still an oriented 2-manifold: its triangles rebuild a surface.
  const auto tris = s.triangle_list();
  std::vector<glm::vec3> pts(s.positions().begin(), s.positions().end());
  EXPECT_NO_THROW(Surface::from_triangles(pts, tris, Params{}));
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_GE(s.valence(i), 3);
  // A tetrahedron cannot lose a point: every collapse would leave valence 2.
  std::vector<glm::vec3> v = {{0, 0, 0}, {0.7f, 0, 0}, {0, 0.7f, 0}, {0, 0, 0.7f}};
  std::vector<std::array<int32_t, 3>> f = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  Surface t = Surface::from_triangles(v, f, Params{});
  for (const auto &e : t.edge_list())
    EXPECT_EQ(collapse_edge(t, e[0], e[1]), CollapseVeto::Valence);
}

TEST(Resample, FlipMovesEdgeToOppositeVertices) {
  Surface s = grid_patch(2, 2, 0.7f);
  // Centre point 4; edge 4-8 is a diagonal with opposite vertices 5 and 7.
  ASSERT_TRUE(s.has_edge(4, 8));
  const int32_t a = s.left_of(4, 8), b = s.right_of(4, 8);
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  const int va = s.valence(a), vb = s.valence(b);
  // Grid corners are boundary points with valence 2-3, so the flip is
  // refused when it would drop a boundary point below 3.
  const bool flipped = flip_edge(s, 4, 8);
  if (flipped) {
    EXPECT_FALSE(s.has_edge(4, 8));
    EXPECT_TRUE(s.has_edge(a, b));
    EXPECT_EQ(s.valence(a), va + 1);
    EXPECT_EQ(s.valence(b), vb + 1);
  }
  EXPECT_TRUE(measure(s).problem.find("oriented") == std::string::npos);
}

TEST(Resample, ResampleToDensityBringsEdgesIntoRange) {
  Surface s = icosphere(6.0f, 2);
  resample_to_density(s);
  const auto rep = check(s);
  EXPECT_LE(rep.max_edge, 1.0 + 1e-4);
  EXPECT_EQ(rep.components, 1);
  EXPECT_LE(rep.max_valence, 16);
  EXPECT_EQ(rep.boundary_points, 0);
  // chi = V - E + F = 2 for a closed genus-0 surface.
  const auto V = static_cast<int64_t>(s.num_points());
  EXPECT_EQ(V - s.num_edges() + static_cast<int64_t>(s.triangle_list().size()), 2);
}

TEST(Resample, ParamsAcceptARatioOfTwoAndNoTighter) {
  Params p;
  p.r_min = 0.3f;
  p.r_max = 0.6f;
  EXPECT_NO_THROW(p.validate());
  p.r_max = std::nextafter(0.6f, 0.0f); // one float below: within the rounding tolerance
  EXPECT_NO_THROW(p.validate());
  p.r_max = 0.59f;
  try {
    p.validate();
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput &e) {
    EXPECT_NE(std::string(e.what()).find("at least 2 x r_min"), std::string::npos) << e.what();
  }
  p.r_min = 0.6f; // the ratio 0.6 that growth could not hold (93 of 100 steps failed check())
  p.r_max = 1.0f;
  EXPECT_THROW(p.validate(), InvalidInput);
}

TEST(Resample, ThinNeckIsCappedWhenTheLinkConditionRefusesItsFuse) {
  // A closed tube of 3-point rings: a wide body, then a neck whose edge
  // 0-1 (0.2) is below 0.5 r_min, then a thin tip. Point 2 of the neck is
  // linked to both ends of that edge without a triangle on it, so the link
  // condition refuses its fuse; the tip beyond the neck is removed, the
  // neck capped, and the edge fused.
  const float kPi = 3.14159265f;
  Surface s = ring_tube({{0.0f, 0.55f, {0, 2 * kPi / 3, 4 * kPi / 3}},
                         {0.6f, 0.55f, {0, 2 * kPi / 3, 4 * kPi / 3}},
                         {1.2f, 0.2f, {0, kPi / 3, 10 * kPi / 9}}, // the neck
                         {1.7f, 0.2f, {0, 2 * kPi / 3, 4 * kPi / 3}}},
                        -0.6f, 2.2f);
  const int32_t n0 = s.num_points();
  ASSERT_EQ(n0, 14);
  const int32_t neck0 = 6, neck1 = 7;
  ASSERT_TRUE(s.has_edge(neck0, neck1));
  ASSERT_LT(glm::length(s.positions()[neck0] - s.positions()[neck1]), 0.5f * s.params().r_min);
  ASSERT_EQ(collapse_edge(s, neck0, neck1), CollapseVeto::Link);
  StepStats st;
  resample(s, st);
  EXPECT_LT(s.num_points(), n0);
  const CheckReport rep = measure(s);
  EXPECT_GE(rep.min_edge, 0.5 * s.params().r_min);
  EXPECT_EQ(rep.components, 1);
  EXPECT_EQ(s.num_points() - s.num_edges() + static_cast<int64_t>(s.triangle_list().size()), 2);
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_GE(s.valence(i), 3);
  // Still an oriented 2-manifold, and nothing above the neck is left.
  const auto tris = s.triangle_list();
  std::vector<glm::vec3> pts(s.positions().begin(), s.positions().end());
  EXPECT_NO_THROW(Surface::from_triangles(pts, tris, Params{}));
  for (const auto &p : s.positions())
    EXPECT_LT(p.z, 1.25f);
}

TEST(Resample, SharpCornerEarIsCutOffWhenItsBaseIsTooShort) {
  // grid_patch's corner (4, 0) is an "ear": a boundary point of valence 2
  // whose one triangle rests on the interior edge between its neighbours 3
  // and 9. Squeezing 3 and 9 to 0.2 apart (a corner compressed to a sharp
  // spike) makes that edge too short, and no fuse may take it: it joins two
  // boundary points, so fusing it would pinch the surface. The ear is cut
  // off, which makes 3-9 a boundary edge, and the edge is fused.
  Surface s = grid_patch(4, 4, 0.75f);
  const int32_t ear = 4, a = 3, c = 9;
  ASSERT_TRUE(s.is_boundary(ear));
  ASSERT_EQ(s.valence(ear), 2);
  ASSERT_TRUE(s.has_edge(a, c));
  auto &P = s.positions();
  const glm::vec3 mid = 0.5f * (P[a] + P[c]), u = glm::normalize(P[c] - P[a]);
  P[a] = mid - 0.1f * u;
  P[c] = mid + 0.1f * u;
  ASSERT_EQ(collapse_edge(s, a, c), CollapseVeto::Boundary);
  const int64_t loop0 =
      s.num_points() - s.num_edges() + static_cast<int64_t>(s.triangle_list().size());
  const int32_t n0 = s.num_points();
  StepStats st;
  resample(s, st);
  const CheckReport rep = measure(s);
  EXPECT_GE(rep.min_edge, 0.5 * s.params().r_min);
  EXPECT_EQ(rep.components, 1);
  // Still one disc (Euler characteristic 1), an oriented 2-manifold.
  EXPECT_EQ(s.num_points() - s.num_edges() + static_cast<int64_t>(s.triangle_list().size()), loop0);
  const auto tris = s.triangle_list();
  std::vector<glm::vec3> pts(s.positions().begin(), s.positions().end());
  EXPECT_NO_THROW(Surface::from_triangles(pts, tris, Params{}));
  // The spike's tip is gone: nothing is left beyond the squeezed pair.
  EXPECT_GE(st.fused, 2);
  for (const auto &p : s.positions())
    EXPECT_LT(glm::dot(p - mid, glm::normalize(glm::vec3(1, -1, 0))), 0.2f);
  EXPECT_LE(s.num_points(), n0 + st.spawned - 2);
}

TEST(Resample, FlipRefusesAFlatTriangleAtAnyScale) {
  // In a grid of 4 x 4 cells, diagonal 6-12 has opposite vertices 7 and 11.
  // With 6 moved onto the middle of 7-11, flipping 6-12 to 7-11 would make
  // triangle (7, 6, 11) flat. Rounding leaves its normal about 1e-7 x L^2
  // long with either sign, which an absolute bound let through once edges
  // were a few units long (and a fuse could lay points flat the same way).
  // Every scale and offset must refuse it; the unmoved grid flips.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> off(-100.0f, 100.0f);
  int refused = 0, tried = 0;
  for (float scale : {0.01f, 1.0f, 50.0f, 1000.0f})
    for (int t = 0; t < 25; ++t) {
      Params p;
      p.r_min = 0.5f * scale;
      p.r_max = scale;
      Surface s = grid_patch(4, 4, 0.6f * scale, 0.0f, false, p);
      ASSERT_TRUE(s.has_edge(6, 12));
      ASSERT_EQ(std::minmax(s.left_of(6, 12), s.right_of(6, 12)), std::minmax(7, 11));
      const glm::vec3 shift = scale * glm::vec3(off(rng), off(rng), off(rng));
      for (auto &q : s.positions())
        q += shift;
      Surface fresh = s;
      EXPECT_TRUE(flip_edge(fresh, 6, 12)) << "scale " << scale;
      auto &P = s.positions();
      P[6] = 0.5f * (P[7] + P[11]);
      ++tried;
      refused += flip_edge(s, 6, 12) ? 0 : 1;
    }
  EXPECT_EQ(refused, tried);
}

TEST(Resample, BoundarySplitNextToAnInteriorCornerReroutesTheBoundary) {
  // Boundary edge 0-1 (1.1, above r_max) with interior point 2 just 0.2 from
  // its midpoint. Its split lands a boundary point there; fusing that point
  // with 2 must keep it on the boundary, which would stretch 2-3 and 2-4 to
  // 1.1 (past r_max), so the fuse is refused. The new point is removed with
  // its two triangles instead and the boundary runs 0 - 2 - 1.
  const std::vector<glm::vec3> v = {
      {-0.55f, 0, 0}, {0.55f, 0, 0}, {0, 0.2f, 0}, {0.7f, 0.85f, 0}, {-0.7f, 0.85f, 0}};
  const std::vector<std::array<int32_t, 3>> f = {{0, 1, 2}, {2, 1, 3}, {2, 3, 4}, {2, 4, 0}};
  Surface s = Surface::from_triangles(v, f, Params{});
  ASSERT_FALSE(s.is_boundary(2));
  StepStats st;
  resample(s, st);
  const CheckReport rep = measure(s);
  EXPECT_TRUE(rep.ok) << rep.problem;
  EXPECT_GE(rep.min_edge, s.params().r_min);
  EXPECT_EQ(s.num_points() - s.num_edges() + static_cast<int64_t>(s.triangle_list().size()), 1);
  EXPECT_TRUE(s.is_boundary(2));
  EXPECT_EQ(s.positions()[2], v[2]);
  EXPECT_TRUE(s.has_edge(0, 2));
  EXPECT_TRUE(s.has_edge(2, 1));
  EXPECT_FALSE(s.has_edge(0, 1));
}

TEST(Resample, SplitRefusedByTheValenceCapIsRetriedAfterTheFuses) {
  // A wheel: centre 0 with kMaxValence = 16 spokes of 1.6 to a rim whose
  // gaps are 18 degrees (rim edges 0.5006) but one of 90 degrees (rim edge
  // 1-16, 2.26 long). The longest edge is split first, and that split is
  // refused: it would give the centre a 17th neighbour. The spokes' splits
  // then put midpoints 0.25 apart round the centre; fusing those lowers its
  // valence, and the split of 1-16 is tried again within the same pass.
  const float kPi = 3.14159265f;
  std::vector<glm::vec3> v = {{0, 0, 0}};
  for (int k = 0; k < 16; ++k) {
    const float a = k * 18.0f * kPi / 180.0f;
    v.push_back({1.6f * std::cos(a), 1.6f * std::sin(a), 0});
  }
  std::vector<std::array<int32_t, 3>> f;
  for (int32_t k = 1; k <= 16; ++k)
    f.push_back({0, k, k % 16 + 1});
  Surface s = Surface::from_triangles(v, f, Params{});
  ASSERT_EQ(s.valence(0), kMaxValence);
  ASSERT_TRUE(s.has_edge(16, 1));
  StepStats st;
  resample(s, st);
  EXPECT_GE(st.deferred_splits, 1);
  EXPECT_FALSE(s.has_edge(16, 1));
  EXPECT_LT(s.valence(0), kMaxValence);
  EXPECT_EQ(s.count_components(), 1);
  EXPECT_EQ(s.num_points() - s.num_edges() + static_cast<int64_t>(s.triangle_list().size()), 1);
}

TEST(Resample, StripPinchedAcrossItsWidthLosesAPointAlongItsBoundary) {
  // A strip one triangle wide (every point on the boundary), squeezed so
  // that the interior edge 2-5 across it is 0.2 long. Fusing 2-5 would pinch
  // the strip into two; one of its ends is fused into a neighbour along the
  // boundary instead.
  std::vector<glm::vec3> v;
  for (int k = 0; k < 4; ++k)
    v.push_back({0.7f * k, 0, 0}); // 0-3: bottom
  for (int k = 0; k < 4; ++k)
    v.push_back({0.7f * k + 0.35f, 0.6f, 0}); // 4-7: top
  v[2] = {1.25f, 0.2f, 0};
  v[5] = {1.1f, 0.33f, 0};
  std::vector<std::array<int32_t, 3>> f;
  for (int32_t k = 0; k < 3; ++k) {
    f.push_back({k, k + 1, 4 + k});
    f.push_back({k + 1, 5 + k, 4 + k});
  }
  Surface s = Surface::from_triangles(v, f, Params{});
  ASSERT_TRUE(s.is_boundary(2) && s.is_boundary(5));
  ASSERT_GE(s.left_of(2, 5), 0);
  ASSERT_GE(s.right_of(2, 5), 0);
  ASSERT_EQ(collapse_edge(s, 2, 5), CollapseVeto::Boundary);
  StepStats st;
  resample(s, st);
  const CheckReport rep = measure(s);
  EXPECT_GE(rep.min_edge, 0.5 * s.params().r_min);
  EXPECT_LT(s.num_points(), 8 + st.spawned);
  EXPECT_EQ(s.count_components(), 1);
  EXPECT_EQ(s.num_points() - s.num_edges() + static_cast<int64_t>(s.triangle_list().size()), 1);
  const auto tris = s.triangle_list();
  std::vector<glm::vec3> pts(s.positions().begin(), s.positions().end());
  EXPECT_NO_THROW(Surface::from_triangles(pts, tris, Params{}));
}

TEST(Resample, LongEdgeWhoseMidpointWouldLieNextToACornerIsFlippedNotSplit) {
  // A flat grid of 0.65 cells (diagonals 0.92) with one diagonal (i, j)
  // stretched to 1.12: its midpoint, the cell's centre, lies 0.46 from the
  // other two corners a and b, inside r_min. The edge is flipped to (a, b)
  // (0.92) instead of spawning a point there.
  auto stretched = [](float lift) {
    Surface s = grid_patch(6, 6, 0.65f);
    const int32_t i = 16, j = 24; // (2, 2) and (3, 3)
    auto &P = s.positions();
    const glm::vec3 along = glm::normalize(P[j] - P[i]);
    P[i] -= 0.1f * along;
    P[j] += 0.1f * along;
    P[17].z += lift; // a = (3, 2): lifting it folds the quad (i, b, j, a)
    return s;
  };
  {
    Surface s = stretched(0.0f);
    ASSERT_TRUE(s.has_edge(16, 24));
    ASSERT_FALSE(s.has_edge(17, 23));
    ASSERT_GT(glm::length(s.positions()[24] - s.positions()[16]), 1.1f);
    const int32_t before = s.num_points();
    StepStats st;
    resample(s, st);
    EXPECT_EQ(st.spawned, 0);
    EXPECT_EQ(s.num_points(), before);
    EXPECT_FALSE(s.has_edge(16, 24));
    EXPECT_TRUE(s.has_edge(17, 23));
    const auto m = measure(s);
    EXPECT_GE(m.min_edge, 0.5f);
    EXPECT_LE(m.max_edge, 1.0f);
    EXPECT_EQ(m.problem, "");
  }
  {
    // A folded quad may not be flipped (that would cut across the crease):
    // the edge is split as usual.
    Surface s = stretched(0.4f);
    StepStats st;
    resample(s, st);
    EXPECT_GE(st.spawned, 1);
    EXPECT_EQ(st.flipped, 0);
    EXPECT_LE(measure(s).max_edge, 1.0f);
  }
}

namespace {
// Flat patch, normals +z: interior points i = 0 and j = 1 (edge of length
// `edge` on the x axis) and the tip b = 2, of valence 3, inside triangle
// (i, j, c): c = 3 is linked to both ends without a triangle on the edge, so
// the link condition refuses the fuse, and the flip to (a, b), 1.45 long, is
// refused too.
Surface tip_behind_an_edge(float edge) {
  const int32_t i = 0, j = 1, b = 2, c = 3, a = 4, p1 = 5, p2 = 6, p3 = 7, q3 = 8, q2 = 9, q1 = 10;
  const float m = 0.5f * edge;
  const std::vector<glm::vec3> v = {
      {0.0f, 0.0f, 0.0f},        {edge, 0.0f, 0.0f},       {m, 0.55f, 0.0f},
      {m, 1.1f, 0.0f},           {m, -0.9f, 0.0f},         {-0.5f, 0.6f, 0.0f},
      {-0.7f, 0.0f, 0.0f},       {-0.5f, -0.6f, 0.0f},     {edge + 0.5f, -0.6f, 0.0f},
      {edge + 0.7f, 0.0f, 0.0f}, {edge + 0.5f, 0.6f, 0.0f}};
  const std::vector<std::array<int32_t, 3>> f = {{i, j, b},   {i, b, c},   {j, c, b},   {i, c, p1},
                                                 {i, p1, p2}, {i, p2, p3}, {i, p3, a},  {i, a, j},
                                                 {j, a, q3},  {j, q3, q2}, {j, q2, q1}, {j, q1, c}};
  return Surface::from_triangles(v, f, Params{});
}
} // namespace

TEST(Resample, ShortEdgeBehindAThinTipIsFusedAfterTheTipGoes) {
  // Edge 0.2, below 0.5 r_min. The tip is removed first, into i where i
  // stands. The fuse's own guard (no edge shorter than the one fused, i-b)
  // refuses that, as (i, j) is shorter, and the other places for i as well:
  // the midpoint of (i, b) brings i nearer j, and at b, i would be as near j
  // as b was. Below 0.5 r_min the removal may keep (i, j) as it is.
  Surface s = tip_behind_an_edge(0.2f);
  const int32_t i = 0, j = 1, b = 2;
  ASSERT_EQ(s.num_points(), 11);
  ASSERT_FALSE(s.is_boundary(i) || s.is_boundary(j) || s.is_boundary(b));
  ASSERT_EQ(s.valence(b), 3);
  {
    Surface t = s;
    ASSERT_EQ(collapse_edge(t, i, j), CollapseVeto::Link);
    ASSERT_NE(collapse_edge(t, i, b, 1.5f), CollapseVeto::None);
    ASSERT_FALSE(flip_edge(t, i, j));
  }
  StepStats st;
  resample(s, st);
  EXPECT_GE(st.fused, 2); // the tip, then the edge
  const CheckReport rep = measure(s);
  EXPECT_GE(rep.min_edge, 0.5 * s.params().r_min);
  EXPECT_LE(rep.max_edge, s.params().r_max);
  EXPECT_EQ(rep.components, 1);
  // Still an oriented disc: no triangle turned over.
  for (const auto &t : s.triangle_list()) {
    const glm::vec3 &x = s.positions()[t[0]], &y = s.positions()[t[1]], &z = s.positions()[t[2]];
    EXPECT_GT(glm::cross(y - x, z - x).z, 0.0f);
  }
  EXPECT_EQ(s.num_points() - s.num_edges() + static_cast<int64_t>(s.triangle_list().size()), 1);
}

TEST(Resample, EdgeThatTheStrictPassLeavesBelowHalfRminGetsAnotherPass) {
  // A 50-point disc of the stress sweep (./dev stress, seed 2: a smooth
  // field shearing it by up to 0.3 per step), saved just before the
  // resampling where it failed: a long edge across a thin quad, whose
  // opposite corners both lie near its midpoint, is split (the flip to those
  // corners would be shorter than r_min); the strict pass fuses the midpoint
  // into one corner, which leaves the two corners 0.44 r_min apart, and
  // only a fuse that may stretch edges (then the splits after it) can take
  // that edge. A further pass, for edges below 0.5 r_min only, does.
  Surface s = load_surface(VELOGROW_TEST_DATA "/sheared_disc_before_resample.vgt");
  ASSERT_EQ(s.num_points(), 50);
  // Edges longer than r_max after the move, none below 0.5 r_min yet.
  ASSERT_GT(measure(s).max_edge, s.params().r_max);
  ASSERT_GT(measure(s).min_edge, 0.6 * s.params().r_min);
  StepStats st;
  resample(s, st);
  const CheckReport rep = measure(s);
  EXPECT_GE(rep.min_edge, 0.5 * s.params().r_min);
  EXPECT_LE(rep.max_edge, s.params().r_max);
  EXPECT_EQ(rep.problem, "");
  EXPECT_EQ(rep.components, 1);
}

namespace {
int64_t edges_out_of_range(const Surface &s) {
  const CheckReport r = measure(s);
  return r.short_edges + r.long_edges;
}
} // namespace

TEST(Resample, DensityRoundsThatStopConvergingKeepTheirBestRound) {
  // A sphere at 0.5 / 1.0 resampled to 0.3 / 0.6: the edges out of range
  // after each round go 55, 339, 172, 492, 154, ... instead of falling. The
  // rounds keep the best of them, whether they stall or run out, so more
  // rounds never end worse than one (three rounds used to end at 14 against
  // one round's 8).
  Surface s = make_sphere(12.0f, Params{});
  Params p = s.params();
  p.r_min = 0.3f;
  p.r_max = 0.6f;
  s.set_params(p);
  Surface one = s;
  resample_to_density(one, 1);
  ASSERT_GT(edges_out_of_range(one), 0);
  for (int rounds : {2, 3, 4, 5, 6, 50}) {
    Surface more = s;
    resample_to_density(more, rounds);
    EXPECT_LE(edges_out_of_range(more), edges_out_of_range(one)) << rounds << " rounds";
    EXPECT_GT(more.num_points(), 3 * s.num_points()); // at 0.6 the sphere holds 3.6x the points
    const CheckReport r = measure(more);
    EXPECT_EQ(r.components, 1);
    EXPECT_GE(r.min_valence, 3);
    EXPECT_LE(r.max_valence, kMaxValence);
  }
}

TEST(Resample, NoFuseOrFlipFoldsAFanThroughItself) {
  // 24 points cut from a disc under strong strain (bench/stress_fields.py,
  // seed 2132147592, step 31), just after the move. Its resampling takes a
  // fuse and a flip that would each make two triangles of one fan, sharing
  // only its centre, cross (one crossing pair is left when neither is
  // checked); the fuse goes to another candidate position or is refused,
  // and the flip is refused.
  Surface s = load_surface(VELOGROW_TEST_DATA "/strained_patch_before_resample.vgt");
  ASSERT_EQ(s.num_points(), 24);
  auto crossings = [&] { return find_self_intersections(s.positions(), s.triangle_list()).size(); };
  ASSERT_EQ(crossings(), 0u);
  StepStats st;
  resample(s, st);
  EXPECT_GT(st.fused, 0);
  EXPECT_GT(st.flipped, 0);
  EXPECT_EQ(crossings(), 0u);
}

namespace {
// Steps a patch cut from a strained run of `./dev stress` (velocities kept)
// once: it crosses itself neither before nor after. Returns the stats.
StepStats step_untangled(const std::string &file, int32_t points) {
  Surface s = load_surface(std::string(VELOGROW_TEST_DATA "/") + file);
  EXPECT_EQ(s.num_points(), points);
  auto crossings = [&] { return find_self_intersections(s.positions(), s.triangle_list()).size(); };
  EXPECT_EQ(crossings(), 0u);
  const StepStats st = s.step(1);
  EXPECT_EQ(crossings(), 0u) << file;
  return st;
}
} // namespace

TEST(Resample, NoFusePushesATriangleThroughANeighbouringOne) {
  // A 42-point patch cut (a ball of 2 r_max) from a strained sphere of
  // `./dev stress` (seed 1342660972, the start of step 27, velocities kept):
  // without the look at the triangles within two edges of a fuse, the step's
  // stretching fuse pass pushes a triangle of a fused point's new fan through
  // a nearby one that shares no point with it (three crossing pairs); the
  // fuse then takes another candidate position or is refused.
  EXPECT_GT(step_untangled("strained_patch_before_fuse.vgt", 42).fused, 0);
}

TEST(Resample, NoFusePushesATriangleThroughOneThreeEdgesAway) {
  // A 51-point patch cut (a ball of 2 r_max) from a strained sphere of
  // `./dev stress` at r_max = 50 (seed 841520641, the start of step 28,
  // velocities kept): looking only at the triangles within two edges of a
  // fuse, the step's stretching fuse pass pushes a fused point's triangles
  // through three triangles three edges away (six crossing pairs).
  EXPECT_GT(step_untangled("strained_patch_before_far_fuse.vgt", 51).fused, 0);
}

TEST(Resample, NoFlipPushesATriangleThroughANeighbouringOne) {
  // A 53-point patch cut (a ball of 2.5 r_max) from a strained disc of
  // `./dev stress` (seed 1198194176, the start of step 25, velocities kept):
  // a flip moves no point, but its two new triangles are the other half of
  // the tetrahedron of its quad, and here a triangle next to the quad
  // lies across it: without the look at the triangles within two edges of
  // the quad, the step's flips around touched points leave two crossing
  // pairs.
  EXPECT_GT(step_untangled("strained_patch_before_flip.vgt", 53).flipped, 0);
}

namespace {
// The 3-cycles of s that bound no triangle, as twice their area over their
// longest side squared (0 when the three points lie on one line).
std::vector<float> open_cycle_flatness(const Surface &s) {
  std::vector<float> out;
  const auto &P = s.positions();
  std::set<std::array<int32_t, 3>> faces;
  for (auto t : s.triangle_list()) {
    std::sort(t.begin(), t.end());
    faces.insert(t);
  }
  for (int32_t u = 0; u < s.num_points(); ++u) {
    if (s.is_dead(u))
      continue;
    for (int32_t v : s.ring(u))
      for (int32_t w : s.ring(v))
        if (u < v && v < w && s.has_edge(u, w) && !faces.count({u, v, w})) {
          const float l2 =
              std::max({glm::dot(P[v] - P[u], P[v] - P[u]), glm::dot(P[w] - P[u], P[w] - P[u]),
                        glm::dot(P[w] - P[v], P[w] - P[v])});
          out.push_back(glm::length(glm::cross(P[v] - P[u], P[w] - P[u])) / l2);
        }
  }
  return out;
}
} // namespace

TEST(Resample, NoFuseClosesAFlatCycleOfThreeEdges) {
  // A surface caught inside resampling (a patch of `./dev stress` seed
  // 1606478478, step 24): point 156 sits on the segment between 53 and 71,
  // the midpoint of an earlier split of it, and fusing 62 into 53 would give
  // 53 the edge to 71 again. The three would then form a 3-cycle bounding no
  // triangle along which the surface lies folded flat, and the next split of
  // (53, 71) put a point on top of 156 (twenty crossing pairs). The fuse is
  // refused.
  Surface s = load_surface(VELOGROW_TEST_DATA "/flat_cycle_before_fuse.vgt");
  ASSERT_TRUE(s.has_edge(53, 62));
  ASSERT_FALSE(s.has_edge(53, 71));
  ASSERT_TRUE(s.has_edge(53, 156) && s.has_edge(71, 156));
  const glm::vec3 mid = 0.5f * (s.positions()[53] + s.positions()[71]);
  ASSERT_LT(glm::length(s.positions()[156] - mid), 1e-5f * s.params().r_max);
  ASSERT_TRUE(open_cycle_flatness(s).empty());
  EXPECT_EQ(collapse_edge(s, 53, 62, 1.5f), CollapseVeto::Fold);
  for (float f : open_cycle_flatness(s))
    EXPECT_GT(f, 0.01f);
}

TEST(Resample, HugeFiniteAttributesStayFiniteThroughSplitsAndFuses) {
  // A uv or channel value near FLT_MAX (read from a file, say) must not be
  // averaged to inf when an edge splits or fuses.
  Surface s = icosphere(4.0f, 3);
  resample_to_density(s);
  for (int32_t i = 0; i < s.num_points(); ++i)
    s.velocities()[i] = s.normals()[i] * 3.0f;
  auto &ch = s.float_channel("w");
  for (int32_t i = 0; i < s.num_points(); ++i) {
    s.uvs()[i] = {3e38f, -3e38f};
    ch[i] = 3e38f;
  }
  const int32_t n = s.num_points();
  s.step(10);
  ASSERT_GT(s.num_points(), n);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    ASSERT_EQ(s.uvs()[i].x, 3e38f) << i;
    ASSERT_EQ(s.uvs()[i].y, -3e38f) << i;
    ASSERT_EQ(s.float_channel("w")[i], 3e38f) << i;
  }
  const std::string path = ::testing::TempDir() + "huge_attributes.vgs";
  EXPECT_NO_THROW(save_surface(s, path));
  std::remove(path.c_str());
}
