#include "velogrow/ops/support.hpp"

#include <cmath>
#include <limits>
#include <sstream>

#include <glm/geometric.hpp>

#include "velogrow/core/errors.hpp"

namespace velogrow {

Blend blend_from_string(const std::string &name) {
  if (name == "set")
    return Blend::set;
  if (name == "add")
    return Blend::add;
  if (name == "max")
    return Blend::max;
  if (name == "subtract_from_unit" || name == "subtract")
    return Blend::subtract_from_unit;
  throw InvalidInput("blend must be 'set', 'add', 'max' or 'subtract_from_unit', got '" + name +
                     "'");
}

void blend_velocity(glm::vec3 &v, const glm::vec3 &dir, float w, float scale, Blend mode) {
  switch (mode) {
  case Blend::set:
    v = scale * w * dir;
    break;
  case Blend::add:
    v += scale * w * dir;
    break;
  case Blend::max: {
    const glm::vec3 u = scale * w * dir;
    if (glm::dot(u, u) > glm::dot(v, v))
      v = u;
    break;
  }
  case Blend::subtract_from_unit:
    v = scale * (1.0f - w) * dir;
    break;
  }
}

int32_t resolve_center(const Surface &s, const Center &c) {
  if (s.num_points() == 0)
    throw InvalidInput("the surface has no points to centre an operator on");
  if (const auto *idx = std::get_if<int32_t>(&c)) {
    if (*idx < 0 || *idx >= s.num_points())
      throw InvalidInput("center index " + std::to_string(*idx) + " is out of range [0, " +
                         std::to_string(s.num_points()) + ")");
    return *idx;
  }
  const glm::vec3 p = std::get<glm::vec3>(c);
  require_finite_point("center", p);
  const auto &P = s.positions();
  int32_t best = 0;
  float best_d2 = std::numeric_limits<float>::infinity();
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const glm::vec3 e = P[i] - p;
    const float d2 = glm::dot(e, e);
    if (d2 < best_d2) {
      best_d2 = d2;
      best = i;
    }
  }
  return best;
}

void check_mask(const Surface &s, const Mask &mask) {
  if (!mask.empty() && mask.size() != static_cast<std::size_t>(s.num_points()))
    throw InvalidInput("mask must have one flag per point (" + std::to_string(s.num_points()) +
                       "), got " + std::to_string(mask.size()));
}

void require_finite(const char *what, double v) {
  if (!std::isfinite(v)) {
    std::ostringstream m;
    m << what << " must be a finite number, got " << v;
    throw InvalidInput(m.str());
  }
}

void require_positive(const char *what, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    std::ostringstream m;
    m << what << " must be a positive finite number, got " << v;
    throw InvalidInput(m.str());
  }
}

void require_non_negative(const char *what, double v) {
  if (!(v >= 0.0) || !std::isfinite(v)) {
    std::ostringstream m;
    m << what << " must be a finite number >= 0, got " << v;
    throw InvalidInput(m.str());
  }
}

void require_finite_point(const char *what, const glm::vec3 &v) {
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) {
    std::ostringstream m;
    m << what << " must be finite, got (" << v.x << ", " << v.y << ", " << v.z << ")";
    throw InvalidInput(m.str());
  }
}

glm::vec3 require_direction(const char *what, const glm::vec3 &v) {
  require_finite_point(what, v);
  const float l = glm::length(v);
  if (!(l > 1e-12f)) {
    std::ostringstream m;
    m << what << " must not be a zero-length vector, got (" << v.x << ", " << v.y << ", " << v.z
      << ")";
    throw InvalidInput(m.str());
  }
  return v / l;
}

std::vector<int32_t> surface_reach(const Surface &s, int32_t start, float distance,
                                   const Mask &mask) {
  std::vector<int32_t> out;
  if (!in_mask(mask, start))
    return out;
  std::vector<uint8_t> seen(static_cast<std::size_t>(s.num_points()), 0);
  const auto &P = s.positions();
  const glm::vec3 c = P[start];
  const float d2 = distance * distance;
  out.push_back(start);
  seen[start] = 1;
  // The thesis uses a LIFO queue; any order visits the same set, and the
  // FIFO order here returns points by increasing hop count.
  for (std::size_t k = 0; k < out.size(); ++k)
    for (int32_t j : s.ring(out[k])) {
      if (seen[j] || !in_mask(mask, j))
        continue;
      const glm::vec3 e = P[j] - c;
      if (glm::dot(e, e) < d2) {
        seen[j] = 1;
        out.push_back(j);
      }
    }
  return out;
}

uint64_t Rng::below(uint64_t n) {
  const uint64_t limit =
      std::numeric_limits<uint64_t>::max() - std::numeric_limits<uint64_t>::max() % n;
  uint64_t x;
  do
    x = gen_();
  while (x >= limit);
  return x % n;
}

uint64_t derive_seed(uint64_t seed, uint64_t k) {
  // splitmix64 of the pair: independent streams for the octaves/stages.
  uint64_t z = seed + 0x9E3779B97F4A7C15ull * (k + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

} // namespace velogrow
