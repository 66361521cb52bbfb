#pragma once
// Selection operators (thesis 5.1.1): each returns a Mask (one flag per
// point) and may be restricted by an input mask (points outside it are never
// selected). Compose them as sets (and / or / not) in the caller; write one to
// an int channel to keep it through resampling (spawned points take the
// larger value, so a selected region grows with the surface).
#include <cstdint>
#include <limits>
#include <string>

#include <glm/vec3.hpp>

#include "velogrow/ops/support.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Thesis figure 5.2: points whose projection onto the tangent plane of the
/// centre point (its position and normal) lies within `radius` of it.
struct PlaneRadiusSelection {
  float radius = 1.5f; ///< in the tangent plane; >= 0
  /// Largest distance from that plane (infinite, as in the thesis: on a
  /// closed surface the far side projects inside too; set it to exclude it).
  float depth = std::numeric_limits<float>::infinity();
};
/// Throws InvalidInput for a negative/NaN radius or depth or a bad centre.
Mask select_plane_radius(const Surface &s, const Center &center, const PlaneRadiusSelection &p,
                         const Mask &within = {});

/// Thesis figure 5.5: points within Euclidean `distance` of the centre that
/// are reachable from it through edges whose points all lie within it.
Mask select_reach(const Surface &s, const Center &center, float distance, const Mask &within = {});

/// Points on the positive side of the plane through `origin` with `normal`:
/// dot(p - origin, normal) >= 0. Throws InvalidInput for a zero normal.
Mask select_half_space(const Surface &s, const glm::vec3 &origin, const glm::vec3 &normal,
                       const Mask &within = {});

/// Points whose height along `axis` (dot(p, unit axis)) lies in [low, high].
Mask select_height_band(const Surface &s, float low, float high,
                        const glm::vec3 &axis = {0.0f, 0.0f, 1.0f}, const Mask &within = {});

/// Points whose int channel equals `label`. Throws InvalidInput if the
/// channel does not exist (or is a float channel).
Mask select_label(const Surface &s, const std::string &channel, int32_t label,
                  const Mask &within = {});

/// Points whose channel value (float or int) lies in [low, high].
Mask select_weight(const Surface &s, const std::string &channel, float low,
                   float high = std::numeric_limits<float>::infinity(), const Mask &within = {});

/// Writes a mask to an int channel (1 selected, 0 not), creating it.
void write_mask(Surface &s, const std::string &channel, const Mask &mask);

/// A mask from a channel: int channel != 0, or float channel > 0.5.
/// Throws InvalidInput if it does not exist.
Mask mask_from_channel(const Surface &s, const std::string &channel);

} // namespace velogrow
