#include "velogrow/sim/growth_limit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <glm/geometric.hpp>

#include "velogrow/surface/surface.hpp"

namespace velogrow {

namespace {
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}
} // namespace

void validate(const StepLimits &limits) {
  if (limits.max_points < 1 || limits.max_points > kMaxPoints)
    throw InvalidInput("max_points must be between 1 and " + std::to_string(kMaxPoints) + ", got " +
                       std::to_string(limits.max_points));
}

double growth_bound(int64_t n, double travel, double r_max) {
  const double f = 1.0 + 2.0 * travel / r_max;
  return 4.0 * static_cast<double>(n) * f * f;
}

double area_growth(const Surface &s, double dt) {
  const auto &P = s.positions();
  const auto &V = s.velocities();
  // In double, one pass in point order: the same sums on any thread count.
  double before = 0.0, after = 0.0;
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const auto r = s.ring(i);
    const auto v = r.size();
    const std::size_t faces = s.is_boundary(i) ? (v == 0 ? 0 : v - 1) : v;
    const glm::dvec3 p(P[i]);
    const glm::dvec3 q = p + dt * glm::dvec3(V[i]);
    for (std::size_t k = 0; k < faces; ++k) {
      const int32_t a = r[k], b = r[k + 1 == v ? 0 : k + 1];
      if (a < i || b < i) // each triangle once, at its first corner
        continue;
      before += glm::length(glm::cross(glm::dvec3(P[a]) - p, glm::dvec3(P[b]) - p));
      const glm::dvec3 qa = glm::dvec3(P[a]) + dt * glm::dvec3(V[a]);
      const glm::dvec3 qb = glm::dvec3(P[b]) + dt * glm::dvec3(V[b]);
      after += glm::length(glm::cross(qa - q, qb - q));
    }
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
    throw PointLimitExceeded("the surface has an edge of length " + num(longest) + ", " +
                             num(longest / rmax) + " x r_max; resampling it would need about " +
                             num(needed) + " points (max_points " + std::to_string(max_points) +
                             "). Its positions do not fit its parameters: raise r_max or fix the "
                             "positions");
}

void refuse_growth(int64_t n, double estimate, double travel, int64_t max_points) {
  throw PointLimitExceeded(
      "this step moves points up to " + num(travel) + " and would grow the surface from " +
      std::to_string(n) + " to about " + num(estimate) + " points, more than max_points (" +
      std::to_string(max_points) + "); lower dt or the velocities, or raise max_points");
}

} // namespace velogrow
