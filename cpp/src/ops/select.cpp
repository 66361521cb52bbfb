#include "velogrow/ops/select.hpp"

#include <cmath>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"

namespace velogrow {

namespace {
Mask empty_selection(const Surface &s) {
  return Mask(static_cast<std::size_t>(s.num_points()), 0);
}
} // namespace

Mask select_plane_radius(const Surface &s, const Center &center, const PlaneRadiusSelection &p,
                         const Mask &within) {
  require_non_negative("radius", p.radius);
  if (!(p.depth >= 0.0f))
    throw InvalidInput("depth must be >= 0 (or infinite), got " + std::to_string(p.depth));
  check_mask(s, within);
  const int32_t c = resolve_center(s, center);
  const auto &P = s.positions();
  const glm::vec3 o = P[c], n = s.normals()[c];
  Mask out = empty_selection(s);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    if (!in_mask(within, i))
      continue;
    const glm::vec3 e = P[i] - o;
    const float h = glm::dot(e, n);
    const glm::vec3 t = e - h * n;
    out[i] = glm::dot(t, t) <= p.radius * p.radius && std::abs(h) <= p.depth;
  }
  return out;
}

Mask select_reach(const Surface &s, const Center &center, float distance, const Mask &within) {
  require_non_negative("distance", distance);
  check_mask(s, within);
  const int32_t c = resolve_center(s, center);
  Mask out = empty_selection(s);
  for (int32_t i : surface_reach(s, c, distance, within))
    out[i] = 1;
  return out;
}

Mask select_half_space(const Surface &s, const glm::vec3 &origin, const glm::vec3 &normal,
                       const Mask &within) {
  require_finite_point("origin", origin);
  const glm::vec3 n = require_direction("normal", normal);
  check_mask(s, within);
  Mask out = empty_selection(s);
  for (int32_t i = 0; i < s.num_points(); ++i)
    out[i] = in_mask(within, i) && glm::dot(s.positions()[i] - origin, n) >= 0.0f;
  return out;
}

Mask select_height_band(const Surface &s, float low, float high, const glm::vec3 &axis,
                        const Mask &within) {
  if (std::isnan(low) || std::isnan(high) || low > high)
    throw InvalidInput("height band needs low <= high, got [" + std::to_string(low) + ", " +
                       std::to_string(high) + "]");
  const glm::vec3 a = require_direction("axis", axis);
  check_mask(s, within);
  Mask out = empty_selection(s);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const float h = glm::dot(s.positions()[i], a);
    out[i] = in_mask(within, i) && h >= low && h <= high;
  }
  return out;
}

Mask select_label(const Surface &s, const std::string &channel, int32_t label, const Mask &within) {
  const auto it = s.int_channels().find(channel);
  if (it == s.int_channels().end())
    throw InvalidInput("select_label: no int channel named '" + channel + "'");
  check_mask(s, within);
  Mask out = empty_selection(s);
  for (int32_t i = 0; i < s.num_points(); ++i)
    out[i] = in_mask(within, i) && it->second[i] == label;
  return out;
}

Mask select_weight(const Surface &s, const std::string &channel, float low, float high,
                   const Mask &within) {
  if (std::isnan(low) || std::isnan(high) || low > high)
    throw InvalidInput("select_weight needs low <= high, got [" + std::to_string(low) + ", " +
                       std::to_string(high) + "]");
  check_mask(s, within);
  Mask out = empty_selection(s);
  if (const auto f = s.float_channels().find(channel); f != s.float_channels().end()) {
    for (int32_t i = 0; i < s.num_points(); ++i)
      out[i] = in_mask(within, i) && f->second[i] >= low && f->second[i] <= high;
    return out;
  }
  if (const auto c = s.int_channels().find(channel); c != s.int_channels().end()) {
    for (int32_t i = 0; i < s.num_points(); ++i) {
      const auto v = static_cast<float>(c->second[i]);
      out[i] = in_mask(within, i) && v >= low && v <= high;
    }
    return out;
  }
  throw InvalidInput("select_weight: no channel named '" + channel + "'");
}

void write_mask(Surface &s, const std::string &channel, const Mask &mask) {
  check_mask(s, mask);
  auto &ch = s.int_channel(channel);
  for (int32_t i = 0; i < s.num_points(); ++i)
    ch[i] = in_mask(mask, i) ? 1 : 0;
}

Mask mask_from_channel(const Surface &s, const std::string &channel) {
  Mask out = empty_selection(s);
  if (const auto f = s.float_channels().find(channel); f != s.float_channels().end()) {
    for (int32_t i = 0; i < s.num_points(); ++i)
      out[i] = f->second[i] > 0.5f;
    return out;
  }
  if (const auto c = s.int_channels().find(channel); c != s.int_channels().end()) {
    for (int32_t i = 0; i < s.num_points(); ++i)
      out[i] = c->second[i] != 0;
    return out;
  }
  throw InvalidInput("no channel named '" + channel + "' to use as a mask");
}

} // namespace velogrow
