#include "velogrow/sim/reorder.hpp"

#include <algorithm>
#include <numeric>
#include <utility>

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
  // Stable LSD radix sort of the codes, 11 bits a pass, skipping the digits
  // every code shares (a surface spans a few hundred cells per axis, so
  // most of the 63 bits never vary). Keys start in index order, so ties keep
  // it: the order std::sort gives the (code, index) pairs.
  uint64_t all_or = 0, all_and = ~uint64_t{0};
  for (const auto &kv : keys)
    all_or |= kv.first, all_and &= kv.first;
  const uint64_t varying = all_or ^ all_and;
  std::vector<std::pair<uint64_t, int32_t>> tmp(keys.size());
  constexpr int kBits = 11;
  constexpr std::size_t kBins = std::size_t{1} << kBits;
  std::vector<std::size_t> count(kBins);
  for (int shift = 0; shift < 64; shift += kBits) {
    if (((varying >> shift) & (kBins - 1)) == 0)
      continue;
    std::fill(count.begin(), count.end(), std::size_t{0});
    for (const auto &kv : keys)
      ++count[(kv.first >> shift) & (kBins - 1)];
    std::size_t at = 0;
    for (auto &c : count)
      at += std::exchange(c, at);
    for (const auto &kv : keys)
      tmp[count[(kv.first >> shift) & (kBins - 1)]++] = kv;
    keys.swap(tmp);
  }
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
