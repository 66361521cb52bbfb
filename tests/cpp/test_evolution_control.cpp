#include <gtest/gtest.h>

#include <random>
#include <set>
#include <vector>

#include <glm/geometric.hpp>

#include "fixtures.hpp"
#include "velogrow/geom/self_intersections.hpp"
#include "velogrow/io/surface_file.hpp"
#include "velogrow/sim/evolution_control.hpp"
#include "velogrow/sim/grid.hpp"
#include "velogrow/sim/resample.hpp"
#include "velogrow/sim/thread_pool.hpp"

using namespace velogrow;

namespace {

struct MoveResult {
  int64_t held = 0;
  int64_t moved_without_relaxation = 0;
  int64_t held_next_to_held = 0; // reason 4: the pass after the judging
  std::vector<int32_t> to_scan;
  std::vector<glm::vec3> after;
};

// One controlled move as the step makes it (reach 0.75 r_max, floor
// 0.8 r_min, cells of 3.4 x the query radius).
MoveResult move(Surface s, const std::vector<glm::vec3> &disp, const std::vector<glm::vec3> &vel,
                int threads) {
  const Params &p = s.params();
  float max_move = 0.0f;
  for (const auto &d : disp)
    max_move = std::max(max_move, glm::length(d));
  const float reach = 0.75f * p.r_max;
  SpatialHash grid;
  ThreadPool pool(threads);
  const Workers workers{threads, threads > 1 ? &pool : nullptr};
  grid.build({s.positions().data(), static_cast<std::size_t>(s.num_points())}, disp,
             3.4f * (reach + max_move), workers);
  EvolutionScratch scratch;
  std::vector<uint8_t> held;
  MoveResult r;
  const std::vector<glm::vec3> before(s.positions().begin(), s.positions().end());
  r.held = controlled_move(s, disp, vel.data(), grid, reach, 0.8f * p.r_min, max_move, workers,
                           scratch, held, &r.to_scan);
  r.after.assign(s.positions().begin(), s.positions().end());
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (!held[u] && r.after[u] != before[u] + disp[u])
      ++r.moved_without_relaxation;
    r.held_next_to_held += held[u] == 4;
  }
  return r;
}

// Every edge out of [r_min, r_max] after the move has an end in to_scan.
void expect_scan_covers_every_edge_out_of_range(const Surface &s, const MoveResult &r,
                                                int64_t &out_of_range) {
  const std::set<int32_t> listed(r.to_scan.begin(), r.to_scan.end());
  const float lo2 = s.params().r_min * s.params().r_min;
  const float hi2 = s.params().r_max * s.params().r_max;
  for (int32_t i = 0; i < s.num_points(); ++i)
    for (int32_t j : s.ring(i)) {
      if (j < i)
        continue;
      const glm::vec3 e =
          r.after[static_cast<std::size_t>(i)] - r.after[static_cast<std::size_t>(j)];
      const float l2 = glm::dot(e, e);
      if (l2 >= lo2 && l2 <= hi2)
        continue;
      ++out_of_range;
      EXPECT_TRUE(listed.count(i) || listed.count(j))
          << "edge " << i << "-" << j << " of length " << std::sqrt(l2) << " not listed";
    }
}

} // namespace

TEST(EvolutionControl, ScanListHasAnEndOfEveryEdgeOutOfRange) {
  // A sphere jostled at random: some points still, some pushed hard enough
  // to stretch, squeeze or fold their triangles (and be held), some with a
  // relaxation that is refused while the velocity alone passes.
  Surface s = velogrow::testing::icosphere(4.0f, 3);
  resample_to_density(s);
  const auto n = static_cast<std::size_t>(s.num_points());
  // Some edges out of range before the move, between points that stay
  // (every 40th point pulled a third of the way to a neighbour or pushed
  // away from it).
  std::vector<bool> still(n, false);
  for (std::size_t i = 0; i < n; i += 40) {
    const auto v = static_cast<int32_t>(i);
    const int32_t w = s.ring(v)[0];
    const glm::vec3 e = s.positions()[w] - s.positions()[v];
    s.positions()[v] += (i % 80 == 0 ? 0.35f : -0.6f) * e;
    still[i] = still[static_cast<std::size_t>(w)] = true;
  }
  int64_t out_of_range = 0, held = 0, fallback = 0;
  std::size_t listed = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    std::vector<glm::vec3> disp(n), vel(n);
    for (std::size_t i = 0; i < n; ++i) {
      const float kind = 0.5f * (u(rng) + 1.0f);
      const glm::vec3 r(u(rng), u(rng), u(rng));
      vel[i] = 0.05f * s.normals()[static_cast<int32_t>(i)];
      if (kind < 0.15f || still[i])
        disp[i] = vel[i] = glm::vec3(0.0f); // still
      else if (kind < 0.6f)
        disp[i] = vel[i] + 0.12f * r; // stretch and squeeze
      else if (kind < 0.7f)
        disp[i] = vel[i] + 0.45f * r; // may fold
      else
        disp[i] = vel[i]; // with the flow
    }
    for (int threads : {1, 2}) {
      const MoveResult r = move(s, disp, vel, threads);
      expect_scan_covers_every_edge_out_of_range(s, r, out_of_range);
      held += r.held;
      fallback += r.moved_without_relaxation;
      listed += std::set<int32_t>(r.to_scan.begin(), r.to_scan.end()).size();
    }
  }
  // The cases the list has to cover all happened, and it is not simply
  // every point.
  EXPECT_GT(out_of_range, 100);
  EXPECT_GT(held, 10);
  EXPECT_GT(fallback, 10);
  EXPECT_LT(listed, 12 * n * 9 / 10);
}

