#include "velogrow/ops/crack.hpp"

#include <algorithm>
#include <cmath>
#include <queue>
#include <tuple>

#include "velogrow/core/errors.hpp"

namespace velogrow {

CrackResult crack(Surface &s, const Center &center, const CrackParams &p, const Mask &mask) {
  if (!(p.threshold >= 0.0f && p.threshold <= 1.0f))
    throw InvalidInput("crack: threshold must be in [0, 1], got " + std::to_string(p.threshold));
  require_positive("radius", p.radius);
  if (p.max_width < 0 || p.max_width > 1000)
    throw InvalidInput("crack: max_width must be in [0, 1000], got " + std::to_string(p.max_width));
  require_finite("speed", p.speed);
  check_mask(s, mask);
  const int32_t seed_pt = resolve_center(s, center);
  const std::size_t n = static_cast<std::size_t>(s.num_points());

  // Stage 1: weights on the edges of the area, drawn in point/ring order.
  std::vector<int32_t> area = surface_reach(s, seed_pt, p.radius, mask);
  std::sort(area.begin(), area.end());
  std::vector<uint8_t> in_area(n, 0);
  for (int32_t i : area)
    in_area[i] = 1;
  std::vector<float> weight(n * kMaxValence, -1.0f);
  Rng rng(p.seed);
  for (int32_t i : area) {
    const auto ring = s.ring(i);
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const int32_t j = ring[k];
      if (j < i || !in_area[j])
        continue;
      const auto w = static_cast<float>(rng.uniform());
      weight[static_cast<std::size_t>(i) * kMaxValence + k] = w;
      weight[static_cast<std::size_t>(j) * kMaxValence +
             static_cast<std::size_t>(s.find_in_ring(j, i))] = w;
    }
  }

  // Stage 2: the tree, heaviest valid edge first.
  std::vector<int32_t> parent(n, -2);
  std::vector<int32_t> order;
  using Item = std::tuple<float, int32_t, int32_t>; // weight, to, from
  std::priority_queue<Item> q;
  auto push_edges = [&](int32_t i) {
    const auto ring = s.ring(i);
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const float w = weight[static_cast<std::size_t>(i) * kMaxValence + k];
      if (w > p.threshold && parent[ring[k]] == -2)
        q.push({w, ring[k], i});
    }
  };
  parent[seed_pt] = -1;
  order.push_back(seed_pt);
  push_edges(seed_pt);
  while (!q.empty()) {
    const auto [w, to, from] = q.top();
    q.pop();
    if (parent[to] != -2)
      continue;
    parent[to] = from;
    order.push_back(to);
    push_edges(to);
  }

  // Stage 3: refinement. The thesis discards the shallower branch at each
  // bifurcation; read as keeping only the deepest child at every node, and
  // the two deepest at the seed, so the crack is one path running both ways
  // through the seed.
  std::vector<int32_t> height(n, 0), best(n, -1), second(n, -1);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    const int32_t v = *it, u = parent[v];
    if (u < 0)
      continue;
    height[u] = std::max(height[u], height[v] + 1);
    auto deeper = [&](int32_t a, int32_t b) {
      return b < 0 || height[a] > height[b] || (height[a] == height[b] && a < b);
    };
    if (deeper(v, best[u])) {
      second[u] = best[u];
      best[u] = v;
    } else if (deeper(v, second[u])) {
      second[u] = v;
    }
  }
  CrackResult r;
  r.tree_points = static_cast<int32_t>(order.size());
  std::vector<int32_t> a, b;
  for (int32_t v = best[seed_pt]; v >= 0; v = best[v])
    a.push_back(v);
  for (int32_t v = second[seed_pt]; v >= 0; v = best[v])
    b.push_back(v);
  r.path.assign(a.rbegin(), a.rend());
  r.path.push_back(seed_pt);
  r.path.insert(r.path.end(), b.begin(), b.end());

  // Stage 4: widening. Width falls linearly from max_width at the path's
  // middle to 0 at its ends; dilation spreads it one ring per unit.
  r.width.assign(n, -1);
  const auto len = static_cast<double>(r.path.size());
  const double mid = (len - 1.0) / 2.0;
  std::vector<std::vector<int32_t>> bucket(static_cast<std::size_t>(p.max_width) + 1);
  for (std::size_t k = 0; k < r.path.size(); ++k) {
    const double t = mid > 0.0 ? std::abs(static_cast<double>(k) - mid) / (mid + 1.0) : 0.0;
    const auto w = static_cast<int32_t>(std::lround(p.max_width * (1.0 - t)));
    const int32_t v = r.path[k];
    if (w > r.width[v]) {
      r.width[v] = w;
      bucket[static_cast<std::size_t>(w)].push_back(v);
    }
  }
  for (int32_t w = p.max_width; w > 0; --w)
    for (std::size_t k = 0; k < bucket[static_cast<std::size_t>(w)].size(); ++k) {
      const int32_t v = bucket[static_cast<std::size_t>(w)][k];
      if (r.width[v] != w)
        continue;
      for (int32_t j : s.ring(v))
        if (in_mask(mask, j) && r.width[j] < w - 1) {
          r.width[j] = w - 1;
          bucket[static_cast<std::size_t>(w - 1)].push_back(j);
        }
    }
  r.selected.assign(n, 0);
  const float denom = static_cast<float>(p.max_width + 1);
  for (std::size_t i = 0; i < n; ++i) {
    if (r.width[i] < 0)
      continue;
    r.selected[i] = 1;
    const float w = static_cast<float>(r.width[i] + 1) / denom;
    blend_velocity(s.velocities()[i], -s.normals()[i], w, p.speed, p.blend);
  }
  return r;
}

} // namespace velogrow
