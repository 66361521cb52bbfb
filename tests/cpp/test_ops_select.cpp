#include <gtest/gtest.h>

#include <cmath>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/select.hpp"
#include "velogrow/ops/support.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

namespace {
int count(const Mask &m) {
  int c = 0;
  for (uint8_t f : m)
    c += f != 0;
  return c;
}
} // namespace

TEST(OpsSelect, CenterSnapsToNearestPointAndRejectsBadInput) {
  Surface s = make_plane(10.0f, 10.0f, Params{});
  const int32_t c = resolve_center(s, glm::vec3(0.1f, -0.1f, 3.0f));
  for (int32_t i = 0; i < s.num_points(); ++i)
    EXPECT_LE(glm::length(s.positions()[c] - glm::vec3(0.1f, -0.1f, 3.0f)),
              glm::length(s.positions()[i] - glm::vec3(0.1f, -0.1f, 3.0f)) + 1e-6f);
  EXPECT_EQ(resolve_center(s, Center{int32_t{3}}), 3);
  EXPECT_THROW(resolve_center(s, Center{s.num_points()}), InvalidInput);
  EXPECT_THROW(resolve_center(s, Center{int32_t{-1}}), InvalidInput);
  EXPECT_THROW(resolve_center(s, glm::vec3(NAN, 0, 0)), InvalidInput);
  EXPECT_THROW(select_plane_radius(s, int32_t{0}, {-1.0f}), InvalidInput);
  EXPECT_THROW(select_half_space(s, {0, 0, 0}, {0, 0, 0}), InvalidInput);
}

TEST(OpsSelect, PlaneRadiusIsTheTangentDiscAndDepthExcludesTheFarSide) {
  Surface sp = make_sphere(5.0f, Params{});
  const int32_t top = resolve_center(sp, glm::vec3(0, 0, 5));
  const glm::vec3 o = sp.positions()[top], n = sp.normals()[top];
  const Mask all = select_plane_radius(sp, top, {2.0f});
  PlaneRadiusSelection near;
  near.radius = 2.0f;
  near.depth = 3.0f;
  const Mask front = select_plane_radius(sp, top, near);
  int far = 0;
  for (int32_t i = 0; i < sp.num_points(); ++i) {
    const glm::vec3 e = sp.positions()[i] - o;
    const glm::vec3 t = e - glm::dot(e, n) * n;
    EXPECT_EQ(all[i] != 0, glm::length(t) <= 2.0f) << i;
    if (all[i] && !front[i]) {
      EXPECT_LT(sp.positions()[i].z, 0.0f);
      ++far;
    }
  }
  EXPECT_GT(far, 5); // the bottom cap projects inside too, as in the thesis
  EXPECT_GT(count(front), 5);
}

TEST(OpsSelect, ReachStopsAtPointsOutsideTheDistance) {
  // Figure 5.5: on a U-shaped mask, points close to p across the gap are
  // not reachable.
  Surface s = make_plane(20.0f, 20.0f, Params{});
  Mask u(static_cast<std::size_t>(s.num_points()), 0);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 p = s.positions()[i];
    u[i] = !(std::abs(p.x) < 1.0f && p.y > -4.0f); // a slot cut up the middle
  }
  const int32_t c = resolve_center(s, glm::vec3(-3, 2, 0));
  const Mask r = select_reach(s, c, 6.0f, u);
  int across = 0, near_across = 0;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 p = s.positions()[i];
    if (r[i]) {
      EXPECT_LT(glm::length(p - s.positions()[c]), 6.0f);
      across += p.x > 1.0f;
    }
    if (u[i] && p.x > 1.0f && glm::length(p - s.positions()[c]) < 6.0f)
      ++near_across;
  }
  EXPECT_GT(near_across, 10);
  EXPECT_EQ(across, 0);
}

TEST(OpsSelect, HalfSpaceHeightBandLabelAndWeight) {
  Surface s = make_sphere(4.0f, Params{});
  const Mask up = select_half_space(s, {0, 0, 1}, {0, 0, 2});
  const Mask band = select_height_band(s, -1.0f, 1.0f);
  auto &lab = s.int_channel("lab");
  auto &w = s.float_channel("w");
  for (int32_t i = 0; i < s.num_points(); ++i) {
    lab[i] = s.positions()[i].x > 0 ? 2 : 1;
    w[i] = s.positions()[i].y;
  }
  const Mask two = select_label(s, "lab", 2);
  const Mask heavy = select_weight(s, "w", 1.5f);
  const Mask both = select_weight(s, "w", 1.5f, 100.0f, two);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 p = s.positions()[i];
    EXPECT_EQ(up[i] != 0, p.z >= 1.0f);
    EXPECT_EQ(band[i] != 0, p.z >= -1.0f && p.z <= 1.0f);
    EXPECT_EQ(two[i] != 0, p.x > 0);
    EXPECT_EQ(heavy[i] != 0, p.y >= 1.5f);
    EXPECT_EQ(both[i] != 0, p.y >= 1.5f && p.x > 0);
  }
  EXPECT_THROW(select_label(s, "w", 1), InvalidInput);
  EXPECT_THROW(select_weight(s, "nope", 0.0f), InvalidInput);
  write_mask(s, "sel", up);
  EXPECT_EQ(mask_from_channel(s, "sel"), up);
}
