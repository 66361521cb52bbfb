#include "velogrow/ops/velocity.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"
#include "velogrow/core/number_text.hpp"

namespace velogrow {

void inflate(Surface &s, float speed, const Mask &mask, Blend blend) {
  require_finite("speed", speed);
  check_mask(s, mask);
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (in_mask(mask, i))
      blend_velocity(s.velocities()[i], s.normals()[i], 1.0f, speed, blend);
}

void Falloff::validate() const {
  require_finite_point("falloff origin", origin);
  require_finite_point("falloff axis", axis);
  if (shape != Shape::none)
    require_positive("falloff radius", radius);
}

float Falloff::weight(const glm::vec3 &p) const {
  if (shape == Shape::none)
    return 1.0f;
  glm::vec3 e = p - origin;
  const float al = glm::length(axis);
  if (al > 0.0f) {
    const glm::vec3 a = axis / al;
    e -= glm::dot(e, a) * a;
  }
  const float d = glm::length(e);
  switch (shape) {
  case Shape::linear:
    return std::max(0.0f, 1.0f - d / radius);
  case Shape::smooth:
    return d < radius ? 0.5f * (1.0f + std::cos(static_cast<float>(M_PI) * d / radius)) : 0.0f;
  case Shape::gaussian:
    return std::exp(-d * d / (2.0f * radius * radius));
  case Shape::none:
    break;
  }
  return 1.0f;
}

Falloff::Shape falloff_from_string(const std::string &name) {
  if (name == "none")
    return Falloff::Shape::none;
  if (name == "linear")
    return Falloff::Shape::linear;
  if (name == "smooth")
    return Falloff::Shape::smooth;
  if (name == "gaussian")
    return Falloff::Shape::gaussian;
  throw InvalidInput("falloff must be 'none', 'linear', 'smooth' or 'gaussian', got '" + name +
                     "'");
}

void pull(Surface &s, const glm::vec3 &direction, float speed, const Falloff &falloff,
          const Mask &mask, Blend blend) {
  const glm::vec3 d = require_direction("direction", direction);
  require_finite("speed", speed);
  falloff.validate();
  check_mask(s, mask);
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (in_mask(mask, i))
      blend_velocity(s.velocities()[i], d, falloff.weight(s.positions()[i]), speed, blend);
}

void radial(Surface &s, const glm::vec3 &origin, const glm::vec3 &axis, float speed,
            const Falloff &falloff, const Mask &mask, Blend blend) {
  require_finite_point("origin", origin);
  const glm::vec3 a = require_direction("axis", axis);
  require_finite("speed", speed);
  falloff.validate();
  check_mask(s, mask);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    if (!in_mask(mask, i))
      continue;
    glm::vec3 e = s.positions()[i] - origin;
    e -= glm::dot(e, a) * a;
    const float l = glm::length(e);
    if (!(l > 1e-12f))
      continue;
    blend_velocity(s.velocities()[i], e / l, falloff.weight(s.positions()[i]), speed, blend);
  }
}

void erase_velocities(Surface &s, const Mask &mask) {
  check_mask(s, mask);
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (in_mask(mask, i))
      s.velocities()[i] = glm::vec3(0.0f);
}

namespace {
void require_color(const char *what, const glm::vec3 &c) {
  require_finite_point(what, c);
  for (int k = 0; k < 3; ++k)
    if (c[k] < 0.0f || c[k] > 1.0f)
      throw InvalidInput(std::string(what) + " components must be in [0, 1], got " +
                         std::to_string(c[k]));
}
} // namespace

void color_by_speed(Surface &s, float max_speed, const glm::vec3 &low, const glm::vec3 &high,
                    const Mask &mask) {
  require_finite("max_speed", max_speed);
  require_color("low", low);
  require_color("high", high);
  check_mask(s, mask);
  const auto &V = s.velocities();
  float vmax = max_speed;
  if (!(vmax > 0.0f)) {
    vmax = 0.0f;
    for (int32_t i = 0; i < s.num_points(); ++i)
      if (in_mask(mask, i))
        vmax = std::max(vmax, glm::length(V[i]));
  }
  for (int32_t i = 0; i < s.num_points(); ++i) {
    if (!in_mask(mask, i))
      continue;
    const float t = vmax > 0.0f ? std::clamp(glm::length(V[i]) / vmax, 0.0f, 1.0f) : 0.0f;
    s.colors()[i] = glm::clamp(low + t * (high - low), 0.0f, 1.0f);
  }
}

void paint_color(Surface &s, const glm::vec3 &color, const Mask &mask) {
  require_color("color", color);
  check_mask(s, mask);
  for (int32_t i = 0; i < s.num_points(); ++i)
    if (in_mask(mask, i))
      s.colors()[i] = color;
}

namespace {
double blended(double old, double value, Blend b) {
  switch (b) {
  case Blend::set:
    return value;
  case Blend::add:
    return old + value;
  case Blend::max:
    return std::max(old, value);
  case Blend::subtract_from_unit:
    return 1.0 - value;
  }
  return value;
}

// In double, so an int channel keeps every int32 exactly; the whole result
// is checked before anything is written (an add may overflow a float
// channel to inf, or leave an int channel's range).
template <class T>
void paint_into(Array<T> &ch, const std::string &name, int32_t n, float value, const Mask &mask,
                Blend b) {
  for (int32_t i = 0; i < n; ++i) {
    if (!in_mask(mask, i))
      continue;
    const double v = blended(static_cast<double>(ch[i]), value, b);
    if constexpr (std::is_same_v<T, float>) {
      if (!std::isfinite(static_cast<float>(v)))
        throw InvalidInput("paint_channel: float channel '" + name + "' at point " +
                           std::to_string(i) + " would become " + six_digits(v) +
                           ", beyond float32; nothing was painted");
    } else if (!(std::abs(std::round(v)) <= 2147483647.0)) {
      throw InvalidInput("paint_channel: int channel '" + name + "' at point " + std::to_string(i) +
                         " would become " + six_digits(v) + ", outside int32; nothing was painted");
    }
  }
  for (int32_t i = 0; i < n; ++i) {
    if (!in_mask(mask, i))
      continue;
    const double v = blended(static_cast<double>(ch[i]), value, b);
    if constexpr (std::is_same_v<T, float>)
      ch[i] = static_cast<float>(v);
    else
      ch[i] = static_cast<T>(std::lround(v));
  }
}
} // namespace

void paint_channel(Surface &s, const std::string &channel, float value, const Mask &mask,
                   Blend blend) {
  require_finite("value", value);
  check_mask(s, mask);
  if (auto it = s.int_channels().find(channel); it != s.int_channels().end())
    paint_into(it->second, channel, s.num_points(), value, mask, blend);
  else
    paint_into(s.float_channel(channel), channel, s.num_points(), value, mask, blend);
}

} // namespace velogrow
