#include "velogrow/sim/evolution_control.hpp"

#include <algorithm>

#include <glm/geometric.hpp>

#include "velogrow/sim/parallel.hpp"

namespace velogrow {

int64_t controlled_move(Surface &s, std::span<const glm::vec3> disp, const glm::vec3 *vel_only,
                        const SpatialHash &grid, float reach, float floor, float max_move,
                        int workers, EvolutionScratch &scratch, std::vector<uint8_t> &held) {
  const float floor2 = floor * floor;
  const float far2 = (reach + max_move) * (reach + max_move);
  const int32_t n = s.num_points();
  const auto &P = s.positions();
  const auto &N = s.normals();
  std::vector<glm::vec3> next(static_cast<std::size_t>(n));
  held.assign(static_cast<std::size_t>(n), 0);
  const float reach2 = reach * reach;
  const uint64_t gen = ++scratch.generation;
  if (scratch.marks.size() < static_cast<std::size_t>(workers))
    scratch.marks.resize(static_cast<std::size_t>(workers));
  if (scratch.marks2.size() < static_cast<std::size_t>(workers))
    scratch.marks2.resize(static_cast<std::size_t>(workers));
  std::vector<int64_t> held_count(static_cast<std::size_t>(workers), 0);

  parallel_for(n, workers, [&](int64_t b, int64_t e, int w) {
    auto &mark = scratch.marks[static_cast<std::size_t>(w)];
    auto &mark2 = scratch.marks2[static_cast<std::size_t>(w)];
    if (mark.size() < static_cast<std::size_t>(n))
      mark.resize(static_cast<std::size_t>(n), 0);
    if (mark2.size() < static_cast<std::size_t>(n))
      mark2.resize(static_cast<std::size_t>(n), 0);
    for (int64_t ii = b; ii < e; ++ii) {
      const auto i = static_cast<int32_t>(ii);
      const glm::vec3 p = P[i];
      const glm::vec3 d = disp[static_cast<std::size_t>(i)];
      next[static_cast<std::size_t>(i)] = p;
      if (d.x == 0.0f && d.y == 0.0f && d.z == 0.0f)
        continue;
      const auto r = s.ring(i);
      const int v = static_cast<int>(r.size());
      const int faces = s.is_boundary(i) ? v - 1 : v;
      const uint64_t stamp = (gen << 32) | static_cast<uint32_t>(i);
      for (int32_t x : r)
        mark[static_cast<std::size_t>(x)] = stamp;
      const glm::vec3 ni = N[i];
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
      auto allowed = [&](const glm::vec3 &q) {
        // Fold guard: none of i's triangles may turn over, judged where its
        // corners are going (judging against the corners' old positions
        // holds points of thin triangles that simply move with their
        // neighbours).
        for (int k = 0; k < faces; ++k) {
          const std::size_t ka = static_cast<std::size_t>(r[k]);
          const std::size_t kc = static_cast<std::size_t>(r[(k + 1) % v]);
          const glm::vec3 a = P[r[k]], c = P[r[(k + 1) % v]];
          const glm::vec3 a2 = a + disp[ka], c2 = c + disp[kc];
          if (glm::dot(glm::cross(a - p, c - p), glm::cross(a2 - q, c2 - q)) <= 0.0f) {
            why = 1;
            return false;
          }
        }
        return grid.for_each_near(q, reach + max_move, [&](int32_t o, const glm::vec3 &po) {
          if (o == i)
            return true;
          const glm::vec3 d1 = po - q;
          const float now2 = glm::dot(d1, d1);
          // Cheap reject before touching o's other arrays: o moves at most
          // max_move, so beyond reach + max_move it cannot come within reach.
          if (now2 >= far2)
            return true;
          const glm::vec3 dp = po - p;
          const float old2 = glm::dot(dp, dp);
          const glm::vec3 po2 = po + disp[static_cast<std::size_t>(o)];
          const glm::vec3 d2 = po2 - q;
          const float next2 = glm::dot(d2, d2);
          const float near2 = std::min(now2, next2);
          if (near2 >= reach2 || near2 >= old2)
            return true; // out of reach, or not approaching
          bool local = mark[static_cast<std::size_t>(o)] == stamp; // 1-ring
          if (!local && glm::dot(N[o], ni) > 0.0f) {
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
        });
      };
      // Relaxation is optional: if the full move is refused, try the
      // velocity alone before holding the point.
      const glm::vec3 q = p + d;
      bool ok = allowed(q);
      glm::vec3 dest = q;
      if (!ok && vel_only) {
        const glm::vec3 dv = vel_only[static_cast<std::size_t>(i)];
        if (dv != d && (dv.x != 0.0f || dv.y != 0.0f || dv.z != 0.0f)) {
          dest = p + dv;
          ok = allowed(dest);
        }
      }
      if (ok)
        next[static_cast<std::size_t>(i)] = dest;
      else {
        held[static_cast<std::size_t>(i)] = static_cast<uint8_t>(why);
        ++held_count[static_cast<std::size_t>(w)];
      }
    }
  });
  int64_t total = 0;
  for (auto c : held_count)
    total += c;
  // A point judged against where a linked neighbour was going must not end
  // within `floor` of it when that neighbour was held after all; hold such
  // points too, in index order until nothing changes (deterministic).
  for (int pass = 0; pass < 16 && total > 0; ++pass) {
    bool changed = false;
    for (int32_t i = 0; i < n; ++i) {
      if (held[static_cast<std::size_t>(i)] || next[static_cast<std::size_t>(i)] == P[i])
        continue;
      const glm::vec3 q = next[static_cast<std::size_t>(i)];
      for (int32_t o : s.ring(i)) {
        if (!held[static_cast<std::size_t>(o)])
          continue;
        const glm::vec3 a = P[o] - q, b = P[o] - P[i];
        const float now2 = glm::dot(a, a);
        if (now2 < floor2 && now2 < glm::dot(b, b)) {
          held[static_cast<std::size_t>(i)] = 4;
          next[static_cast<std::size_t>(i)] = P[i];
          ++total;
          changed = true;
          break;
        }
      }
    }
    if (!changed)
      break;
  }
  auto &Pm = s.positions();
  for (int32_t i = 0; i < n; ++i)
    Pm[i] = next[static_cast<std::size_t>(i)];
  return total;
}

} // namespace velogrow
