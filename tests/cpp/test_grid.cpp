// The sparse spatial hash: queries against brute force, cell neighbourhoods,
// negative coordinates and brick boundaries.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "velogrow/sim/grid.hpp"

using velogrow::SpatialHash;

namespace {

std::vector<glm::vec3> scattered(int n, float extent, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent);
  std::vector<glm::vec3> p(static_cast<std::size_t>(n));
  for (auto &x : p)
    x = {u(rng), u(rng), u(rng)};
  return p;
}

// Same cells (numbers, coordinates, points, boxes) and same entries.
void expect_same_grid(const SpatialHash &g, const SpatialHash &ref) {
  ASSERT_EQ(g.num_cells(), ref.num_cells());
  ASSERT_EQ(g.entries().size(), ref.entries().size());
  for (std::size_t k = 0; k < ref.entries().size(); ++k) {
    EXPECT_EQ(g.entries()[k].index, ref.entries()[k].index);
    EXPECT_EQ(g.entries()[k].cell, ref.entries()[k].cell);
  }
  for (int32_t c = 0; c < ref.num_cells(); ++c) {
    const auto &cc = ref.cell_coords(c);
    EXPECT_EQ(g.cell_coords(c), cc);
    EXPECT_EQ(g.find_cell(cc[0], cc[1], cc[2]), c);
    EXPECT_EQ(g.cell_begin(c), ref.cell_begin(c));
    EXPECT_EQ(g.cell_box(c).lo, ref.cell_box(c).lo);
    EXPECT_EQ(g.cell_box(c).hi, ref.cell_box(c).hi);
    EXPECT_EQ(g.dest_box(c).lo, ref.dest_box(c).lo);
    EXPECT_EQ(g.dest_box(c).hi, ref.dest_box(c).hi);
  }
  EXPECT_EQ(g.max_occupancy(), ref.max_occupancy());
}

} // namespace

TEST(Grid, CellCoordinateIsTheFloorEverywhere) {
  // Negative and positive, integers and just around them, small and large.
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (float scale : {1e-3f, 1.0f, 37.0f, 1e4f, 1e6f, 3e7f}) {
    for (int k = 0; k < 20000; ++k) {
      const float v = u(rng) * scale;
      for (float inv : {1.0f, 0.37f, 2.5f}) {
        ASSERT_EQ(velogrow::cell_coord(v, inv), static_cast<int64_t>(std::floor(v * inv)))
            << v << " * " << inv;
      }
    }
  }
  for (float v : {-2.0f, -1.0f, -0.0f, 0.0f, 1.0f, 2.0f, -1e-30f, 1e-30f, -16777216.0f, 16777215.5f,
                  std::nextafter(-1.0f, 0.0f), std::nextafter(-1.0f, -2.0f)})
    EXPECT_EQ(velogrow::cell_coord(v, 1.0f), static_cast<int64_t>(std::floor(v))) << v;
}

TEST(Grid, QueryFindsEveryPointInTheBoxInCellOrder) {
  const auto P = scattered(3000, 12.0f, 7);
  std::vector<glm::vec3> D(P.size(), glm::vec3(0.25f, -0.5f, 0.0f));
  SpatialHash g;
  g.build(P, D, 1.3f);
  ASSERT_EQ(g.entries().size(), P.size());
  for (const auto &e : g.entries()) {
    EXPECT_EQ(e.p, P[static_cast<std::size_t>(e.index)]);
    EXPECT_EQ(e.d, D[static_cast<std::size_t>(e.index)]);
  }
  const auto Q = scattered(200, 13.0f, 11);
  const float r = 1.7f;
  for (const auto &q : Q) {
    std::vector<int32_t> got;
    int64_t last_x = INT64_MIN, last_y = INT64_MIN, last_z = INT64_MIN;
    int32_t last_index = -1;
    g.for_each_near(q, r, [&](const SpatialHash::Entry &e) {
      got.push_back(e.index);
      // Cells in x, y, z order; points of one cell in index order.
      const auto &c = g.cell_coords(e.cell);
      const bool same = c[0] == last_x && c[1] == last_y && c[2] == last_z;
      if (same) {
        EXPECT_GT(e.index, last_index);
      } else {
        EXPECT_TRUE(std::tie(c[0], c[1], c[2]) > std::tie(last_x, last_y, last_z));
      }
      last_x = c[0], last_y = c[1], last_z = c[2], last_index = e.index;
      return true;
    });
    std::sort(got.begin(), got.end());
    EXPECT_TRUE(std::adjacent_find(got.begin(), got.end()) == got.end());
    for (std::size_t i = 0; i < P.size(); ++i) {
      const glm::vec3 d = P[i] - q;
      if (std::abs(d.x) <= r && std::abs(d.y) <= r && std::abs(d.z) <= r) {
        EXPECT_TRUE(std::binary_search(got.begin(), got.end(), static_cast<int32_t>(i)))
            << "point " << i << " missed";
      }
    }
  }
}

