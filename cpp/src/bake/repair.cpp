#include "velogrow/bake/repair.hpp"

namespace velogrow {

RepairCounts repair_selection(const Surface &surface, std::vector<std::array<int32_t, 3>> &faces) {
  const int32_t n = surface.num_points();
  std::vector<int64_t> offs(static_cast<std::size_t>(n) + 1, 0);
  for (int32_t i = 0; i < n; ++i)
    offs[i + 1] = offs[i] + surface.valence(i);
  // A ring face is named by its half-edge u -> v (the face to its left);
  // `used` marks the ring faces already kept.
  std::vector<uint8_t> used(static_cast<std::size_t>(offs[n]), 0);
  auto slot = [&](int32_t u, int32_t v) -> int64_t {
    if (u < 0 || u >= n || v < 0 || v >= n)
      return -1;
    const int k = surface.find_in_ring(u, v);
    return k < 0 ? -1 : offs[u] + k;
  };
  RepairCounts rc;
  std::vector<std::array<int32_t, 3>> kept;
  kept.reserve(faces.size());
  for (auto f : faces) {
    if (f[0] < 0 || f[0] >= n || f[1] < 0 || f[1] >= n || f[2] < 0 || f[2] >= n) {
      ++rc.removed;
      continue;
    }
    if (surface.left_of(f[0], f[1]) != f[2]) {
      if (surface.left_of(f[1], f[0]) == f[2]) {
        std::swap(f[1], f[2]);
        ++rc.flipped;
      } else {
        ++rc.removed;
        continue;
      }
    }
    const int64_t s0 = slot(f[0], f[1]), s1 = slot(f[1], f[2]), s2 = slot(f[2], f[0]);
    if (s0 < 0 || s1 < 0 || s2 < 0 || used[s0]) {
      ++rc.removed;
      continue;
    }
    used[s0] = used[s1] = used[s2] = 1;
    kept.push_back(f);
  }
  for (const auto &t : surface.triangle_list())
    if (const int64_t s = slot(t[0], t[1]); s >= 0 && !used[s]) {
      kept.push_back(t);
      ++rc.filled;
    }
  faces = std::move(kept);
  return rc;
}

} // namespace velogrow
