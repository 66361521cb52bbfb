#pragma once
// A stable LSD radix sort by an unsigned 64-bit key, 11 bits a pass,
// skipping the digits in which no two keys differ (Morton codes of one
// surface, point indices and squared lengths vary in few of their bits).
// Stable, so sorting by a secondary key first and then by the primary one
// gives the order of a comparison sort on (primary, secondary) -- without
// its unpredictable branches.
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace velogrow {

template <class T, class Key>
void radix_sort(std::vector<T> &items, Key &&key, std::vector<T> &scratch) {
  if (items.size() < 2)
    return;
  uint64_t any = 0, all = ~uint64_t{0};
  for (const T &x : items) {
    const uint64_t k = key(x);
    any |= k, all &= k;
  }
  const uint64_t varying = any ^ all;
  constexpr int kBits = 11;
  constexpr std::size_t kBins = std::size_t{1} << kBits;
  std::vector<std::size_t> count(kBins);
  scratch.resize(items.size());
  for (int shift = 0; shift < 64; shift += kBits) {
    if (((varying >> shift) & (kBins - 1)) == 0)
      continue;
    std::fill(count.begin(), count.end(), std::size_t{0});
    for (const T &x : items)
      ++count[(key(x) >> shift) & (kBins - 1)];
    std::size_t at = 0;
    for (auto &c : count)
      at += std::exchange(c, at);
    for (const T &x : items)
      scratch[count[(key(x) >> shift) & (kBins - 1)]++] = x;
    items.swap(scratch);
  }
}

} // namespace velogrow
