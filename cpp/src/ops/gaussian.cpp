#include "velogrow/ops/gaussian.hpp"

#include <cmath>

#include <glm/geometric.hpp>

namespace velogrow {

std::vector<int32_t> scaled_unitary_gaussian(Surface &s, const Center &center,
                                             const GaussianParams &p, const Mask &mask) {
  require_positive("sigma", p.sigma);
  require_non_negative("distance", p.distance);
  require_finite("scale", p.scale);
  check_mask(s, mask);
  const int32_t c = resolve_center(s, center);
  // Step 4 reads "points linked to point p"; taken as linked to the point
  // being processed (p_p), otherwise only p's ring would ever be reached
  // and the figure 5.5 reach would be meaningless. The drop-off is step 3's
  // exp(-dist^2 / (2 sigma^2)) (the prose gives exp(-dist^2 / sigma^2)).
  std::vector<int32_t> pts = surface_reach(s, c, p.distance, mask);
  const glm::vec3 o = s.positions()[c];
  const float two_s2 = 2.0f * p.sigma * p.sigma;
  for (int32_t i : pts) {
    const glm::vec3 e = s.positions()[i] - o;
    const float w = std::exp(-glm::dot(e, e) / two_s2);
    blend_velocity(s.velocities()[i], s.normals()[i], w, p.scale, p.blend);
  }
  return pts;
}

} // namespace velogrow
