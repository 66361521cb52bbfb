#pragma once
// Sparse spatial hash of points (replaces the thesis' fixed grid, whose size
// bounded the surface): integer cells hashed into a flat open-addressing
// table, rebuilt from positions in O(N). Unbounded in space.
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

namespace velogrow {

class SpatialHash {
public:
  /// Rebuilds the hash for these positions with cells of side `cell`.
  void build(std::span<const glm::vec3> positions, float cell);

  float cell_size() const { return cell_; }
  /// Calls fn(index, position) for every point in the cells overlapping the
  /// axis-aligned box [center - r, center + r] (a superset of the ball),
  /// until fn returns false. Returns false if stopped early.
  template <class Fn> bool for_each_near(const glm::vec3 &center, float r, Fn &&fn) const;

  /// Largest number of points in one cell (reported by benchmarks).
  int max_occupancy() const { return max_occ_; }

private:
  struct Slot {
    uint64_t key;
    int32_t start;
    int32_t count;
  };
  static constexpr uint64_t kEmpty = ~uint64_t{0};
  static uint64_t pack(int64_t x, int64_t y, int64_t z) {
    constexpr int64_t off = int64_t{1} << 20;
    return (static_cast<uint64_t>((x + off) & 0x1FFFFF) << 42) |
           (static_cast<uint64_t>((y + off) & 0x1FFFFF) << 21) |
           static_cast<uint64_t>((z + off) & 0x1FFFFF);
  }
  static uint64_t hash(uint64_t k) {
    k ^= k >> 33;
    k *= 0xff51afd7ed558ccdULL;
    k ^= k >> 33;
    return k;
  }
  const Slot *find(uint64_t key) const {
    uint64_t h = hash(key) & mask_;
    while (true) {
      const Slot &s = slots_[h];
      if (s.key == key)
        return &s;
      if (s.key == kEmpty)
        return nullptr;
      h = (h + 1) & mask_;
    }
  }

  float cell_ = 1.0f;
  float inv_cell_ = 1.0f;
  uint64_t mask_ = 0;
  int max_occ_ = 0;
  std::vector<Slot> slots_;
  std::vector<int32_t> slot_of_;
  std::vector<int32_t> index_;      // point indices grouped by cell
  std::vector<glm::vec3> cell_pos_; // their positions, same order
};

template <class Fn> bool SpatialHash::for_each_near(const glm::vec3 &c, float r, Fn &&fn) const {
  if (slots_.empty())
    return true;
  const auto lo = [&](float v) { return static_cast<int64_t>(std::floor((v - r) * inv_cell_)); };
  const auto hi = [&](float v) { return static_cast<int64_t>(std::floor((v + r) * inv_cell_)); };
  const int64_t x0 = lo(c.x), x1 = hi(c.x), y0 = lo(c.y), y1 = hi(c.y), z0 = lo(c.z), z1 = hi(c.z);
  for (int64_t x = x0; x <= x1; ++x)
    for (int64_t y = y0; y <= y1; ++y)
      for (int64_t z = z0; z <= z1; ++z) {
        const Slot *s = find(pack(x, y, z));
        if (!s)
          continue;
        for (int32_t k = s->start, e = s->start + s->count; k < e; ++k)
          if (!fn(index_[static_cast<std::size_t>(k)], cell_pos_[static_cast<std::size_t>(k)]))
            return false;
      }
  return true;
}

} // namespace velogrow
