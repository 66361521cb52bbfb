#include "velogrow/ops/roughen.hpp"

#include <cmath>
#include <limits>
#include <queue>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/ops/voronoi.hpp"

namespace velogrow {

namespace {
// Multi-source Dijkstra over edges joining points of the same region.
std::vector<float> region_distance(const Surface &s, const std::vector<int32_t> &label,
                                   const std::vector<int32_t> &sources) {
  std::vector<float> d(label.size(), std::numeric_limits<float>::infinity());
  using Item = std::pair<float, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> q;
  for (int32_t i : sources) {
    d[i] = 0.0f;
    q.push({0.0f, i});
  }
  const auto &P = s.positions();
  while (!q.empty()) {
    const auto [di, i] = q.top();
    q.pop();
    if (di > d[i])
      continue;
    for (int32_t j : s.ring(i)) {
      if (label[j] != label[i])
        continue;
      const float nd = di + glm::length(P[j] - P[i]);
      if (nd < d[j]) {
        d[j] = nd;
        q.push({nd, j});
      }
    }
  }
  return d;
}
} // namespace

RoughenResult roughen(Surface &s, const RoughenParams &p, const Mask &mask) {
  if (p.regions < 1)
    throw InvalidInput("roughen: regions must be >= 1, got " + std::to_string(p.regions));
  if (p.multiplier < 1)
    throw InvalidInput("roughen: multiplier must be >= 1, got " + std::to_string(p.multiplier));
  if (p.octaves < 1 || p.octaves > 8)
    throw InvalidInput("roughen: octaves must be in [1, 8], got " + std::to_string(p.octaves));
  if (p.iterations < 1 || p.iterations > kMaxVoronoiIterations)
    throw InvalidInput("roughen: iterations must be in [1, " +
                       std::to_string(kMaxVoronoiIterations) + "], got " +
                       std::to_string(p.iterations));
  require_finite("height", p.height);
  check_mask(s, mask);
  int64_t pool = 0;
  for (int32_t i = 0; i < s.num_points(); ++i)
    pool += in_mask(mask, i) ? 1 : 0;
  int64_t need = p.regions;
  for (int32_t k = 1; k < p.octaves; ++k)
    need *= p.multiplier;
  if (need > pool)
    throw InvalidInput("roughen: the last octave needs " + std::to_string(need) +
                       " regions but only " + std::to_string(pool) +
                       " points may be labelled; lower regions, multiplier or octaves");

  const std::size_t n = static_cast<std::size_t>(s.num_points());
  RoughenResult r;
  std::vector<float> total(n, 0.0f);
  int32_t m = p.regions;
  float h = p.height;
  for (int32_t k = 0; k < p.octaves; ++k) {
    VoronoiParams vp;
    vp.m = m;
    vp.iterations = p.iterations;
    vp.seed = derive_seed(p.seed, static_cast<uint64_t>(k));
    const VoronoiResult vr = voronoi_regions(static_cast<const Surface &>(s), vp, mask);
    std::vector<int32_t> border;
    for (std::size_t i = 0; i < n; ++i)
      if (vr.border[i])
        border.push_back(static_cast<int32_t>(i));
    std::vector<int32_t> centres;
    for (int32_t c : vr.center_points)
      if (c >= 0)
        centres.push_back(c);
    const auto dc = region_distance(s, vr.labels, centres);
    const auto db = region_distance(s, vr.labels, border);
    std::vector<float> oct(n, 0.0f);
    for (std::size_t i = 0; i < n; ++i) {
      if (!vr.labels[i])
        continue;
      // Eq. 5.4's d_b, the centroid-to-border distance in the point's
      // direction, is taken along the surface as d_p + (distance to the
      // border), so d_p / d_b runs from 0 at the centre to 1 on the border
      // for any region shape. A region without a border (m = 1 on a closed
      // surface) is one bump over its whole extent.
      float t = 0.0f;
      if (std::isfinite(db[i]) && std::isfinite(dc[i]))
        t = dc[i] + db[i] > 0.0f ? dc[i] / (dc[i] + db[i]) : 1.0f;
      oct[i] = h * (0.5f * std::cos(t * static_cast<float>(M_PI)) + 0.5f);
      total[i] += oct[i];
    }
    r.octaves.push_back(std::move(oct));
    r.labels.push_back(vr.labels);
    m *= p.multiplier;
    h /= static_cast<float>(p.multiplier);
  }
  for (std::size_t i = 0; i < n; ++i)
    if (in_mask(mask, static_cast<int32_t>(i)))
      blend_velocity(s.velocities()[i], s.normals()[i], total[i], 1.0f, p.blend);
  return r;
}

} // namespace velogrow
