#include "velogrow/sim/grid.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <thread>
#include <vector>

#include <glm/common.hpp>

#include "velogrow/sim/morton.hpp"
#include "velogrow/sim/parallel.hpp"

namespace velogrow {

namespace {
constexpr int64_t kMinPerWorker = 4096;
} // namespace

void SpatialHash::rehash(std::size_t cap) {
  keys_.assign(cap, kEmpty);
  bricks_.resize(cap);
  mask_ = cap - 1;
  for (std::size_t b = 0; b < brick_coords_.size(); ++b) {
    const auto &bc = brick_coords_[b];
    const uint64_t key = pack(bc[0], bc[1], bc[2]);
    uint64_t h = hash(key) & mask_;
    while (keys_[h] != kEmpty)
      h = (h + 1) & mask_;
    keys_[h] = key;
    bricks_[h] = static_cast<int32_t>(b);
  }
}

void SpatialHash::build(std::span<const glm::vec3> positions, std::span<const glm::vec3> disp,
                        float cell, Workers workers) {
  cell_ = cell;
  inv_cell_ = 1.0f / cell;
  const std::size_t n = positions.size();
  // The table holds bricks: size it from the last build's brick count (at
  // most half full), growing while filling when that was short.
  const std::size_t cap =
      std::bit_ceil(std::max<std::size_t>(64, 2 * std::max(brick_coords_.size(), n / 64)));
  brick_coords_.clear();
  rehash(cap);
  brick_cells_.clear();
  slot_of_.resize(n);
  // Pass 1: bricks, and the number of points per cell (in brick_cells_).
  uint64_t last_key = kEmpty;
  int32_t last_brick = -1;
  for (std::size_t i = 0; i < n; ++i) {
    const glm::vec3 &p = positions[i];
    const int64_t x = coord(p.x), y = coord(p.y), z = coord(p.z);
    const int64_t bx = x >> 2, by = y >> 2, bz = z >> 2;
    const uint64_t key = pack(bx, by, bz);
    if (key == last_key) {
      // Consecutive points mostly share a brick (Morton order).
      const auto slot = static_cast<std::size_t>(last_brick) * 64 + local(x, y, z);
      slot_of_[i] = static_cast<int32_t>(slot);
      ++brick_cells_[slot];
      continue;
    }
    uint64_t h = hash(key) & mask_;
    while (keys_[h] != key && keys_[h] != kEmpty)
      h = (h + 1) & mask_;
    int32_t b;
    if (keys_[h] == key) {
      b = bricks_[h];
    } else {
      b = static_cast<int32_t>(brick_coords_.size());
      brick_coords_.push_back({bx, by, bz});
      brick_cells_.resize(brick_cells_.size() + 64, 0);
      if (2 * brick_coords_.size() > keys_.size()) {
        rehash(2 * keys_.size());
      } else {
        keys_[h] = key;
        bricks_[h] = b;
      }
    }
    last_key = key;
    last_brick = b;
    const auto slot = static_cast<std::size_t>(b) * 64 + local(x, y, z);
    slot_of_[i] = static_cast<int32_t>(slot);
    ++brick_cells_[slot];
  }
  // Pass 2: number the cells brick by brick, bricks in Morton order, so
  // cells near in space are near in number (and in memory) whatever the
  // order of the points.
  order_.resize(brick_coords_.size());
  for (std::size_t b = 0; b < brick_coords_.size(); ++b) {
    const auto &bc = brick_coords_[b];
    constexpr int64_t off = int64_t{1} << 20;
    const auto u = [&](int a) {
      return static_cast<uint64_t>(bc[static_cast<std::size_t>(a)] + off);
    };
    order_[b] = {morton_spread3(u(0)) << 2 | morton_spread3(u(1)) << 1 | morton_spread3(u(2)),
                 static_cast<int32_t>(b)};
  }
  std::sort(order_.begin(), order_.end());
  coords_.clear();
  start_.clear();
  fill_.clear();
  max_occ_ = 0;
  int32_t start = 0;
  for (const auto &ob : order_)
    for (std::size_t l = 0; l < 64; ++l) {
      const auto b = static_cast<std::size_t>(ob.second);
      int32_t &bc = brick_cells_[b * 64 + l];
      if (bc == 0) {
        bc = -1;
        continue;
      }
      const auto &br = brick_coords_[b];
      coords_.push_back({br[0] * 4 + static_cast<int64_t>(l >> 4),
                         br[1] * 4 + static_cast<int64_t>((l >> 2) & 3),
                         br[2] * 4 + static_cast<int64_t>(l & 3)});
      start_.push_back(start);
      fill_.push_back(start);
      start += bc;
      max_occ_ = std::max(max_occ_, bc);
      bc = static_cast<int32_t>(coords_.size() - 1);
    }
  start_.push_back(start);
  // Pass 3: the entries, points of a cell in index order. With several
  // workers each takes a contiguous range of points and starts, in each
  // cell, after the points of the workers before it.
  entries_.resize(n);
  const bool with_disp = disp.size() == n;
  const std::size_t cells = coords_.size();
  auto put = [&](std::size_t i, int32_t c, int32_t k) {
    Entry &e = entries_[static_cast<std::size_t>(k)];
    e.p = positions[i];
    e.index = static_cast<int32_t>(i);
    e.d = with_disp ? disp[i] : glm::vec3(0.0f);
    e.cell = c;
  };
  workers.count = static_cast<int>(
      std::clamp<int64_t>(static_cast<int64_t>(n) / kMinPerWorker, 1, std::max(workers.count, 1)));
  const int64_t chunk = (static_cast<int64_t>(n) + workers - 1) / workers;
  if (workers <= 1) {
    for (std::size_t i = 0; i < n; ++i) {
      const int32_t c = brick_cells_[static_cast<std::size_t>(slot_of_[i])];
      put(i, c, fill_[static_cast<std::size_t>(c)]++);
    }
  } else {
    worker_fill_.assign(static_cast<std::size_t>(workers) * cells, 0);
    auto range = [&](int w) {
      return std::pair<std::size_t, std::size_t>{
          static_cast<std::size_t>(std::min<int64_t>(static_cast<int64_t>(n), w * chunk)),
          static_cast<std::size_t>(std::min<int64_t>(static_cast<int64_t>(n), (w + 1) * chunk))};
    };
    run_workers(workers, [&](int w) {
      int32_t *count = worker_fill_.data() + static_cast<std::size_t>(w) * cells;
      const auto [b, e] = range(w);
      for (std::size_t i = b; i < e; ++i)
        ++count[brick_cells_[static_cast<std::size_t>(slot_of_[i])]];
    });
    for (std::size_t c = 0; c < cells; ++c) {
      int32_t at = start_[c];
      for (int w = 0; w < workers; ++w) {
        int32_t &f = worker_fill_[static_cast<std::size_t>(w) * cells + c];
        const int32_t k = f;
        f = at;
        at += k;
      }
    }
    run_workers(workers, [&](int w) {
      int32_t *at = worker_fill_.data() + static_cast<std::size_t>(w) * cells;
      const auto [b, e] = range(w);
      for (std::size_t i = b; i < e; ++i) {
        const int32_t c = brick_cells_[static_cast<std::size_t>(slot_of_[i])];
        put(i, c, at[c]++);
      }
    });
  }
  boxes_.resize(cells);
  dest_boxes_.resize(cells);
  // Vector loads may run past the last entry (evolution control's cull).
  for (auto *v : {&cols_.x, &cols_.y, &cols_.z, &cols_.x2, &cols_.y2, &cols_.z2})
    v->resize(n + kColumnSlack);
  auto box_range = [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c < c1; ++c) {
      const Entry &first = entries_[static_cast<std::size_t>(start_[c])];
      Box b{first.p, first.p}, d{first.p + first.d, first.p + first.d};
      for (int32_t k = start_[c]; k < start_[c + 1]; ++k) {
        const Entry &e = entries_[static_cast<std::size_t>(k)];
        const glm::vec3 q = e.p + e.d;
        b.lo = glm::min(b.lo, e.p);
        b.hi = glm::max(b.hi, e.p);
        d.lo = glm::min(d.lo, q);
        d.hi = glm::max(d.hi, q);
        const auto u = static_cast<std::size_t>(k);
        cols_.x[u] = e.p.x, cols_.y[u] = e.p.y, cols_.z[u] = e.p.z;
        cols_.x2[u] = q.x, cols_.y2[u] = q.y, cols_.z2[u] = q.z;
      }
      boxes_[c] = b;
      dest_boxes_[c] = d;
    }
  };
  parallel_for(static_cast<int64_t>(cells), workers, [&](int64_t b, int64_t e, int) {
    box_range(static_cast<std::size_t>(b), static_cast<std::size_t>(e));
  });
}

