#include "velogrow/ops/crater.hpp"

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"

namespace velogrow {

namespace {
constexpr float kPi = static_cast<float>(M_PI);

// Any unit vector perpendicular to n.
glm::vec3 perpendicular(const glm::vec3 &n) {
  const glm::vec3 a = std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
  return glm::normalize(glm::cross(n, a));
}

float outline_radius(const std::vector<float> &D, float a) {
  const auto S = static_cast<int32_t>(D.size());
  const float seg = 2.0f * kPi / static_cast<float>(S);
  float x = a / seg;
  auto i = static_cast<int32_t>(std::floor(x));
  const float u = x - static_cast<float>(i);
  i = ((i % S) + S) % S;
  const float d0 = D[static_cast<std::size_t>(i)];
  const float d1 = D[static_cast<std::size_t>((i + 1) % S)];
  // Eq. 5.2 as printed does not return D_i at a_i; read as a half-cosine
  // ease between consecutive inflection points, min(D_i, D_i+1) +
  // |D_i - D_i+1| (1 - cos(u pi + O(i))) / 2, which equals this.
  return d0 + (d1 - d0) * 0.5f * (1.0f - std::cos(u * kPi));
}
} // namespace

CraterResult crater(Surface &s, const Center &center, const CraterParams &p, const Mask &mask) {
  require_positive("radius", p.radius);
  if (!(p.radius_variation >= 0.0f && p.radius_variation < 100.0f))
    throw InvalidInput("radius_variation must be a percentage in [0, 100), got " +
                       std::to_string(p.radius_variation));
  if (p.base_segments < 1 || p.base_segments > kMaxCraterSegments)
    throw InvalidInput("base_segments must be in [1, " + std::to_string(kMaxCraterSegments) +
                       "], got " + std::to_string(p.base_segments));
  if (p.peaks < 0 || p.peaks > kMaxCraterPeaks)
    throw InvalidInput("peaks must be in [0, " + std::to_string(kMaxCraterPeaks) + "], got " +
                       std::to_string(p.peaks));
  require_finite("peak_height", p.peak_height);
  require_non_negative("peak_asymmetry", p.peak_asymmetry);
  require_positive("peak_radius", p.peak_radius);
  require_finite("depth", p.depth);
  check_mask(s, mask);
  const int32_t c = resolve_center(s, center);
  const glm::vec3 o = s.positions()[c];
  const glm::vec3 n = s.normals()[c];
  const glm::vec3 eu = perpendicular(n), ev = glm::cross(n, eu);

  Rng rng(p.seed);
  CraterResult r;
  const float var = p.radius * p.radius_variation / 100.0f;
  for (int32_t i = 0; i < p.base_segments; ++i)
    r.outline.push_back(static_cast<float>(rng.uniform(p.radius - var, p.radius + var)));
  struct Peak {
    glm::vec2 q;
    float dc;
  };
  std::vector<Peak> peaks;
  for (int32_t k = 0; k < p.peaks; ++k) {
    const auto a = static_cast<float>(rng.uniform(0.0, 2.0 * M_PI));
    const float dc = outline_radius(r.outline, a);
    const glm::vec2 q(dc * std::cos(a), dc * std::sin(a));
    peaks.push_back({q, dc});
    r.peak_centres.push_back(o + q.x * eu + q.y * ev);
  }

  const float reach = p.radius + var + p.peak_radius;
  const float rp = p.peak_radius, as = p.peak_asymmetry;
  for (int32_t i : surface_reach(s, c, reach, mask)) {
    const glm::vec3 e = s.positions()[i] - o;
    const glm::vec2 q(glm::dot(e, eu), glm::dot(e, ev));
    const float rho = glm::length(q);
    const float a = std::atan2(q.y, q.x);
    const float d = outline_radius(r.outline, a < 0.0f ? a + 2.0f * kPi : a);
    float w = 0.0f;
    if (rho < d)
      w = -p.depth * 0.5f * (1.0f + std::cos(kPi * rho / d));
    // Eq. 5.3 as printed, h cos(d_r pi / (r_p + s (d_r - (d_c - r_p)) / r_p)),
    // is not a bump when d_r is the distance to the crater's centre. Read as
    // a raised-cosine peak of the distance rho_k to the peak's centre, whose
    // half-width grows across the peak from r_p / (1 + s) on the inner edge
    // (x = 0, x = (d_r - (d_c - r_p)) / r_p as in the thesis) to r_p on the
    // outer edge (x = 2): steeper facing the centre, continuous, and zero
    // outside the peak's radius.
    float peak = 0.0f;
    for (const Peak &pk : peaks) {
      const float rk = glm::length(q - pk.q);
      if (rk >= rp)
        continue;
      const float x = std::clamp((rho - (pk.dc - rp)) / rp, 0.0f, 2.0f);
      const float half = rp * (1.0f + as * x / 2.0f) / (1.0f + as);
      if (rk < half)
        peak = std::max(peak, p.peak_height * 0.5f * (1.0f + std::cos(kPi * rk / half)));
    }
    w += peak;
    blend_velocity(s.velocities()[i], s.normals()[i], w, 1.0f, p.blend);
    r.points.push_back(i);
  }
  return r;
}

} // namespace velogrow
