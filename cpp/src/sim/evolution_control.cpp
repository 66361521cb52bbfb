#include "velogrow/sim/evolution_control.hpp"

#include <algorithm>
#include <bit>

#include <glm/common.hpp>
#include <glm/geometric.hpp>

#include "velogrow/geom/fan.hpp"
#include "velogrow/sim/candidate_filter.hpp"
#include "velogrow/sim/parallel.hpp"

namespace velogrow {

namespace {

constexpr float kFarAway = 1e18f; // its square is still finite
static_assert(SpatialHash::kColumnSlack >= kCandidateSlack);

// The gather culls its cells against the box of a cell's destinations, so
// it is complete only for a destination inside that box (the retry without
// relaxation may leave it).
bool inside(const SpatialHash::Box &b, glm::vec3 q) {
  return q.x >= b.lo.x && q.y >= b.lo.y && q.z >= b.lo.z && q.x <= b.hi.x && q.y <= b.hi.y &&
         q.z <= b.hi.z;
}

// Whether the fan of x, moving from the positions P to those of `to` (x to
// o1), turns a triangle over or folds through itself where it did not (a
// fan that does not move does neither). Out of line: the fold guard calls it
// only for a fan that is not a graph over the centre's normal.
template <class To>
[[gnu::noinline]] bool fan_goes_wrong(const Surface &s, int32_t x, const glm::vec3 *P, glm::vec3 o1,
                                      To to) {
  const auto r = s.ring(x);
  const int v = static_cast<int>(r.size());
  const bool closed = !s.is_boundary(x);
  const int faces = closed ? v : v - 1;
  glm::vec3 now[kMaxValence], then[kMaxValence];
  const glm::vec3 o0 = P[x];
  bool moved = o0 != o1;
  for (int k = 0; k < v; ++k) {
    now[k] = P[r[k]];
    then[k] = to(r[k]);
    moved |= now[k] != then[k];
  }
  if (!moved)
    return false;
  for (int f = 0; f < faces; ++f) {
    const int f1 = f + 1 == v ? 0 : f + 1;
    if (glm::dot(glm::cross(now[f] - o0, now[f1] - o0), glm::cross(then[f] - o1, then[f1] - o1)) <
        0.0f)
      return true;
  }
  return faces >= 3 && !fan_is_graph_over(o1, then, v, closed, s.normals()[x]) &&
         fan_folds_through_itself(o1, then, v, closed, &o0, now);
}

} // namespace

int64_t controlled_move(Surface &s, std::span<const glm::vec3> disp, const glm::vec3 *vel_only,
                        const SpatialHash &grid, float reach, float floor, float max_move,
                        Workers workers, EvolutionScratch &scratch, std::vector<uint8_t> &held,
                        std::vector<int32_t> *to_scan) {
  const float floor2 = floor * floor;
  const float radius = reach + max_move;
  const float far2 = radius * radius;
  const float cull2 = far2 * 1.001f;
  // Margins of the fast path's conservative tests.
  const float reach2m = reach * reach * kCandidateMargin;
  const float reach_cull2 = reach * reach * 1.001f;
  const float gather_r = reach + 2.0f * max_move;
  // The gather reads the 3 x 3 x 3 cells around a cell: complete only when
  // cells are wider than the gather radius (they are unless a cell size was
  // set below it, or relaxation moved a point further than reach).
  const bool fast = gather_r * 1.001f < grid.cell_size();
  const CandidateKernels kernels = pick_candidate_kernels();
  const int32_t n = s.num_points();
  const glm::vec3 *Pp = s.positions().data();
  const glm::vec3 *Np = s.normals().data();
  auto &next = scratch.next;
  next.resize(static_cast<std::size_t>(n));
  held.assign(static_cast<std::size_t>(n), 0);
  const float reach2 = reach * reach;
  const uint64_t gen = ++scratch.generation;
  if (scratch.marks2.size() < static_cast<std::size_t>(workers))
    scratch.marks2.resize(static_cast<std::size_t>(workers));
  if (scratch.gathers.size() < static_cast<std::size_t>(workers))
    scratch.gathers.resize(static_cast<std::size_t>(workers));
  if (scratch.recheck_lists.size() < static_cast<std::size_t>(workers))
    scratch.recheck_lists.resize(static_cast<std::size_t>(workers));
  for (auto &l : scratch.recheck_lists)
    l.clear();
  if (scratch.held_lists.size() < static_cast<std::size_t>(workers))
    scratch.held_lists.resize(static_cast<std::size_t>(workers));
  for (auto &l : scratch.held_lists)
    l.clear();
  if (scratch.scan_lists.size() < static_cast<std::size_t>(workers))
    scratch.scan_lists.resize(static_cast<std::size_t>(workers));
  for (auto &l : scratch.scan_lists)
    l.clear();
  // Edges the fold guard finds within this band after the move need no
  // second look (the margin covers rounding: the guard and the scan subtract
  // the same positions).
  const float rmin = s.params().r_min, rmax = s.params().r_max;
  const float in_lo2 = rmin * rmin * 1.00001f, in_hi2 = rmax * rmax * 0.99999f;
  const auto entries = grid.entries();

  // Which points move, a byte each: points at rest look at their ring's.
  auto &moves = scratch.moves;
  moves.resize(static_cast<std::size_t>(n));
  parallel_for(n, workers, [&](int64_t b, int64_t e, int) {
    for (int64_t i = b; i < e; ++i) {
      const glm::vec3 d = disp[static_cast<std::size_t>(i)];
      moves[static_cast<std::size_t>(i)] = d.x != 0.0f || d.y != 0.0f || d.z != 0.0f;
    }
  });

  // Points are visited cell by cell (the grid's order): the cells a query
  // touches are then shared by the points of one cell and stay in cache.
  // Each point's outcome depends only on the state at the start of the
  // substep, so the order changes nothing.
  parallel_for(n, workers, [&](int64_t b, int64_t e, int w) {
    auto &mark2 = scratch.marks2[static_cast<std::size_t>(w)];
    auto &held_list = scratch.held_lists[static_cast<std::size_t>(w)];
    auto &recheck_list = scratch.recheck_lists[static_cast<std::size_t>(w)];
    auto &scan_list = scratch.scan_lists[static_cast<std::size_t>(w)];
    if (mark2.size() < static_cast<std::size_t>(n))
      mark2.resize(static_cast<std::size_t>(n), 0);
    int32_t cur_cell = -1;
    int64_t cx = 0, cy = 0, cz = 0;
    int32_t around[27]; // cells around cur_cell
    SpatialHash::AroundCache bricks;
    auto &g = scratch.gathers[static_cast<std::size_t>(w)];
    int m = 0; // gathered candidates of cur_cell
    // Gathers, structure of arrays, every point that could hold a move of
    // a point of cur_cell: judge holds only a point o that is, or is going
    // to be, within reach of the destination q, so cells whose points and
    // destinations all lie further than reach from the box of cur_cell's
    // destinations are left out (with a margin for rounding), and so is
    // each remaining point whose position and destination lie that far.
    // The cells of a z column of one brick are consecutive, so their points
    // are culled as one run.
    const auto &cols = grid.columns();
    const CandidateColumns src{cols.x.data(),  cols.y.data(),  cols.z.data(),
                               cols.x2.data(), cols.y2.data(), cols.z2.data()};
    auto gather = [&](EvolutionScratch::Gather &gb, int32_t *cells) {
      const SpatialHash::Box &own = grid.dest_box(cur_cell);
      grid.around(cur_cell, bricks, cells);
      int count = 0;
      int32_t run0 = 0, run1 = 0; // the run being collected
      auto flush = [&] {
        const int32_t len = run1 - run0;
        if (len <= 0)
          return;
        gb.reserve(static_cast<std::size_t>(count + len + kCandidateSlack + kCandidatePad));
        count = kernels.cull(src, run0, run1, own.lo, own.hi, reach_cull2,
                             {gb.x.data(), gb.y.data(), gb.z.data(), gb.x2.data(), gb.y2.data(),
                              gb.z2.data(), gb.entry.data()},
                             count);
      };
      for (int t = 0; t < 27; ++t) {
        const int32_t c = cells[t];
        if (c < 0)
          continue;
        // A candidate can hold a move only if it, or where it is going,
        // comes within reach of the destination: cull against the union of
        // the cell's positions and destinations.
        const SpatialHash::Box &bp = grid.cell_box(c), &bd = grid.dest_box(c);
        const glm::vec3 lo = glm::min(bp.lo, bd.lo), hi = glm::max(bp.hi, bd.hi);
        const glm::vec3 gap = glm::max(glm::max(lo - own.hi, own.lo - hi), glm::vec3(0.0f));
        if (glm::dot(gap, gap) > reach_cull2)
          continue;
        const int32_t k0 = grid.cell_begin(c), k1 = grid.cell_begin(c + 1);
        if (k0 != run1) {
          flush();
          run0 = k0;
        }
        run1 = k1;
      }
      flush();
      // Pad to a multiple of kCandidatePad with points too far to be flagged.
      gb.reserve(static_cast<std::size_t>(count + kCandidatePad));
      for (int k = count; k % kCandidatePad != 0; ++k) {
        const auto u = static_cast<std::size_t>(k);
        gb.x[u] = gb.y[u] = gb.z[u] = gb.x2[u] = gb.y2[u] = gb.z2[u] = kFarAway;
        gb.entry[u] = -1;
      }
      return (count + kCandidatePad - 1) / kCandidatePad * kCandidatePad;
    };
    for (int64_t kk = b; kk < e; ++kk) {
      const SpatialHash::Entry &me = entries[static_cast<std::size_t>(kk)];
      const int32_t i = me.index;
      const glm::vec3 p = me.p;
      const glm::vec3 d = me.d;
      // Points come in cell order, not index order: fetch ahead the ring
      // and the normal (fetching the ring's corners too gained nothing).
      if (kk + 8 < e) {
        const int32_t j = entries[static_cast<std::size_t>(kk + 8)].index;
        __builtin_prefetch(s.ring(j).data());
        __builtin_prefetch(Np + j);
        __builtin_prefetch(next.data() + j, 1);
      }
      next[static_cast<std::size_t>(i)] = p;
      if (d.x == 0.0f && d.y == 0.0f && d.z == 0.0f) {
        if (to_scan)
          scan_list.push_back(i);
        // At rest, i checks no move of its own, but its fan moves with its
        // ring; one that may go wrong is looked at in the fix-up below,
        // where its ring's moves are final. (Most points at rest have a
        // ring at rest: a look at the ring's moves alone settles those.)
        uint8_t ring_moves = 0;
        for (int32_t y : s.ring(i))
          ring_moves |= moves[static_cast<std::size_t>(y)];
        if (ring_moves && fan_goes_wrong(s, i, Pp, p, [&](int32_t y) {
              return Pp[y] + disp[static_cast<std::size_t>(y)];
            }))
          recheck_list.push_back(i);
        continue;
      }
      if (me.cell != cur_cell) {
        cur_cell = me.cell;
        const auto &cc = grid.cell_coords(cur_cell);
        cx = cc[0], cy = cc[1], cz = cc[2];
        if (fast)
          m = gather(g, around);
        else
          grid.around(cur_cell, bricks, around);
      }
      const auto r = s.ring(i);
      const int v = static_cast<int>(r.size());
      const int faces = s.is_boundary(i) ? v - 1 : v;
      const uint64_t stamp = (gen << 32) | static_cast<uint32_t>(i);
      const glm::vec3 ni = Np[i];
      bool ring2_marked = false; // the 2-ring is marked on first need
      auto mark_ring2 = [&] {
        if (ring2_marked)
          return;
        ring2_marked = true;
        mark2[static_cast<std::size_t>(i)] = stamp;
        for (int32_t x : r)
          for (int32_t y : s.ring(x))
            mark2[static_cast<std::size_t>(y)] = stamp;
      };
      int why = 0; // 1 fold, 2 reach, 3 linked floor
      glm::vec3 q;
      float edge_lo2 = 0.0f, edge_hi2 = 0.0f; // i's edges where both ends go
      auto judge = [&](const SpatialHash::Entry &oe) __attribute__((always_inline)) {
        const int32_t o = oe.index;
        const glm::vec3 po = oe.p;
        const glm::vec3 d1 = po - q;
        const float now2 = glm::dot(d1, d1);
        // Cheap reject: o moves at most max_move, so beyond reach + max_move
        // it cannot come within reach.
        if (now2 >= far2 || o == i)
          return true;
        const glm::vec3 dp = po - p;
        const float old2 = glm::dot(dp, dp);
        const glm::vec3 po2 = po + oe.d;
        const glm::vec3 d2 = po2 - q;
        const float next2 = glm::dot(d2, d2);
        const float near2 = std::min(now2, next2);
        if (near2 >= reach2 || near2 >= old2)
          return true; // out of reach, or not approaching
        bool local = std::find(r.begin(), r.end(), o) != r.end(); // 1-ring
        if (!local && glm::dot(Np[o], ni) > 0.0f) {
          // Within three edges and facing the same side: the same sheet.
          // (Three short edges of a fine patch can span less than reach.)
          mark_ring2();
          local = mark2[static_cast<std::size_t>(o)] == stamp;
          for (int32_t x : s.ring(o)) {
            if (local)
              break;
            local = mark2[static_cast<std::size_t>(x)] == stamp;
          }
        }
        if (!local) {
          why = 2;
          return false; // another part of the surface: stay out of reach
        }
        // Locally connected points move together; judge them where both
        // are going, and let them come as close as `floor` (resampling
        // fuses them below r_min). Judging them also where the other is
        // now holds points needlessly while a surface inflates.
        if (next2 >= floor2 || next2 >= old2)
          return true;
        why = 3;
        return false;
      };
      auto allowed = [&](const glm::vec3 &dest) {
        // Fold guard: none of i's triangles may turn over, judged where its
        // corners are going (judging against the corners' old positions
        // holds points of thin triangles that simply move with their
        // neighbours), nor may two of them fold through each other where
        // they did not (fan.hpp; looked at only when the fan, where it is
        // going, is not a graph over n_i).
        // Each corner is read once: the second corner of one triangle is
        // the first of the next.
        float l2_then = 0.0f; // |then|^2 of the corner last read
        auto corner = [&](int32_t k, glm::vec3 &now, glm::vec3 &then) {
          const glm::vec3 c = Pp[k];
          now = c - p;
          then = c + disp[static_cast<std::size_t>(k)] - dest;
          const float l2 = glm::dot(then, then);
          l2_then = l2;
          edge_lo2 = std::min(edge_lo2, l2);
          edge_hi2 = std::max(edge_hi2, l2);
        };
        edge_lo2 = faces > 0 ? in_hi2 : 0.0f; // no triangle: look again
        edge_hi2 = 0.0f;
        glm::vec3 a(0.0f), a2(0.0f);
        if (faces > 0)
          corner(r[0], a, a2);
        FanGraphTest graph(ni, a2, l2_then);
        for (int k = 0; k < faces; ++k) {
          glm::vec3 c, c2;
          const bool closing = k + 1 == v;
          corner(r[closing ? 0 : k + 1], c, c2);
          const glm::vec3 n2 = glm::cross(a2, c2);
          if (glm::dot(glm::cross(a, c), n2) <= 0.0f) {
            why = 1;
            return false;
          }
          graph.add(n2, c2, l2_then, closing);
          a = c, a2 = c2;
        }
        const bool closed = faces == v;
        if (faces >= 3 && !graph.holds(closed) && fan_goes_wrong(s, i, Pp, dest, [&](int32_t y) {
              return Pp[y] + disp[static_cast<std::size_t>(y)];
            })) {
          why = 1;
          return false;
        }
        q = dest;
        // Fast path: flag, without branches, the gathered points that could
        // hold i (the test of judge below with a margin for rounding); judge
        // only those. Only when one of them holds i is the exact query run,
        // which decides (and in its order, names the reason).
        if (fast && inside(grid.dest_box(cur_cell), q)) {
          const CandidateQuery args{g.x.data(),  g.y.data(), g.z.data(), g.x2.data(), g.y2.data(),
                                    g.z2.data(), m,          q,          p,           reach2m};
          if (!kernels.flag(args, g.bits.data()))
            return true;
          bool clear = true;
          for (int w = 0; w < (m + 63) / 64 && clear; ++w)
            for (uint64_t bits = g.bits[static_cast<std::size_t>(w)]; bits && clear;
                 bits &= bits - 1) {
              const int k = w * 64 + std::countr_zero(bits);
              clear =
                  judge(entries[static_cast<std::size_t>(g.entry[static_cast<std::size_t>(k)])]);
            }
          if (clear)
            return true;
          why = 0;
        }
        // The cells of the query box, relative to p's cell; when they lie in
        // the 3 x 3 x 3 block around it (the usual case: cells are wider
        // than the query radius plus a move), the block's cells are looked
        // up once per cell of points. Same cells, same order either way.
        const int64_t x0 = grid.coord(q.x - radius) - cx, x1 = grid.coord(q.x + radius) - cx;
        const int64_t y0 = grid.coord(q.y - radius) - cy, y1 = grid.coord(q.y + radius) - cy;
        const int64_t z0 = grid.coord(q.z - radius) - cz, z1 = grid.coord(q.z + radius) - cz;
        if (x0 < -1 || y0 < -1 || z0 < -1 || x1 > 1 || y1 > 1 || z1 > 1)
          return grid.for_each_near(q, radius, judge);
        for (int64_t x = x0; x <= x1; ++x)
          for (int64_t y = y0; y <= y1; ++y)
            for (int64_t z = z0; z <= z1; ++z) {
              const int32_t c = around[(x + 1) * 9 + (y + 1) * 3 + (z + 1)];
              if (c < 0)
                continue;
              // Skip a cell whose points all lie clearly beyond the query
              // radius (judge would pass each of them; the margin covers
              // rounding).
              const SpatialHash::Box &bx = grid.cell_box(c);
              if (box_distance2(q, bx.lo, bx.hi) > cull2)
                continue;
              for (int32_t k = grid.cell_begin(c), ke = grid.cell_begin(c + 1); k < ke; ++k)
                if (!judge(entries[static_cast<std::size_t>(k)]))
                  return false;
            }
        return true;
      };
      // Relaxation is optional: if the full move is refused, try the
      // velocity alone before holding the point.
      const glm::vec3 full = p + d;
      bool ok = allowed(full);
      glm::vec3 dest = full;
      if (!ok && vel_only) {
        const glm::vec3 dv = vel_only[static_cast<std::size_t>(i)];
        if (dv != d && (dv.x != 0.0f || dv.y != 0.0f || dv.z != 0.0f)) {
          dest = p + dv;
          ok = allowed(dest);
        }
      }
      if (ok) {
        next[static_cast<std::size_t>(i)] = dest;
        if (dest != full)
          recheck_list.push_back(i);
      } else {
        held[static_cast<std::size_t>(i)] = static_cast<uint8_t>(why);
        held_list.push_back(i);
      }
      // A held point's edges are not where its neighbours' guards had them,
      // nor are those of one that moved by its velocity alone (two such
      // neighbours each had the other at its full move); a point that made
      // its full move has its edges where its own guard had them.
      if (to_scan && (!ok || dest != full || edge_lo2 < in_lo2 || edge_hi2 > in_hi2))
        scan_list.push_back(i);
    }
  });
  int64_t total = 0;
  for (const auto &l : scratch.held_lists)
    total += static_cast<int64_t>(l.size());
  // Each move was judged with its neighbours where they were going; for
  // those that were held, or moved by their velocity alone (off plan), two
  // more rules hold until nothing changes:
  //   - a point must not end within `floor` of a held neighbour it was
  //     judged against where that neighbour was going: it is held too;
  //   - a fan with an off-plan point, or the fan of a point at rest that
  //     may go wrong (above), must not, where its points now go, turn a
  //     triangle over or fold through itself where it did not: its centre
  //     and ring are then all held, which puts the fan back.
  // Holding is monotone, and the points are visited in index order, so the
  // result does not depend on the thread count; only the fans around newly
  // held points are looked at again.
  auto &cand = scratch.candidates;
  auto &fresh = scratch.fresh;
  cand.clear();
  auto add_fan = [&](int32_t o) {
    cand.push_back(o);
    for (int32_t x : s.ring(o))
      cand.push_back(x);
  };
  auto &patches = scratch.patches;
  patches.clear();
  for (const auto &lists : {&scratch.held_lists, &scratch.recheck_lists})
    for (const auto &l : *lists)
      for (int32_t o : l) {
        add_fan(o);
        patches.push_back(o);
      }
  auto moving = [&](int32_t x) {
    return !held[static_cast<std::size_t>(x)] && next[static_cast<std::size_t>(x)] != Pp[x];
  };
  auto hold = [&](int32_t x, uint8_t why) {
    held[static_cast<std::size_t>(x)] = why;
    next[static_cast<std::size_t>(x)] = Pp[x];
    ++total;
    fresh.push_back(x);
    patches.push_back(x);
    if (to_scan)
      scratch.scan_lists[0].push_back(x);
  };
  // A patch around a point off plan -- the triangles of the fans within two
  // edges of it -- must not, where its points now go, have two triangles
  // sharing no corner pass through each other where they did not: the
  // moving corners of both are held. (The rules above see points and single
  // fans; under strong strain, a fan next to a held point was still pushed
  // through its neighbour's.)
  auto &todo = scratch.todo, &hits = scratch.hits;
  auto check_patches = [&] {
    todo.swap(patches);
    patches.clear();
    std::sort(todo.begin(), todo.end());
    todo.erase(std::unique(todo.begin(), todo.end()), todo.end());
    fresh.clear();
    for (int32_t c : todo) {
      hits.clear();
      patch_crossings(s, c, Pp, next.data(), scratch.nearby, hits);
      for (int32_t x : hits)
        if (moving(x))
          hold(x, 1);
    }
    for (int32_t o : fresh)
      add_fan(o);
  };
  while (!cand.empty() || !patches.empty()) {
    if (cand.empty()) {
      check_patches();
      continue;
    }
    std::sort(cand.begin(), cand.end());
    cand.erase(std::unique(cand.begin(), cand.end()), cand.end());
    fresh.clear();
    for (int32_t i : cand) {
      if (moving(i)) {
        const glm::vec3 q = next[static_cast<std::size_t>(i)];
        for (int32_t o : s.ring(i)) {
          if (!held[static_cast<std::size_t>(o)])
            continue;
          const glm::vec3 a = Pp[o] - q, b = Pp[o] - Pp[i];
          const float now2 = glm::dot(a, a);
          if (now2 < floor2 && now2 < glm::dot(b, b)) {
            hold(i, 4);
            break;
          }
        }
      }
      if (fan_goes_wrong(s, i, Pp, next[static_cast<std::size_t>(i)],
                         [&](int32_t y) { return next[static_cast<std::size_t>(y)]; })) {
        if (moving(i))
          hold(i, 1);
        for (int32_t x : s.ring(i))
          if (moving(x))
            hold(x, 1);
      }
    }
    cand.clear();
    for (int32_t o : fresh)
      add_fan(o);
  }
  auto &Pm = s.positions();
  parallel_for(n, workers, [&](int64_t b, int64_t e, int) {
    for (int64_t i = b; i < e; ++i)
      Pm[static_cast<int32_t>(i)] = next[static_cast<std::size_t>(i)];
  });
  if (to_scan) {
    to_scan->clear();
    for (const auto &l : scratch.scan_lists)
      to_scan->insert(to_scan->end(), l.begin(), l.end());
  }
  return total;
}

} // namespace velogrow
