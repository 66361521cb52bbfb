#include "velogrow/sim/growth_limit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/geometric.hpp>

#include "velogrow/core/number_text.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

void validate(const StepLimits &limits) {
  if (limits.max_points < 1 || limits.max_points > kMaxPoints)
    throw InvalidInput("max_points must be between 1 and " + std::to_string(kMaxPoints) + ", got " +
                       std::to_string(limits.max_points));
}

double growth_bound(int64_t n, double travel, double r_max) {
  const double f = 1.0 + 2.0 * travel / r_max;
  return 4.0 * static_cast<double>(n) * f * f;
}

double area_growth(const Surface &s, double dt, Workers workers) {
  const auto &P = s.positions();
  const auto &V = s.velocities();
  const auto h = static_cast<float>(dt);
  // Each point takes its fan's vector area (the length of the sum of its
  // triangles' area vectors: one square root per fan, and on a smooth
  // surface within a percent of the sum of their areas). Every triangle is
  // in three fans; the ratio does not mind. The per-point values are added
  // in point order, so the total is the same on any thread count.
  const int32_t n = s.num_points();
  std::vector<glm::vec2> fan(static_cast<std::size_t>(n));
  parallel_for(n, workers, [&](int64_t b, int64_t e, int) {
    for (auto i = static_cast<int32_t>(b); i < static_cast<int32_t>(e); ++i) {
      const auto r = s.ring(i);
      const auto v = r.size();
      const std::size_t faces = s.is_boundary(i) ? (v == 0 ? 0 : v - 1) : v;
      const glm::vec3 p = P[i], q = p + h * V[i];
      glm::vec3 sb(0.0f), sa(0.0f);
      if (faces > 0) {
        glm::vec3 ea = P[r[0]] - p, fa = P[r[0]] + h * V[r[0]] - q;
        for (std::size_t k = 0; k < faces; ++k) {
          const int32_t c = r[k + 1 == v ? 0 : k + 1];
          const glm::vec3 ec = P[c] - p, fc = P[c] + h * V[c] - q;
          sb += glm::cross(ea, ec);
          sa += glm::cross(fa, fc);
          ea = ec;
          fa = fc;
        }
      }
      fan[static_cast<std::size_t>(i)] = {glm::length(sb), glm::length(sa)};
    }
  });
  double before = 0.0, after = 0.0;
  for (const glm::vec2 &f : fan) {
    before += f.x;
    after += f.y;
  }
  if (!(before > 0.0) || !std::isfinite(after))
    return after > before ? std::numeric_limits<double>::infinity() : 1.0;
  return after / before;
}

void check_long_edges_fit(const Surface &s, const std::vector<std::vector<double>> &long_edges,
                          double area_ratio, int64_t max_points) {
  const double rmax = s.params().r_max;
  double needed = static_cast<double>(s.num_points());
  double longest = 0.0;
  for (const auto &part : long_edges)
    for (double l : part) {
      // Splitting an edge of length l to r_max refines its two triangles
      // about (l / r_max)^2 times.
      needed += (l / rmax) * (l / rmax);
      longest = std::max(longest, l);
    }
  needed *= area_ratio;
  if (!(needed <= static_cast<double>(max_points)))
    throw PointLimitExceeded("the surface has an edge of length " + short_number(longest) + ", " +
                             short_number(longest / rmax) +
                             " x r_max; resampling it would need about " + short_number(needed) +
                             " points (max_points " + std::to_string(max_points) +
                             "). Its positions do not fit its parameters: raise r_max or fix the "
                             "positions");
}

void refuse_growth(int64_t n, double estimate, double travel, int64_t max_points) {
  if (n > max_points)
    throw PointLimitExceeded("the surface has " + std::to_string(n) +
                             " points, more than max_points (" + std::to_string(max_points) +
                             "); raise max_points to step it");
  throw PointLimitExceeded("this step moves points up to " + short_number(travel) +
                           " and would grow the surface from " + std::to_string(n) + " to about " +
                           short_number(estimate) + " points, more than max_points (" +
                           std::to_string(max_points) +
                           "); lower dt or the velocities, or raise max_points");
}

} // namespace velogrow
