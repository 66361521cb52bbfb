#include "velogrow/geom/self_intersections.hpp"

#include <algorithm>
#include <cmath>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "velogrow/geom/triangle_contact.hpp"

namespace velogrow {

namespace {

using D3 = glm::dvec3;

bool faces_intersect(std::span<const glm::vec3> P, const std::array<int32_t, 3> &f,
                     const std::array<int32_t, 3> &g) {
  int shared = 0, fi[3], gi[3];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      if (f[a] == g[b]) {
        fi[shared] = a;
        gi[shared] = b;
        ++shared;
      }
  D3 t[3], u[3];
  for (int k = 0; k < 3; ++k) {
    t[k] = D3(P[f[k]]);
    u[k] = D3(P[g[k]]);
  }
  if (shared == 3)
    return true;
  if (shared == 2)
    return triangles_fold_onto_edge(t[fi[0]], t[fi[1]], t[3 - fi[0] - fi[1]], u[3 - gi[0] - gi[1]]);
  if (shared == 1)
    return triangles_meet_beyond_corner(t[fi[0]], t[(fi[0] + 1) % 3], t[(fi[0] + 2) % 3],
                                        u[(gi[0] + 1) % 3], u[(gi[0] + 2) % 3]);
  return triangles_meet(t, u);
}

struct Box {
  glm::vec3 lo, hi;
};

} // namespace

std::vector<std::array<int32_t, 2>>
find_self_intersections(std::span<const glm::vec3> points,
                        std::span<const std::array<int32_t, 3>> faces, std::size_t max_pairs) {
  std::vector<std::array<int32_t, 2>> out;
  const auto nf = static_cast<int32_t>(faces.size());
  if (nf < 2)
    return out;
  std::vector<Box> box(static_cast<std::size_t>(nf));
  double extent = 0.0;
  for (int32_t i = 0; i < nf; ++i) {
    const auto &f = faces[i];
    box[i].lo = glm::min(points[f[0]], glm::min(points[f[1]], points[f[2]]));
    box[i].hi = glm::max(points[f[0]], glm::max(points[f[1]], points[f[2]]));
    const glm::vec3 d = box[i].hi - box[i].lo;
    extent += std::max(d.x, std::max(d.y, d.z));
  }
  // Cells twice the mean face extent keep a face in a few cells and a cell's
  // faces few. Which pairs are tested does not depend on the cell (each pair
  // of overlapping boxes once); its time does: on a grown 100k sphere 304 ms
  // at 1x the extent, 221 at 2x, 207 at 3x (fewer entries to sort, more box
  // tests per cell; build/bench_bake --quick).
  const double cell = std::max(2.0 * extent / nf, 1e-12);
  glm::dvec3 origin(box[0].lo);
  for (const auto &b : box)
    origin = glm::min(origin, glm::dvec3(b.lo));
  auto cell_of = [&](float x, double o) {
    return static_cast<int64_t>(std::floor((x - o) / cell));
  };
  auto key = [](int64_t x, int64_t y, int64_t z) {
    return static_cast<uint64_t>(x) * 73856093u ^ static_cast<uint64_t>(y) * 19349663u ^
           static_cast<uint64_t>(z) * 83492791u;
  };
  struct Entry {
    uint64_t key;
    int64_t x, y, z;
    int32_t face;
  };
  std::vector<Entry> entries;
  entries.reserve(static_cast<std::size_t>(nf) * 4);
  for (int32_t i = 0; i < nf; ++i) {
    const int64_t x0 = cell_of(box[i].lo.x, origin.x), x1 = cell_of(box[i].hi.x, origin.x);
    const int64_t y0 = cell_of(box[i].lo.y, origin.y), y1 = cell_of(box[i].hi.y, origin.y);
    const int64_t z0 = cell_of(box[i].lo.z, origin.z), z1 = cell_of(box[i].hi.z, origin.z);
    for (int64_t x = x0; x <= x1; ++x)
      for (int64_t y = y0; y <= y1; ++y)
        for (int64_t z = z0; z <= z1; ++z)
          entries.push_back({key(x, y, z), x, y, z, i});
  }
  std::sort(entries.begin(), entries.end(), [](const Entry &a, const Entry &b) {
    return a.key != b.key ? a.key < b.key : a.face < b.face;
  });
  for (std::size_t s = 0; s < entries.size();) {
    std::size_t e = s;
    while (e < entries.size() && entries[e].key == entries[s].key)
      ++e;
    for (std::size_t a = s; a < e; ++a)
      for (std::size_t b = a + 1; b < e; ++b) {
        const Entry &A = entries[a], &B = entries[b];
        if (A.x != B.x || A.y != B.y || A.z != B.z)
          continue; // hash collision of two cells
        const Box &ba = box[A.face], &bb = box[B.face];
        if (ba.hi.x < bb.lo.x || bb.hi.x < ba.lo.x || ba.hi.y < bb.lo.y || bb.hi.y < ba.lo.y ||
            ba.hi.z < bb.lo.z || bb.hi.z < ba.lo.z)
          continue;
        // Test a pair once: in the cell holding the low corner of the boxes' overlap.
        const glm::vec3 lo = glm::max(ba.lo, bb.lo);
        if (cell_of(lo.x, origin.x) != A.x || cell_of(lo.y, origin.y) != A.y ||
            cell_of(lo.z, origin.z) != A.z)
          continue;
        if (faces_intersect(points, faces[A.face], faces[B.face])) {
          out.push_back({std::min(A.face, B.face), std::max(A.face, B.face)});
          if (out.size() >= max_pairs)
            return out;
        }
      }
    s = e;
  }
  std::sort(out.begin(), out.end());
  return out;
}

} // namespace velogrow
