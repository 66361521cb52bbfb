#include "velogrow/sim/reorder.hpp"

#include <algorithm>
#include <numeric>

#include "velogrow/core/radix_sort.hpp"
#include "velogrow/sim/grid.hpp"
#include "velogrow/sim/morton.hpp"

namespace velogrow {

std::vector<int32_t> morton_order(const Surface &s, float cell) {
  const int32_t n = s.num_points();
  std::vector<std::pair<uint64_t, int32_t>> keys(static_cast<std::size_t>(n));
  const float inv = 1.0f / cell;
  constexpr int64_t off = int64_t{1} << 20;
  for (int32_t i = 0; i < n; ++i) {
    const auto &p = s.positions()[i];
    auto c = [&](float v) { return static_cast<uint64_t>(cell_coord(v, inv) + off); };
    keys[static_cast<std::size_t>(i)] = {
        morton_spread3(c(p.x)) | morton_spread3(c(p.y)) << 1 | morton_spread3(c(p.z)) << 2, i};
  }
  // Keys start in index order and the sort is stable, so ties keep it: the
  // order std::sort gives the (code, index) pairs.
  std::vector<std::pair<uint64_t, int32_t>> scratch;
  radix_sort(
      keys, [](const std::pair<uint64_t, int32_t> &k) { return k.first; }, scratch);
  std::vector<int32_t> order(static_cast<std::size_t>(n));
  for (int32_t k = 0; k < n; ++k)
    order[static_cast<std::size_t>(k)] = keys[static_cast<std::size_t>(k)].second;
  return order;
}

void morton_reorder(Surface &s, float cell) {
  const auto order = morton_order(s, cell);
  s.permute(order);
  s.reset_appended();
}

} // namespace velogrow
