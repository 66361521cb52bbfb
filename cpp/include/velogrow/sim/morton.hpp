#pragma once
// Morton (Z-order) codes: the grid's brick order and the point re-sort.
#include <cstdint>

namespace velogrow {

/// The low 21 bits of x spread to every third bit (x0 -> bit 0, x1 -> bit 3, ...).
inline uint64_t morton_spread3(uint64_t x) {
  x &= 0x1FFFFF;
  x = (x | x << 32) & 0x1F00000000FFFFULL;
  x = (x | x << 16) & 0x1F0000FF0000FFULL;
  x = (x | x << 8) & 0x100F00F00F00F00FULL;
  x = (x | x << 4) & 0x10C30C30C30C30C3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

} // namespace velogrow
