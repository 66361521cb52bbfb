#include "velogrow/geom/predicates.hpp"

#include <array>
#include <cmath>

namespace velogrow {

namespace {

// Error-free transformations: a + b = s + e and a * b = p + e exactly.
struct Pair {
  double hi, lo;
};

Pair two_sum(double a, double b) {
  const double s = a + b;
  const double bv = s - a;
  return {s, (a - (s - bv)) + (b - bv)};
}

Pair two_diff(double a, double b) {
  return two_sum(a, -b);
}

Pair two_product(double a, double b) {
  const double p = a * b;
  return {p, std::fma(a, b, -p)};
}

// A nonoverlapping expansion: its components sum exactly to the value, and
// the largest component carries the sign. Each add grows it by at most one
// component, so kCapacity bounds the adds (192 for orient3d).
class Expansion {
public:
  static constexpr std::size_t kCapacity = 192;
  void add(double x) {
    // Grow-Expansion with zero elimination.
    std::size_t k = 0;
    for (std::size_t j = 0; j < size_; ++j) {
      const Pair s = two_sum(x, parts_[j]);
      if (s.lo != 0.0)
        parts_[k++] = s.lo;
      x = s.hi;
    }
    size_ = k;
    if (x != 0.0)
      parts_[size_++] = x;
  }
  // Adds sign * a * b * c exactly (four products of doubles).
  void add_product(double sign, double a, double b, double c) {
    const Pair ab = two_product(sign * a, b);
    const Pair h = two_product(ab.hi, c), l = two_product(ab.lo, c);
    add(h.lo);
    add(l.lo);
    add(l.hi);
    add(h.hi);
  }
  void add_product(double sign, double a, double b) {
    const Pair ab = two_product(sign * a, b);
    add(ab.lo);
    add(ab.hi);
  }
  int sign() const {
    // Components grow in magnitude; the last one dominates the sum.
    if (size_ == 0)
      return 0;
    return parts_[size_ - 1] > 0.0 ? 1 : -1;
  }

private:
  std::array<double, kCapacity> parts_;
  std::size_t size_ = 0;
};

int sgn(double x) {
  return (x > 0.0) - (x < 0.0);
}

// Relative bound on the rounding of the double evaluations below, with a
// wide margin over Shewchuk's (7 eps for orient3d, 3 eps for orient2d).
constexpr double kFilter = 1e-14;

} // namespace

int orient3d_sign(const glm::dvec3 &a, const glm::dvec3 &b, const glm::dvec3 &c,
                  const glm::dvec3 &d) {
  const glm::dvec3 u = b - a, v = c - a, w = d - a;
  const double t1 = u.x * (v.y * w.z - v.z * w.y);
  const double t2 = u.y * (v.z * w.x - v.x * w.z);
  const double t3 = u.z * (v.x * w.y - v.y * w.x);
  const double det = t1 + t2 + t3;
  const double permanent = std::abs(u.x) * (std::abs(v.y * w.z) + std::abs(v.z * w.y)) +
                           std::abs(u.y) * (std::abs(v.z * w.x) + std::abs(v.x * w.z)) +
                           std::abs(u.z) * (std::abs(v.x * w.y) + std::abs(v.y * w.x));
  if (std::abs(det) > kFilter * permanent)
    return sgn(det);
  // Exact: each difference is hi + lo, and each of the six triple products
  // of the determinant expands into eight products of components.
  auto diff = [](const glm::dvec3 &p, const glm::dvec3 &q) {
    return std::array<Pair, 3>{two_diff(p.x, q.x), two_diff(p.y, q.y), two_diff(p.z, q.z)};
  };
  const auto U = diff(b, a), V = diff(c, a), W = diff(d, a);
  Expansion e;
  auto triple = [&e](double sign, const Pair &x, const Pair &y, const Pair &z) {
    for (double xi : {x.hi, x.lo})
      for (double yi : {y.hi, y.lo})
        for (double zi : {z.hi, z.lo})
          if (xi != 0.0 && yi != 0.0 && zi != 0.0)
            e.add_product(sign, xi, yi, zi);
  };
  triple(1.0, U[0], V[1], W[2]);
  triple(-1.0, U[0], V[2], W[1]);
  triple(1.0, U[1], V[2], W[0]);
  triple(-1.0, U[1], V[0], W[2]);
  triple(1.0, U[2], V[0], W[1]);
  triple(-1.0, U[2], V[1], W[0]);
  return e.sign();
}

int orient2d_sign(const glm::dvec2 &a, const glm::dvec2 &b, const glm::dvec2 &c) {
  const double l = (b.x - a.x) * (c.y - a.y), r = (b.y - a.y) * (c.x - a.x);
  const double det = l - r;
  if (std::abs(det) > kFilter * (std::abs(l) + std::abs(r)))
    return sgn(det);
  const Pair ux = two_diff(b.x, a.x), uy = two_diff(b.y, a.y);
  const Pair vx = two_diff(c.x, a.x), vy = two_diff(c.y, a.y);
  Expansion e;
  auto pair = [&e](double sign, const Pair &x, const Pair &y) {
    for (double xi : {x.hi, x.lo})
      for (double yi : {y.hi, y.lo})
        if (xi != 0.0 && yi != 0.0)
          e.add_product(sign, xi, yi);
  };
  pair(1.0, ux, vy);
  pair(-1.0, uy, vx);
  return e.sign();
}

} // namespace velogrow