TEST(EvolutionControl, ScanListCoversPointsHeldApartFromAnotherSheet) {
  // Two sheets driven together, the top one also sliding sideways: points
  // held out of reach of the other sheet stay where they are while their
  // neighbours move on, and those that would then come too close to a held
  // neighbour are held after the judging.
  Surface s = velogrow::testing::facing_sheets(0.55f);
  const auto n = static_cast<std::size_t>(s.num_points());
  std::vector<glm::vec3> disp(n), vel(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3 p = s.positions()[static_cast<int32_t>(i)];
    const float dz = (p.z > 0.0f ? -0.2f : 0.2f) * (1.0f + 0.5f * std::sin(3.0f * p.x + p.y));
    disp[i] = vel[i] = glm::vec3(p.z > 0.0f ? 0.35f : 0.0f, 0.0f, dz);
  }
  int64_t out_of_range = 0;
  const MoveResult r = move(s, disp, vel, 1);
  expect_scan_covers_every_edge_out_of_range(s, r, out_of_range);
  EXPECT_GT(r.held, 20);
  EXPECT_GT(r.held_next_to_held, 0);
  EXPECT_GT(out_of_range, 0);
}

TEST(EvolutionControl, ScanListHasAPointHeldOnlyAfterTheJudging) {
  // On a flat grid of spacing 0.55, a point o and its neighbour beyond cross
  // (0.3 each): o turns a triangle over and is held. Its other neighbour i,
  // moving 0.2 toward it, was judged against where o was going, and is held
  // afterwards because it would end within the floor (0.4) of o. i's other
  // neighbour k follows i by 0.13: by the guards' plan every edge of i and k
  // stays within [0.5, 1], but with i held their edge ends 0.42 long; only
  // the listing of i covers it.
  Surface s = velogrow::testing::grid_patch(6, 6, 0.55f);
  const auto n = static_cast<std::size_t>(s.num_points());
  const auto id = [](int x, int y) { return static_cast<std::size_t>(y * 7 + x); };
  std::vector<glm::vec3> disp(n, glm::vec3(0.0f));
  disp[id(3, 3)] = {0.3f, 0.0f, 0.0f};  // o
  disp[id(4, 3)] = {-0.3f, 0.0f, 0.0f}; // beyond o
  disp[id(2, 3)] = {0.2f, 0.0f, 0.0f};  // i
  disp[id(1, 3)] = {0.13f, 0.0f, 0.0f}; // k
  const MoveResult r = move(s, disp, disp, 1);
  ASSERT_EQ(r.after[id(3, 3)], s.positions()[static_cast<int32_t>(id(3, 3))]);
  ASSERT_EQ(r.after[id(2, 3)], s.positions()[static_cast<int32_t>(id(2, 3))]);
  ASSERT_EQ(r.held_next_to_held, 1);
  ASSERT_NEAR(glm::length(r.after[id(2, 3)] - r.after[id(1, 3)]), 0.42f, 1e-5f);
  int64_t out_of_range = 0;
  expect_scan_covers_every_edge_out_of_range(s, r, out_of_range);
  EXPECT_EQ(out_of_range, 1);
}

TEST(EvolutionControl, ScanListHasNeighboursThatBothMovedByTheirVelocityAlone) {
  // Two facing sheets of spacing 0.6, 0.9 apart. Neighbours i and k of the
  // lower one slide toward each other (0.06 each) and, with relaxation, are
  // also lifted 0.3 toward the upper sheet: within reach of it, so both full
  // moves are refused and both points move by their velocity alone. Each
  // one's guard had the other lifted, 0.57 away; their edge ends 0.48 long.
  // Only listing a point that fell back to its velocity covers that edge.
  Surface s = velogrow::testing::facing_sheets(0.45f, Params{}, 0.6f, 8);
  const auto n = static_cast<std::size_t>(s.num_points());
  const std::size_t i = 4 * 9 + 4, k = i + 1; // (4, 4) and (5, 4) of the lower sheet
  ASSERT_TRUE(s.has_edge(static_cast<int32_t>(i), static_cast<int32_t>(k)));
  std::vector<glm::vec3> disp(n, glm::vec3(0.0f)), vel(n, glm::vec3(0.0f));
  vel[i] = {0.06f, 0.0f, 0.0f};
  vel[k] = {-0.06f, 0.0f, 0.0f};
  disp[i] = vel[i] + glm::vec3(0.0f, 0.0f, 0.3f);
  disp[k] = vel[k] + glm::vec3(0.0f, 0.0f, 0.3f);
  const MoveResult r = move(s, disp, vel, 1);
  ASSERT_EQ(r.held, 0);
  ASSERT_EQ(r.moved_without_relaxation, 2);
  ASSERT_NEAR(glm::length(r.after[i] - r.after[k]), 0.48f, 1e-5f);
  int64_t out_of_range = 0;
  expect_scan_covers_every_edge_out_of_range(s, r, out_of_range);
  EXPECT_EQ(out_of_range, 1);
}

