#pragma once
// Sparse spatial hash of points (replaces the thesis' fixed grid, whose size
// bounded the surface): integer cells, grouped in bricks of 4 x 4 x 4 cells
// that are hashed into a flat open-addressing table, rebuilt from positions
// in O(N). Unbounded in space.
//
// A brick holds its 64 cells densely, so the cells around a cell are found
// with a few brick look-ups. The points are stored grouped by cell, cells
// numbered brick by brick, each entry packing position, displacement and
// index (32 bytes), so a query streams memory instead of gathering from the
// point arrays.
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include <glm/common.hpp>
#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include "velogrow/sim/parallel.hpp"

namespace velogrow {

/// floor(v * inv_cell) as an integer cell coordinate, for finite v. Exact:
/// the cast truncates toward zero, and one is taken off below a negative
/// non-integer (std::floor is a library call on baseline x86-64).
inline int64_t cell_coord(float v, float inv_cell) {
  const float s = v * inv_cell;
  const auto t = static_cast<int64_t>(s);
  return t - static_cast<int64_t>(static_cast<float>(t) > s);
}

/// Squared distance from v to the box [lo, hi] (0 inside).
inline float box_distance2(glm::vec3 v, glm::vec3 lo, glm::vec3 hi) {
  const glm::vec3 gap = glm::max(glm::max(lo - v, v - hi), glm::vec3(0.0f));
  return glm::dot(gap, gap);
}

class SpatialHash {
public:
  static constexpr int kColumnSlack = 8;
  struct Entry {
    glm::vec3 p;   ///< position
    int32_t index; ///< point index
    glm::vec3 d;   ///< displacement this substep (zero when built without)
    int32_t cell;  ///< cell number
  };
  /// Bounds of the points of one cell.
  struct Box {
    glm::vec3 lo, hi;
  };
  /// Bricks around the last cell passed to around(); reuse it for the next
  /// cells (consecutive cells mostly share their brick).
  struct AroundCache {
    int64_t bx = 0, by = 0, bz = 0;
    bool valid = false;
    int32_t bricks[27];
  };

  /// Rebuilds the hash for these positions with cells of side `cell`. `disp`
  /// is empty or one displacement per point, copied into the entries.
  /// `workers` threads share the work; the result does not depend on them.
  void build(std::span<const glm::vec3> positions, std::span<const glm::vec3> disp, float cell,
             Workers workers = 1);
  void build(std::span<const glm::vec3> positions, float cell) { build(positions, {}, cell); }

  float cell_size() const { return cell_; }
  /// Entries grouped by cell; cell c holds [cell_begin(c), cell_begin(c + 1)).
  std::span<const Entry> entries() const { return entries_; }
  int32_t num_cells() const { return static_cast<int32_t>(coords_.size()); }
  int32_t cell_begin(int32_t c) const { return start_[static_cast<std::size_t>(c)]; }
  const std::array<int64_t, 3> &cell_coords(int32_t c) const {
    return coords_[static_cast<std::size_t>(c)];
  }
  const Box &cell_box(int32_t c) const { return boxes_[static_cast<std::size_t>(c)]; }
  /// Bounds of where the points of cell c are going (position + displacement).
  const Box &dest_box(int32_t c) const { return dest_boxes_[static_cast<std::size_t>(c)]; }
  /// The entries' positions and destinations as structure of arrays, in
  /// entry order (for vectorised scans), followed by kColumnSlack values
  /// that vector loads may read past the end.
  struct Columns {
    std::vector<float> x, y, z, x2, y2, z2;
  };
  const Columns &columns() const { return cols_; }
  int64_t coord(float v) const { return cell_coord(v, inv_cell_); }

  /// The cell with these coordinates, or -1.
  int32_t find_cell(int64_t x, int64_t y, int64_t z) const {
    const int32_t b = find_brick(x >> 2, y >> 2, z >> 2);
    return b < 0 ? -1 : brick_cells_[static_cast<std::size_t>(b) * 64 + local(x, y, z)];
  }
  /// The 27 cells around cell c (or -1), x, y, z from -1 to 1 with z fastest.
  void around(int32_t c, AroundCache &cache, int32_t *out) const;