TEST(Grid, AroundMatchesFindCellAcrossBricks) {
  // Points on both sides of the origin, so cells and bricks have negative
  // coordinates and neighbourhoods straddle brick boundaries.
  const auto P = scattered(4000, 9.0f, 3);
  SpatialHash g;
  g.build(P, 1.0f);
  SpatialHash::AroundCache cache;
  for (int32_t c = 0; c < g.num_cells(); ++c) {
    const auto &cc = g.cell_coords(c);
    EXPECT_EQ(g.find_cell(cc[0], cc[1], cc[2]), c);
    int32_t out[27];
    g.around(c, cache, out);
    int k = 0;
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy)
        for (int64_t dz = -1; dz <= 1; ++dz, ++k)
          EXPECT_EQ(out[k], g.find_cell(cc[0] + dx, cc[1] + dy, cc[2] + dz));
    // The box bounds the cell's points.
    const auto &box = g.cell_box(c);
    for (int32_t e = g.cell_begin(c); e < g.cell_begin(c + 1); ++e) {
      const auto &p = g.entries()[static_cast<std::size_t>(e)].p;
      EXPECT_TRUE(p.x >= box.lo.x && p.y >= box.lo.y && p.z >= box.lo.z);
      EXPECT_TRUE(p.x <= box.hi.x && p.y <= box.hi.y && p.z <= box.hi.z);
    }
  }
  EXPECT_EQ(g.find_cell(1000, 1000, 1000), -1);
}

TEST(Grid, RebuildsWithFewerAndMoreCells) {
  SpatialHash g;
  // One point per cell far apart (the table grows while filling), then a
  // dense cluster (it shrinks), then empty.
  std::vector<glm::vec3> sparse;
  for (int i = 0; i < 5000; ++i)
    sparse.push_back({static_cast<float>(i) * 3.0f, static_cast<float>(-i), 0.5f});
  g.build(sparse, 1.0f);
  EXPECT_EQ(g.num_cells(), 5000);
  EXPECT_EQ(g.max_occupancy(), 1);
  for (int i = 0; i < 5000; i += 97) {
    const int32_t c = g.find_cell(3 * i, -i, 0);
    ASSERT_GE(c, 0);
    EXPECT_EQ(g.entries()[static_cast<std::size_t>(g.cell_begin(c))].index, i);
  }
  const std::vector<glm::vec3> dense(100, glm::vec3(0.1f, 0.2f, 0.3f));
  g.build(dense, 1.0f);
  EXPECT_EQ(g.num_cells(), 1);
  EXPECT_EQ(g.max_occupancy(), 100);
  g.build(std::vector<glm::vec3>{}, 1.0f);
  EXPECT_EQ(g.num_cells(), 0);
  EXPECT_TRUE(g.for_each_near(glm::vec3(0.0f), 5.0f, [](const SpatialHash::Entry &) {
    ADD_FAILURE() << "empty grid visited a point";
    return true;
  }));
}

TEST(Grid, SameEntriesForAnyNumberOfWorkers) {
  const auto P = scattered(30000, 20.0f, 5);
  const std::vector<glm::vec3> D(P.size(), glm::vec3(0.1f));
  SpatialHash one, two, three;
  one.build(P, D, 1.1f, 1);
  two.build(P, D, 1.1f, 2);
  three.build(P, D, 1.1f, 3);
  for (const SpatialHash *g : {&two, &three}) {
    ASSERT_EQ(g->num_cells(), one.num_cells());
    for (std::size_t k = 0; k < P.size(); ++k) {
      EXPECT_EQ(g->entries()[k].index, one.entries()[k].index);
      EXPECT_EQ(g->entries()[k].cell, one.entries()[k].cell);
    }
    expect_same_grid(*g, one);
  }
}

TEST(Grid, ReusedGridMatchesAFreshOneWhateverItsLastWorkerCount) {
  // Each worker keeps its own brick table between builds; a build with
  // fewer workers, or with other points, must not see what an earlier one
  // left there.
  const auto P = scattered(30000, 20.0f, 5);
  const auto Q = scattered(20000, 9.0f, 6);
  const std::vector<glm::vec3> D(P.size(), glm::vec3(0.1f)), E(Q.size(), glm::vec3(-0.2f));
  SpatialHash reused;
  reused.build(P, D, 1.1f, 3);
  for (int workers : {1, 2, 3}) {
    reused.build(Q, E, 0.7f, workers);
    SpatialHash fresh;
    fresh.build(Q, E, 0.7f, 1);
    expect_same_grid(reused, fresh);
    reused.build(P, D, 1.1f, 3);
  }
}