void SpatialHash::around(int32_t c, AroundCache &cache, int32_t *out) const {
  const auto &cc = coords_[static_cast<std::size_t>(c)];
  const int64_t bx = cc[0] >> 2, by = cc[1] >> 2, bz = cc[2] >> 2;
  if (!cache.valid || cache.bx != bx || cache.by != by || cache.bz != bz) {
    cache.valid = true;
    cache.bx = bx, cache.by = by, cache.bz = bz;
    std::fill(std::begin(cache.bricks), std::end(cache.bricks), -2);
  }
  // Per axis, for offsets -1, 0, 1: the brick offset and the cell's place
  // in that brick.
  int64_t o[3][3], l[3][3];
  for (int a = 0; a < 3; ++a)
    for (int d = 0; d < 3; ++d) {
      const int64_t v = cc[static_cast<std::size_t>(a)] + d - 1;
      const int64_t home = a == 0 ? bx : a == 1 ? by : bz;
      o[a][d] = (v >> 2) - home;
      l[a][d] = v & 3;
    }
  int k = 0;
  for (int dx = 0; dx < 3; ++dx)
    for (int dy = 0; dy < 3; ++dy)
      for (int dz = 0; dz < 3; ++dz, ++k) {
        int32_t &b = cache.bricks[(o[0][dx] + 1) * 9 + (o[1][dy] + 1) * 3 + (o[2][dz] + 1)];
        if (b == -2)
          b = find_brick(bx + o[0][dx], by + o[1][dy], bz + o[2][dz]);
        out[k] =
            b < 0
                ? -1
                : brick_cells_[static_cast<std::size_t>(b) * 64 +
                               static_cast<std::size_t>(l[0][dx] << 4 | l[1][dy] << 2 | l[2][dz])];
      }
}

} // namespace velogrow
