#include "velogrow/surface/neck.hpp"

#include <algorithm>

namespace velogrow {

bool neck_side(const Surface &s, int32_t p, int32_t q, int32_t r, int max_points,
               std::vector<int32_t> &pts) {
  pts.clear();
  const auto rp = s.ring(p);
  const int n = static_cast<int>(rp.size());
  const int k = s.find_in_ring(p, q);
  if (k < 0 || n == 0)
    return false;
  const int32_t seed = rp[static_cast<std::size_t>((k + 1) % n)];
  if (seed == r)
    return false;
  pts.push_back(seed);
  for (std::size_t h = 0; h < pts.size(); ++h) {
    if (s.is_boundary(pts[h]))
      return false;
    for (int32_t w : s.ring(pts[h]))
      if (w != p && w != q && w != r && std::find(pts.begin(), pts.end(), w) == pts.end()) {
        if (static_cast<int>(pts.size()) >= max_points)
          return false;
        pts.push_back(w);
      }
  }
  return true;
}

bool on_waist(const Surface &s, int32_t i, int32_t j) {
  if (s.is_boundary(i) || s.is_boundary(j) || !s.has_edge(i, j))
    return false;
  const int32_t a = s.left_of(i, j), b = s.right_of(i, j);
  std::vector<int32_t> side;
  for (int32_t x : s.ring(j))
    if (x != i && x != a && x != b && s.has_edge(i, x) && !s.is_boundary(x) &&
        !neck_side(s, i, j, x, kMaxNeckTip, side) && !neck_side(s, i, x, j, kMaxNeckTip, side))
      return true;
  return false;
}

} // namespace velogrow
