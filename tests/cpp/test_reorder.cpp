// The Morton re-sort: the order is the sort of (code, index) pairs, and
// permuting keeps the surface (geometry, attributes, channels, topology)
// whatever the thread count.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "velogrow/sim/morton.hpp"
#include "velogrow/sim/reorder.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

namespace {

// Independent reference: std::floor codes, std::sort of the pairs.
std::vector<int32_t> reference_order(const Surface &s, float cell) {
  std::vector<std::pair<uint64_t, int32_t>> keys;
  constexpr int64_t off = int64_t{1} << 20;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 p = s.positions()[i];
    auto c = [&](float v) {
      return static_cast<uint64_t>(static_cast<int64_t>(std::floor(v * (1.0f / cell))) + off);
    };
    keys.push_back(
        {morton_spread3(c(p.x)) | morton_spread3(c(p.y)) << 1 | morton_spread3(c(p.z)) << 2, i});
  }
  std::sort(keys.begin(), keys.end());
  std::vector<int32_t> order;
  for (const auto &k : keys)
    order.push_back(k.second);
  return order;
}

} // namespace

TEST(Reorder, OrderIsTheSortOfCodeAndIndex) {
  Surface s = make_sphere(12.0f, Params{});
  std::mt19937 rng(5);
  // Positions anywhere (negative, far apart, repeated) -- the order only
  // reads positions. Repeats tie and keep index order.
  for (float extent : {3.0f, 300.0f, 40000.0f}) {
    std::uniform_real_distribution<float> u(-extent, extent);
    for (int32_t i = 0; i < s.num_points(); ++i)
      s.positions()[i] = i % 7 == 3 ? s.positions()[i - 1] : glm::vec3(u(rng), u(rng), u(rng));
    for (float cell : {0.5f, 1.0f, 7.0f}) {
      const auto order = morton_order(s, cell);
      ASSERT_EQ(order, reference_order(s, cell)) << "extent " << extent << " cell " << cell;
    }
  }
}

TEST(Reorder, PermutingKeepsTheSurfaceForAnyThreadCount) {
  Params prm;
  Surface base = make_sphere(9.0f, prm);
  auto &label = base.int_channel("label");
  auto &weight = base.float_channel("weight");
  for (int32_t i = 0; i < base.num_points(); ++i) {
    label[static_cast<std::size_t>(i)] = i % 5;
    weight[static_cast<std::size_t>(i)] = 0.25f * static_cast<float>(i % 3);
    base.velocities()[i] = glm::vec3(0.0f, 0.0f, static_cast<float>(i));
  }
  // A point's identity, by its attributes; its ring, by its neighbours'.
  auto describe = [](const Surface &s) {
    std::map<std::tuple<float, float, float>, std::pair<std::vector<float>, std::set<float>>> d;
    for (int32_t i = 0; i < s.num_points(); ++i) {
      const glm::vec3 p = s.positions()[i];
      std::set<float> ring;
      for (int32_t j : s.ring(i))
        ring.insert(s.velocities()[j].z); // each point's velocity is unique
      d[{p.x, p.y, p.z}] = {{s.velocities()[i].z, s.normals()[i].x,
                             static_cast<float>(s.int_channels().at("label")[i]),
                             s.float_channels().at("weight")[i]},
                            ring};
    }
    return d;
  };
  const auto before = describe(base);
  std::vector<Surface> results;
  for (int threads : {1, 2}) {
    Surface s = base;
    auto p = s.params();
    p.threads = threads;
    s.set_params(p);
    // Scramble first, so the re-sort has work to do.
    std::vector<int32_t> order(static_cast<std::size_t>(s.num_points()));
    for (std::size_t k = 0; k < order.size(); ++k)
      order[k] = static_cast<int32_t>((k * 7919) % order.size());
    s.permute(order);
    morton_reorder(s, 1.0f);
    EXPECT_EQ(describe(s), before) << threads << " threads";
    const CheckReport report = measure(s);
    EXPECT_TRUE(report.ok) << report.problem;
    EXPECT_EQ(s.appended_since_reorder(), 0);
    results.push_back(std::move(s));
  }
  const auto &a = results[0], &b = results[1];
  ASSERT_EQ(a.num_points(), b.num_points());
  for (int32_t i = 0; i < a.num_points(); ++i) {
    ASSERT_EQ(a.positions()[i], b.positions()[i]);
    ASSERT_TRUE(std::equal(a.ring(i).begin(), a.ring(i).end(), b.ring(i).begin(), b.ring(i).end()));
  }
}
