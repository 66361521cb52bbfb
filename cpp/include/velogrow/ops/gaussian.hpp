#pragma once
// ScaledUnitaryGaussian(p, sigma, d) (thesis 5.1.2, steps 1-5): a bump-like
// velocity field along the normals, dropping off as a Gaussian of the
// distance from the centre, over the points reachable from it within d.
#include <cstdint>
#include <vector>

#include "velogrow/ops/support.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

struct GaussianParams {
  float sigma = 2.25f;   ///< standard deviation, > 0 (thesis figure 5.6)
  float distance = 8.0f; ///< reach d, >= 0: points closer than d, linked to p through such points
  float scale = 1.0f;    ///< speed at the centre; negative makes a dent
  Blend blend = Blend::set; ///< subtract_from_unit gives the pear's 1 - Gaussian
};

/// Assigns v_i = scale * n_i * exp(-|p - p_i|^2 / (2 sigma^2)) (blended) to
/// the reachable points inside the mask and returns them, centre first.
/// Throws InvalidInput for sigma <= 0, negative distance, NaN scale or a bad
/// centre.
std::vector<int32_t> scaled_unitary_gaussian(Surface &s, const Center &center,
                                             const GaussianParams &p = {}, const Mask &mask = {});

} // namespace velogrow
