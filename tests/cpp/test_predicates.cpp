// Exact orientation predicates (geom/predicates.hpp) against CGAL's exact
// predicates, on float points that lie on a plane or a line up to rounding:
// the cases where a plain double evaluation gets the sign wrong.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <glm/geometric.hpp>

#if VELOGROW_HAVE_CGAL
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#endif

#include "velogrow/geom/predicates.hpp"

using namespace velogrow;

namespace {

using D3 = glm::dvec3;
using D2 = glm::dvec2;

double naive3(const D3 &a, const D3 &b, const D3 &c, const D3 &d) {
  return glm::dot(glm::cross(b - a, c - a), d - a);
}

int sign_of(double x) {
  return (x > 0.0) - (x < 0.0);
}

// A float point on the plane through o spanned by u and v, at (s, t).
D3 on_plane(const glm::vec3 &o, const glm::vec3 &u, const glm::vec3 &v, float s, float t) {
  return D3(o + s * u + t * v); // rounded to float: off the plane by an ulp or so
}

} // namespace

TEST(Predicates, ClearCasesAndExactZeros) {
  const D3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  EXPECT_EQ(orient3d_sign(a, b, c, D3(0.3, 0.3, 2.0)), 1);
  EXPECT_EQ(orient3d_sign(a, b, c, D3(0.3, 0.3, -2.0)), -1);
  EXPECT_EQ(orient3d_sign(a, b, c, D3(0.3, 0.3, 1e-300)), 1);
  EXPECT_EQ(orient3d_sign(a, b, c, D3(0.3, 0.3, -1e-300)), -1);
  EXPECT_EQ(orient3d_sign(a, b, c, D3(7.0, -3.0, 0.0)), 0);
  EXPECT_EQ(orient2d_sign(D2(0, 0), D2(1, 0), D2(0.5, 1e-300)), 1);
  EXPECT_EQ(orient2d_sign(D2(0, 0), D2(1, 0), D2(0.5, -1e-300)), -1);
  EXPECT_EQ(orient2d_sign(D2(0, 0), D2(1, 1), D2(3, 3)), 0);
  // Far from the origin, one float ulp off a plane through float points:
  // the double evaluation's rounding is far larger than the determinant.
  const D3 p(1e6, 1e6, 1e6), q(1e6 + 1, 1e6, 1e6), r(1e6, 1e6 + 1, 1e6);
  const double up = std::nextafter(1e6f, 2e6f);
  EXPECT_EQ(orient3d_sign(p, q, r, D3(1e6 + 0.5, 1e6 + 0.25, up)), 1);
  EXPECT_EQ(orient3d_sign(p, q, r, D3(1e6 + 0.5, 1e6 + 0.25, 1e6)), 0);
}

#if VELOGROW_HAVE_CGAL
namespace {
using K = CGAL::Exact_predicates_inexact_constructions_kernel;

int cgal3(const D3 p[4]) {
  auto pt = [](const D3 &q) { return K::Point_3(q.x, q.y, q.z); };
  return static_cast<int>(CGAL::orientation(pt(p[0]), pt(p[1]), pt(p[2]), pt(p[3])));
}

int cgal2(const D2 p[3]) {
  auto pt = [](const D2 &q) { return K::Point_2(q.x, q.y); };
  return static_cast<int>(CGAL::orientation(pt(p[0]), pt(p[1]), pt(p[2])));
}
} // namespace

TEST(Predicates, AgreeWithCgalOnNearlyCoplanarFloatPoints) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f), scale(0.01f, 100.0f), band(8.0f, 11.0f);
  int naive_wrong = 0, zeros = 0;
  for (int k = 0; k < 30000; ++k) {
    D3 pts[4];
    if (k % 3 == 0) {
      // Exactly on x + y + z = 30 with full float mantissas (a flat face of
      // a from_mesh'd tetrahedron), the last point perhaps an ulp off: the
      // determinant is 0 or tiny, and the double evaluation rounds.
      for (auto &p : pts) {
        const float x = band(rng), y = band(rng);
        p = D3(x, y, 30.0f - x - y);
      }
      const int off = static_cast<int>(rng() % 3) - 1;
      if (off != 0)
        pts[3].z = std::nextafter(static_cast<float>(pts[3].z), off > 0 ? 1e9f : -1e9f);
    } else {
      const float sc = scale(rng);
      const glm::vec3 o(unit(rng) * sc, unit(rng) * sc, unit(rng) * sc);
      const glm::vec3 u = glm::normalize(glm::vec3(unit(rng), unit(rng), unit(rng)));
      const glm::vec3 v = glm::normalize(glm::cross(u, glm::vec3(unit(rng), unit(rng), unit(rng))));
      for (auto &p : pts)
        p = on_plane(o, u, v, unit(rng) * sc, unit(rng) * sc);
      if (k % 3 == 1) // exactly on an axis plane
        for (auto &p : pts)
          p.z = o.z;
    }
    const int exact = cgal3(pts);
    ASSERT_EQ(orient3d_sign(pts[0], pts[1], pts[2], pts[3]), exact) << "case " << k;
    naive_wrong += sign_of(naive3(pts[0], pts[1], pts[2], pts[3])) != exact;
    zeros += exact == 0;
  }
  // The cases are hard ones: a double evaluation alone misjudges many.
  EXPECT_GT(naive_wrong, 100);
  EXPECT_GT(zeros, 10000);
}

TEST(Predicates, Orient2dAgreesWithCgalOnNearlyCollinearFloatPoints) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f), scale(0.01f, 100.0f);
  std::uniform_int_distribution<int> tiny_exp(-40, -20);
  int naive_wrong = 0;
  for (int k = 0; k < 30000; ++k) {
    D2 pts[3];
    if (k % 2 == 0) {
      // On y = 3x, one point next to the origin (x of at most 21 bits, so
      // 3x is a float): differences with it round in double, and the
      // determinant of the collinear triple comes out nonzero.
      auto coord = [&](int e) { return std::ldexp(static_cast<float>(rng() % (1u << 21)), e); };
      const float tiny = coord(tiny_exp(rng) - 21);
      pts[0] = D2(tiny, 3.0f * tiny);
      for (int j = 1; j < 3; ++j) {
        const float x = coord(-18) * (rng() % 2 ? 1.0f : -1.0f);
        pts[j] = D2(x, 3.0f * x);
      }
      if (rng() % 2)
        pts[2].y = std::nextafter(static_cast<float>(pts[2].y), 1e9f);
    } else {
      const float sc = scale(rng);
      const glm::vec2 o(unit(rng) * sc, unit(rng) * sc);
      const glm::vec2 u = glm::normalize(glm::vec2(unit(rng), unit(rng)));
      for (auto &p : pts)
        p = D2(o + unit(rng) * sc * u);
    }
    const int exact = cgal2(pts);
    ASSERT_EQ(orient2d_sign(pts[0], pts[1], pts[2]), exact) << "case " << k;
    const D2 e = pts[1] - pts[0], f = pts[2] - pts[0];
    naive_wrong += sign_of(e.x * f.y - e.y * f.x) != exact;
  }
  EXPECT_GT(naive_wrong, 100);
}
#endif