namespace {

// A flat hexagonal fan (centre 0, ring 1..6 at radius 1) and moves taking
// its ring twice around the centre: ring point k to 120 k degrees, the
// first lap at heights 0, 0, 0.5, the second at 0.5, 0.5, 0. Every
// triangle still faces up, and all points are linked, none ends within
// `floor` of another; but the triangles (0, 2, 3) and (0, 5, 6) cross.
struct FoldingFan {
  Surface s;
  std::vector<glm::vec3> disp;
};

FoldingFan folding_fan() {
  std::vector<glm::vec3> v{{0.0f, 0.0f, 0.0f}};
  std::vector<std::array<int32_t, 3>> f;
  for (int k = 0; k < 6; ++k) {
    const float a = static_cast<float>(k) * 3.14159265f / 3.0f;
    v.push_back({std::cos(a), std::sin(a), 0.0f});
    f.push_back({0, 1 + k, 1 + (k + 1) % 6});
  }
  FoldingFan ff{Surface::from_triangles(v, f, Params{}),
                std::vector<glm::vec3>(7, glm::vec3(0.0f))};
  const float heights[6] = {0.0f, 0.0f, 0.5f, 0.5f, 0.5f, 0.0f};
  for (int k = 0; k < 6; ++k) {
    const float a = static_cast<float>(k) * 2.0f * 3.14159265f / 3.0f;
    ff.disp[static_cast<std::size_t>(1 + k)] =
        glm::vec3(std::cos(a), std::sin(a), heights[k]) - v[static_cast<std::size_t>(1 + k)];
  }
  return ff;
}

std::size_t crossings_after(const Surface &s, const MoveResult &r) {
  return find_self_intersections(r.after, s.triangle_list()).size();
}

} // namespace

TEST(EvolutionControl, AFanAtRestIsNotFoldedThroughItselfByItsRing) {
  // The centre does not move, so it judges no move; its fan is looked at
  // where its ring goes, and the ring is held (ring point 1 stays put: 5).
  auto [s, disp] = folding_fan();
  ASSERT_EQ(s.triangle_list().size(), 6u);
  for (int threads : {1, 2}) {
    const MoveResult r = move(s, disp, disp, threads);
    EXPECT_EQ(crossings_after(s, r), 0u) << threads;
    EXPECT_EQ(r.held, 5) << threads;
  }
  // Unchecked, the same moves cross.
  EXPECT_EQ(
      find_self_intersections(std::vector<glm::vec3>(s.positions().begin(), s.positions().end()),
                              s.triangle_list())
          .size(),
      0u);
  std::vector<glm::vec3> moved(s.positions().begin(), s.positions().end());
  for (std::size_t k = 0; k < moved.size(); ++k)
    moved[k] += disp[k];
  EXPECT_GT(find_self_intersections(moved, s.triangle_list()).size(), 0u);
}

TEST(EvolutionControl, AMovingCentreDoesNotFoldItsFanThroughItself) {
  // The centre rises a little: its own guard finds the fold (where its ring
  // is going), holds it, and the fix-up then holds the five moving ring
  // points.
  auto [s, disp] = folding_fan();
  disp[0] = {0.0f, 0.0f, 0.01f};
  const MoveResult r = move(s, disp, disp, 1);
  EXPECT_EQ(crossings_after(s, r), 0u);
  EXPECT_EQ(r.held, 6);
}

TEST(EvolutionControl, NoMoveNextToAHeldPointPushesATriangleThroughAnother) {
  // A 24-point patch cut (a ball of 4 r_max) from a strained sphere of
  // `./dev stress` (seed 234731698, the start of step 20, velocities kept):
  // without the look at the patches around held and off-plan points, the
  // step's move (velocity and relaxation) pushes a triangle next to a held
  // point through one of a neighbouring fan (two triangles sharing no point;
  // two crossing pairs). The same result on one and two threads.
  std::vector<std::vector<glm::vec3>> results;
  for (int threads : {1, 2}) {
    Surface s = load_surface(VELOGROW_TEST_DATA "/strained_patch_before_move.vgt");
    ASSERT_EQ(s.num_points(), 24);
    auto crossings = [&] {
      return find_self_intersections(
                 std::vector<glm::vec3>(s.positions().begin(), s.positions().end()),
                 s.triangle_list())
          .size();
    };
    ASSERT_EQ(crossings(), 0u);
    Params p = s.params();
    p.threads = threads;
    s.set_params(p);
    const StepStats st = s.step(1);
    EXPECT_GT(st.held, 0) << threads;
    EXPECT_EQ(crossings(), 0u) << threads;
    results.emplace_back(s.positions().begin(), s.positions().end());
  }
  EXPECT_EQ(results[0], results[1]);
}
