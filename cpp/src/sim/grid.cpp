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

void SpatialHash::BrickTable::clear(std::size_t expected) {
  keys.assign(std::bit_ceil(std::max<std::size_t>(64, 2 * std::max(found.size(), expected))),
              kEmpty);
  ids.resize(keys.size());
  found.clear();
  coords.clear();
}

int32_t SpatialHash::BrickTable::find_or_add(uint64_t key, const std::array<int64_t, 3> &at) {
  const uint64_t mask = keys.size() - 1;
  uint64_t h = hash(key) & mask;
  while (keys[h] != kEmpty) {
    if (keys[h] == key)
      return ids[h];
    h = (h + 1) & mask;
  }
  const auto id = static_cast<int32_t>(found.size());
  found.push_back(key);
  coords.push_back(at);
  if (2 * found.size() <= keys.size()) {
    keys[h] = key;
    ids[h] = id;
    return id;
  }
  // Grow to stay at most half full.
  keys.assign(2 * keys.size(), kEmpty);
  ids.resize(keys.size());
  const uint64_t mask2 = keys.size() - 1;
  for (std::size_t k = 0; k < found.size(); ++k) {
    uint64_t g = hash(found[k]) & mask2;
    while (keys[g] != kEmpty)
      g = (g + 1) & mask2;
    keys[g] = found[k];
    ids[g] = static_cast<int32_t>(k);
  }
  return id;
}

