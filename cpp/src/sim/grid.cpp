#include "velogrow/sim/grid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

namespace velogrow {

void SpatialHash::build(std::span<const glm::vec3> positions, float cell) {
  cell_ = cell;
  inv_cell_ = 1.0f / cell;
  const std::size_t n = positions.size();
  const std::size_t cap = std::bit_ceil(std::max<std::size_t>(64, 2 * n));
  mask_ = cap - 1;
  slots_.assign(cap, Slot{kEmpty, 0, 0});
  slot_of_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3 &p = positions[i];
    const uint64_t key = pack(static_cast<int64_t>(std::floor(p.x * inv_cell_)),
                              static_cast<int64_t>(std::floor(p.y * inv_cell_)),
                              static_cast<int64_t>(std::floor(p.z * inv_cell_)));
    uint64_t h = hash(key) & mask_;
    while (slots_[h].key != key && slots_[h].key != kEmpty)
      h = (h + 1) & mask_;
    slots_[h].key = key;
    ++slots_[h].count;
    slot_of_[i] = static_cast<int32_t>(h);
  }
  int32_t start = 0;
  max_occ_ = 0;
  for (auto &s : slots_) {
    if (s.key == kEmpty)
      continue;
    s.start = start;
    start += s.count;
    max_occ_ = std::max(max_occ_, s.count);
    s.count = 0;
  }
  index_.resize(n);
  cell_pos_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    Slot &s = slots_[static_cast<std::size_t>(slot_of_[i])];
    const auto k = static_cast<std::size_t>(s.start + s.count++);
    index_[k] = static_cast<int32_t>(i);
    cell_pos_[k] = positions[i];
  }
}

} // namespace velogrow
