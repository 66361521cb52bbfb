#pragma once
// Shared vocabulary of the deformation operators (thesis 5.1): masks, blend
// modes, centres given as an index or a position, a portable seeded random
// source, and the surface-reach flood fill of figure 5.5.
#include <cstdint>
#include <random>
#include <string>
#include <variant>
#include <vector>

#include <glm/vec3.hpp>

#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Which points an operator may touch: empty means every point, otherwise one
/// flag per point (non-zero = selected).
using Mask = std::vector<uint8_t>;

/// How an operator's velocity (intensity w along direction d, times its
/// scale) combines with the point's current velocity v.
enum class Blend {
  set,               ///< v = scale * w * d
  add,               ///< v += scale * w * d
  max,               ///< v = scale * w * d where that is faster than v
  subtract_from_unit ///< v = scale * (1 - w) * d (the pear's 1 - Gaussian, thesis 7.1.2)
};

/// Parses "set", "add", "max", "subtract_from_unit"; throws InvalidInput.
Blend blend_from_string(const std::string &name);

/// Applies one blended velocity to v (see Blend).
void blend_velocity(glm::vec3 &v, const glm::vec3 &dir, float w, float scale, Blend mode);

/// A centre: a point index, or a position snapped to the nearest point.
using Center = std::variant<int32_t, glm::vec3>;

/// The point index of a centre. Throws InvalidInput for an index out of
/// range, a non-finite position or an empty surface.
int32_t resolve_center(const Surface &s, const Center &c);

/// Throws InvalidInput unless the mask is empty or has one flag per point.
void check_mask(const Surface &s, const Mask &mask);
inline bool in_mask(const Mask &mask, int32_t i) {
  return mask.empty() || mask[i] != 0;
}

/// Throws InvalidInput naming `what` unless v is finite (and > 0 / >= 0).
void require_finite(const char *what, double v);
void require_positive(const char *what, double v);
void require_non_negative(const char *what, double v);
/// Throws InvalidInput unless the vector is finite and not zero; returns it
/// normalized.
glm::vec3 require_direction(const char *what, const glm::vec3 &v);
void require_finite_point(const char *what, const glm::vec3 &v);

/// Points reachable from `start` through edges whose every point lies within
/// Euclidean distance `distance` of the start (thesis figure 5.5) and inside
/// the mask. Returned in visiting order, start first.
std::vector<int32_t> surface_reach(const Surface &s, int32_t start, float distance,
                                   const Mask &mask = {});

/// A seeded random source with the same results on every standard library:
/// std::mt19937_64 (fully specified) with hand-written distributions.
class Rng {
public:
  explicit Rng(uint64_t seed) : gen_(seed) {}
  /// Uniform in [0, 1) from the top 53 bits.
  double uniform() { return static_cast<double>(gen_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n), n > 0 (rejection sampling, no modulo bias).
  uint64_t below(uint64_t n);

private:
  std::mt19937_64 gen_;
};

/// A sub-seed for the k-th independent random stream of an operator.
uint64_t derive_seed(uint64_t seed, uint64_t k);

} // namespace velogrow