void SpatialHash::build(std::span<const glm::vec3> positions, std::span<const glm::vec3> disp,
                        float cell, Workers workers) {
  cell_ = cell;
  inv_cell_ = 1.0f / cell;
  const std::size_t n = positions.size();
  // The tables are sized from the last build's brick count, growing while
  // filling when that was short.
  bricks_.clear(n / 64);
  slot_of_.resize(n);
  // Every pass but the numbering of cells is split among the workers, each
  // taking a contiguous range of points; the result does not depend on how
  // many there are.
  workers.count = static_cast<int>(
      std::clamp<int64_t>(static_cast<int64_t>(n) / kMinPerWorker, 1, std::max(workers.count, 1)));
  const auto nw = static_cast<std::size_t>(workers.count);
  const int64_t chunk = (static_cast<int64_t>(n) + workers - 1) / workers;
  auto range = [&](std::size_t w) {
    const auto at = [&](std::size_t k) {
      return static_cast<std::size_t>(
          std::min<int64_t>(static_cast<int64_t>(n), static_cast<int64_t>(k) * chunk));
    };
    return std::pair<std::size_t, std::size_t>{at(w), at(w + 1)};
  };
  // Pass 1: each worker finds the bricks of its points in a table of its
  // own, numbering them in the order it meets them, and counts its points
  // per slot (brick * 64 + place in the brick), a slot of its own numbering
  // kept in slot_of_.
  if (worker_bricks_.size() < nw)
    worker_bricks_.resize(nw);
  run_workers(workers, [&](int w) {
    WorkerBricks &t = worker_bricks_[static_cast<std::size_t>(w)];
    t.table.clear(0);
    t.count.clear();
    const auto [b, e] = range(static_cast<std::size_t>(w));
    uint64_t last_key = kEmpty;
    int32_t base = 0; // last brick's first slot
    for (std::size_t i = b; i < e; ++i) {
      const glm::vec3 &p = positions[i];
      const int64_t x = coord(p.x), y = coord(p.y), z = coord(p.z);
      const uint64_t key = pack(x >> 2, y >> 2, z >> 2);
      // Consecutive points mostly share a brick (Morton order).
      if (key != last_key) {
        base = t.table.find_or_add(key, {x >> 2, y >> 2, z >> 2}) * 64;
        if (t.count.size() < static_cast<std::size_t>(base) + 64)
          t.count.resize(static_cast<std::size_t>(base) + 64, 0);
        last_key = key;
      }
      const int32_t slot = base + static_cast<int32_t>(local(x, y, z));
      slot_of_[i] = slot;
      ++t.count[static_cast<std::size_t>(slot)];
    }
  });
  // Pass 2: the bricks, numbered in the order the points meet them.
  for (std::size_t w = 0; w < nw; ++w) {
    WorkerBricks &t = worker_bricks_[w];
    t.global.resize(t.table.found.size());
    for (std::size_t k = 0; k < t.table.found.size(); ++k)
      t.global[k] = bricks_.find_or_add(t.table.found[k], t.table.coords[k]);
  }
  const std::size_t num_bricks = bricks_.found.size();
  for (std::size_t w = 0; w < nw; ++w) {
    WorkerBricks &t = worker_bricks_[w];
    t.local.assign(num_bricks, -1);
    for (std::size_t k = 0; k < t.table.found.size(); ++k)
      t.local[static_cast<std::size_t>(t.global[k])] = static_cast<int32_t>(k);
  }
  // Pass 3: number the cells brick by brick, bricks in Morton order, so
  // cells near in space are near in number (and in memory) whatever the
  // order of the points; each worker's counts become where its points of
  // each cell go (after those of the workers before it).
  order_.resize(num_bricks);
  for (std::size_t b = 0; b < num_bricks; ++b) {
    const auto &bc = bricks_.coords[b];
    constexpr int64_t off = int64_t{1} << 20;
    const auto u = [&](int a) {
      return static_cast<uint64_t>(bc[static_cast<std::size_t>(a)] + off);
    };
    order_[b] = {morton_spread3(u(0)) << 2 | morton_spread3(u(1)) << 1 | morton_spread3(u(2)),
                 static_cast<int32_t>(b)};
  }
  std::sort(order_.begin(), order_.end());
  brick_cells_.assign(num_bricks * 64, -1);
  coords_.clear();
  start_.clear();
  max_occ_ = 0;
  int32_t start = 0;
  std::vector<int32_t *> counts(nw); // each worker's counts of one brick's cells
  for (const auto &ob : order_) {
    const auto b = static_cast<std::size_t>(ob.second);
    for (std::size_t w = 0; w < nw; ++w) {
      WorkerBricks &t = worker_bricks_[w];
      const int32_t lb = t.local[b];
      counts[w] = lb < 0 ? nullptr : t.count.data() + static_cast<std::size_t>(lb) * 64;
    }
    for (std::size_t l = 0; l < 64; ++l) {
      int32_t at = start;
      for (std::size_t w = 0; w < nw; ++w)
        if (counts[w]) {
          const int32_t k = counts[w][l];
          counts[w][l] = at;
          at += k;
        }
      if (at == start)
        continue;
      const auto &br = bricks_.coords[b];
      coords_.push_back({br[0] * 4 + static_cast<int64_t>(l >> 4),
                         br[1] * 4 + static_cast<int64_t>((l >> 2) & 3),
                         br[2] * 4 + static_cast<int64_t>(l & 3)});
      start_.push_back(start);
      max_occ_ = std::max(max_occ_, at - start);
      start = at;
      brick_cells_[b * 64 + l] = static_cast<int32_t>(coords_.size() - 1);
    }
  }
  start_.push_back(start);
  // Pass 4: the entries, points of a cell in index order.
  entries_.resize(n);
  const bool with_disp = disp.size() == n;
  const std::size_t cells = coords_.size();
  run_workers(workers, [&](int w) {
    WorkerBricks &t = worker_bricks_[static_cast<std::size_t>(w)];
    const auto [b, e] = range(static_cast<std::size_t>(w));
    for (std::size_t i = b; i < e; ++i) {
      const auto slot = static_cast<std::size_t>(slot_of_[i]);
      Entry &en = entries_[static_cast<std::size_t>(t.count[slot]++)];
      en.p = positions[i];
      en.index = static_cast<int32_t>(i);
      en.d = with_disp ? disp[i] : glm::vec3(0.0f);
      en.cell = brick_cells_[static_cast<std::size_t>(t.global[slot / 64]) * 64 + slot % 64];
    }
  });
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
  // Cells split among the workers by their points, not by their count.
  run_workers(workers, [&](int w) {
    const auto first_cell = [&](std::size_t k) {
      if (k >= nw)
        return cells;
      const auto at = static_cast<int32_t>(range(k).first);
      return static_cast<std::size_t>(std::lower_bound(start_.begin(), start_.end() - 1, at) -
                                      start_.begin());
    };
    const auto u = static_cast<std::size_t>(w);
    box_range(first_cell(u), first_cell(u + 1));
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