  /// Calls fn(entry) for every point in the cells overlapping the
  /// axis-aligned box [center - r, center + r] (a superset of the ball), cells
  /// in x, y, z order and points of a cell in index order, until fn returns
  /// false. Returns false if stopped early.
  template <class Fn> bool for_each_near(const glm::vec3 &center, float r, Fn &&fn) const;

  /// Largest number of points in one cell (reported by benchmarks).
  int max_occupancy() const { return max_occ_; }

private:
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
  static std::size_t local(int64_t x, int64_t y, int64_t z) {
    return static_cast<std::size_t>((x & 3) << 4 | (y & 3) << 2 | (z & 3));
  }
  // Bricks by key, numbered in the order they are added: open addressing,
  // at most half full.
  struct BrickTable {
    std::vector<uint64_t> keys;                 // slots: brick keys ...
    std::vector<int32_t> ids;                   // ... and their numbers
    std::vector<uint64_t> found;                // keys, by number
    std::vector<std::array<int64_t, 3>> coords; // brick coordinates, by number
    /// Empties the table, with room for as many bricks as it held (at least
    /// `expected`).
    void clear(std::size_t expected);
    /// The brick's number, or -1.
    int32_t find(uint64_t key) const {
      if (keys.empty())
        return -1;
      const uint64_t mask = keys.size() - 1;
      for (uint64_t h = hash(key) & mask;; h = (h + 1) & mask) {
        if (keys[h] == key)
          return ids[h];
        if (keys[h] == kEmpty)
          return -1;
      }
    }
    /// The brick's number, adding it (at `at`) if it is new.
    int32_t find_or_add(uint64_t key, const std::array<int64_t, 3> &at);
  };
  int32_t find_brick(int64_t bx, int64_t by, int64_t bz) const {
    return bricks_.find(pack(bx, by, bz));
  }

  float cell_ = 1.0f;
  float inv_cell_ = 1.0f;
  int max_occ_ = 0;
  BrickTable bricks_;                               // the shared numbering
  std::vector<int32_t> brick_cells_;                // 64 per brick: cell number or -1
  std::vector<std::pair<uint64_t, int32_t>> order_; // bricks by Morton code
  std::vector<std::array<int64_t, 3>> coords_;
  std::vector<int32_t> start_;   // num_cells + 1 offsets into entries_
  std::vector<int32_t> slot_of_; // per point: brick * 64 + local
  // One worker's bricks while building: its own table and numbering, its
  // points per slot (then where they go), and the maps to and from the
  // shared numbering.
  struct WorkerBricks {
    BrickTable table;
    std::vector<int32_t> count;  // per slot here: points, then fill position
    std::vector<int32_t> global; // number here -> shared number
    std::vector<int32_t> local;  // shared number -> number here, or -1
  };
  std::vector<WorkerBricks> worker_bricks_;
  std::vector<Entry> entries_;
  std::vector<Box> boxes_, dest_boxes_;
  Columns cols_;
};

template <class Fn> bool SpatialHash::for_each_near(const glm::vec3 &c, float r, Fn &&fn) const {
  if (entries_.empty())
    return true;
  const int64_t x0 = coord(c.x - r), x1 = coord(c.x + r), y0 = coord(c.y - r), y1 = coord(c.y + r),
                z0 = coord(c.z - r), z1 = coord(c.z + r);
  for (int64_t x = x0; x <= x1; ++x)
    for (int64_t y = y0; y <= y1; ++y)
      for (int64_t z = z0; z <= z1; ++z) {
        const int32_t cell = find_cell(x, y, z);
        if (cell < 0)
          continue;
        for (int32_t k = start_[static_cast<std::size_t>(cell)],
                     e = start_[static_cast<std::size_t>(cell) + 1];
             k < e; ++k)
          if (!fn(entries_[static_cast<std::size_t>(k)]))
            return false;
      }
  return true;
}

} // namespace velogrow
