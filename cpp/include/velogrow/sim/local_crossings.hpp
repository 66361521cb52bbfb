#pragma once
// Whether an edit of a few points makes triangles near them cross where
// they did not: the check behind evolution control's and resampling's guards
// against neighbouring fans passing through each other. Fans folding through
// themselves (triangles sharing a corner) are fan.hpp's; this looks at the
// pairs that share no corner.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

namespace velogrow {

class Surface;

using TriangleIds = std::array<int32_t, 3>;

/// A triangle at given corner positions, with its box and plane for the
/// float tests of triangles_cross.
struct PlacedTriangle {
  glm::vec3 at[3], lo, hi, n;
  float margin; // of the plane test, per unit of |x - at[0]|_1 + span
  float span;   // |at[1] - at[0]|_1 + |at[2] - at[0]|_1
  void place(const glm::vec3 &a, const glm::vec3 &b, const glm::vec3 &c);
};

/// Scratch of triangles_around and patch_crossings, kept between calls (a
/// stamp per point, so a call costs in proportion to the triangles it
/// finds).
struct NearbyScratch {
  std::vector<uint32_t> stamp;
  uint32_t generation = 0;
  std::vector<int32_t> points;
  std::vector<TriangleIds> triangles;
  std::vector<PlacedTriangle> placed;
  std::vector<uint8_t> moves;
};

/// The triangles (corners sorted) of the fans of every point within `rings`
/// edges of `seeds`, each once, into scratch.triangles; the points into
/// scratch.points (seeds first, then ring by ring).
void triangles_around(const Surface &s, std::span<const int32_t> seeds, int rings,
                      NearbyScratch &scratch);
/// The same, only those whose box meets the box [lo, hi] (closed).
void triangles_around(const Surface &s, std::span<const int32_t> seeds, int rings, glm::vec3 lo,
                      glm::vec3 hi, NearbyScratch &scratch);

/// Whether two triangles that share no corner meet: box and plane tests in
/// float (with margins far above their rounding), then exact signs
/// (triangle_contact.hpp).
bool triangles_cross(const PlacedTriangle &a, const PlacedTriangle &b);
bool triangles_cross(const glm::vec3 a[3], const glm::vec3 b[3]);

/// Looks at the patch of the fans within two edges of `centre` moving from
/// `before` to `after` (positions per point): appends to `out` the corners
/// of both triangles of every pair that shares no corner, has a corner that
/// moves, and meets after but not before.
void patch_crossings(const Surface &s, int32_t centre, const glm::vec3 *before,
                     const glm::vec3 *after, NearbyScratch &scratch, std::vector<int32_t> &out);

/// Whether the closed boxes [alo, ahi] and [blo, bhi] meet.
inline bool boxes_meet(const glm::vec3 &alo, const glm::vec3 &ahi, const glm::vec3 &blo,
                       const glm::vec3 &bhi) {
  return alo.x <= bhi.x && alo.y <= bhi.y && alo.z <= bhi.z && blo.x <= ahi.x && blo.y <= ahi.y &&
         blo.z <= ahi.z;
}

/// Whether t and u share a corner.
inline bool share_a_corner(const TriangleIds &t, const TriangleIds &u) {
  for (int32_t x : t)
    if (x == u[0] || x == u[1] || x == u[2])
      return true;
  return false;
}

} // namespace velogrow
