#include "velogrow/ops/voronoi.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"

namespace velogrow {

namespace {
float dist2(const glm::vec3 &a, const glm::vec3 &b) {
  const glm::vec3 e = a - b;
  return glm::dot(e, e);
}
} // namespace

VoronoiResult voronoi_regions(const Surface &s, const VoronoiParams &p, const Mask &mask) {
  check_mask(s, mask);
  const int32_t n = s.num_points();
  std::vector<int32_t> pool;
  for (int32_t i = 0; i < n; ++i)
    if (in_mask(mask, i))
      pool.push_back(i);
  if (p.m < 1 || p.m > static_cast<int32_t>(pool.size()))
    throw InvalidInput("voronoi_regions: m = " + std::to_string(p.m) + " must be in [1, " +
                       std::to_string(pool.size()) + "] (the number of points it may label)");
  if (p.iterations < 1 || p.iterations > kMaxVoronoiIterations)
    throw InvalidInput("voronoi_regions: iterations = " + std::to_string(p.iterations) +
                       " must be in [1, " + std::to_string(kMaxVoronoiIterations) + "]");
  const auto &P = s.positions();
  const auto m = static_cast<std::size_t>(p.m);

  // Step 1: m distinct random points (partial Fisher-Yates).
  Rng rng(p.seed);
  std::vector<glm::vec3> centres(m);
  for (std::size_t j = 0; j < m; ++j) {
    const std::size_t k = j + static_cast<std::size_t>(rng.below(pool.size() - j));
    std::swap(pool[j], pool[k]);
    centres[j] = P[pool[j]];
  }

  VoronoiResult r;
  std::vector<int32_t> &label = r.labels;
  std::vector<int32_t> frontier, next;
  std::vector<std::pair<int32_t, int32_t>> claims;
  for (int32_t pass = 0; pass < p.iterations; ++pass) {
    // Step 2: clear.
    label.assign(static_cast<std::size_t>(n), 0);
    // Step 3: each region takes the free point nearest its centre.
    frontier.clear();
    for (std::size_t j = 0; j < m; ++j) {
      int32_t best = -1;
      float bd = std::numeric_limits<float>::infinity();
      for (int32_t i : pool) {
        if (label[i])
          continue;
        const float d = dist2(P[i], centres[j]);
        if (d < bd) {
          bd = d;
          best = i;
        }
      }
      label[best] = static_cast<int32_t>(j + 1);
      frontier.push_back(best);
    }
    // Steps 4-5: grow in rounds; a point reached by several regions in the
    // same round joins the one whose centre is nearest (the thesis leaves
    // the tie open).
    while (!frontier.empty()) {
      claims.clear();
      for (int32_t f : frontier)
        for (int32_t j : s.ring(f))
          if (!label[j] && in_mask(mask, j))
            claims.push_back({j, label[f]});
      std::sort(claims.begin(), claims.end());
      next.clear();
      for (std::size_t k = 0; k < claims.size();) {
        const int32_t i = claims[k].first;
        int32_t best = claims[k].second;
        float bd = dist2(P[i], centres[static_cast<std::size_t>(best - 1)]);
        for (; k < claims.size() && claims[k].first == i; ++k) {
          const float d = dist2(P[i], centres[static_cast<std::size_t>(claims[k].second - 1)]);
          if (d < bd) {
            bd = d;
            best = claims[k].second;
          }
        }
        label[i] = best;
        next.push_back(i);
      }
      frontier.swap(next);
    }
    for (int32_t i : pool)
      if (!label[i]) {
        std::size_t best = 0;
        for (std::size_t j = 1; j < m; ++j)
          if (dist2(P[i], centres[j]) < dist2(P[i], centres[best]))
            best = j;
        label[i] = static_cast<int32_t>(best + 1);
      }
    // Step 6: centroids (accumulated in double for large regions).
    std::vector<glm::dvec3> sum(m, glm::dvec3(0.0));
    std::vector<int64_t> count(m, 0);
    for (int32_t i : pool) {
      const auto j = static_cast<std::size_t>(label[i] - 1);
      sum[j] += glm::dvec3(P[i]);
      ++count[j];
    }
    double shift = 0.0;
    for (std::size_t j = 0; j < m; ++j) {
      const glm::vec3 c(sum[j] / static_cast<double>(count[j]));
      shift = std::max(shift, static_cast<double>(std::sqrt(dist2(c, centres[j]))));
      centres[j] = c;
    }
    r.shifts.push_back(shift);
    // No centre moved: every further pass would repeat this one exactly.
    if (shift == 0.0)
      break;
  }
  r.centroids = centres;
  r.center_points.assign(m, -1);
  std::vector<float> best(m, std::numeric_limits<float>::infinity());
  for (int32_t i : pool) {
    const auto j = static_cast<std::size_t>(label[i] - 1);
    const float d = dist2(P[i], centres[j]);
    if (d < best[j]) {
      best[j] = d;
      r.center_points[j] = i;
    }
  }
  r.border.assign(static_cast<std::size_t>(n), 0);
  for (int32_t i : pool)
    for (int32_t j : s.ring(i))
      if (label[j] != label[i]) {
        r.border[i] = 1;
        break;
      }
  return r;
}

VoronoiResult voronoi_regions(Surface &s, const VoronoiParams &p, const Mask &mask,
                              const std::string &channel, const std::string &border_channel) {
  if (border_channel == channel)
    throw InvalidInput("the region labels and their borders need two channels; both are '" +
                       channel + "'");
  VoronoiResult r = voronoi_regions(static_cast<const Surface &>(s), p, mask);
  auto &ch = s.int_channel(channel);
  std::copy(r.labels.begin(), r.labels.end(), ch.begin());
  if (!border_channel.empty()) {
    auto &b = s.int_channel(border_channel);
    for (int32_t i = 0; i < s.num_points(); ++i)
      b[i] = r.border[i];
  }
  return r;
}

} // namespace velogrow
