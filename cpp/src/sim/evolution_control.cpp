#include "velogrow/sim/evolution_control.hpp"

#include <algorithm>

#include <glm/geometric.hpp>

#include "velogrow/sim/parallel.hpp"

namespace velogrow {

int64_t controlled_move(Surface &s, std::span<const glm::vec3> disp, const SpatialHash &grid,
                        float reach, float floor, float max_move, int workers,
                        EvolutionScratch &scratch, std::vector<uint8_t> &held) {
  const float floor2 = floor * floor;
  const int32_t n = s.num_points();
  const auto &P = s.positions();
  const auto &N = s.normals();
  std::vector<glm::vec3> next(static_cast<std::size_t>(n));
  held.assign(static_cast<std::size_t>(n), 0);
  const float reach2 = reach * reach;
  const uint64_t gen = ++scratch.generation;
  if (scratch.marks.size() < static_cast<std::size_t>(workers))
    scratch.marks.resize(static_cast<std::size_t>(workers));
  std::vector<int64_t> held_count(static_cast<std::size_t>(workers), 0);

  parallel_for(n, workers, [&](int64_t b, int64_t e, int w) {
    auto &mark = scratch.marks[static_cast<std::size_t>(w)];
    if (mark.size() < static_cast<std::size_t>(n))
      mark.resize(static_cast<std::size_t>(n), 0);
    for (int64_t ii = b; ii < e; ++ii) {
      const auto i = static_cast<int32_t>(ii);
      const glm::vec3 p = P[i];
      const glm::vec3 d = disp[static_cast<std::size_t>(i)];
      next[static_cast<std::size_t>(i)] = p;
      if (d.x == 0.0f && d.y == 0.0f && d.z == 0.0f)
        continue;
      const glm::vec3 q = p + d;
      const auto r = s.ring(i);
      const int v = static_cast<int>(r.size());
      bool ok = true;
      // Fold guard: none of i's triangles may turn over.
      const int faces = s.is_boundary(i) ? v - 1 : v;
      for (int k = 0; k < faces && ok; ++k) {
        const glm::vec3 a = P[r[k]], c = P[r[(k + 1) % v]];
        ok = glm::dot(glm::cross(a - p, c - p), glm::cross(a - q, c - q)) > 0.0f;
      }
      if (ok) {
        const uint64_t stamp = (gen << 32) | static_cast<uint32_t>(i);
        for (int32_t x : r)
          mark[static_cast<std::size_t>(x)] = stamp;
        const glm::vec3 ni = N[i];
        // Candidates are judged at their current and at their proposed
        // position, so two points approaching each other in one substep are
        // both held (Jacobi order would otherwise let both move).
        ok = grid.for_each_near(q, reach + max_move, [&](int32_t o, const glm::vec3 &po) {
          if (o == i)
            return true;
          const glm::vec3 po2 = po + disp[static_cast<std::size_t>(o)];
          const glm::vec3 dp = po - p;
          const float old2 = glm::dot(dp, dp);
          const glm::vec3 d1 = po - q, d2 = po2 - q;
          const float near2 = std::min(glm::dot(d1, d1), glm::dot(d2, d2));
          if (near2 >= reach2 || near2 >= old2)
            return true; // out of reach, or not approaching
          bool local = mark[static_cast<std::size_t>(o)] == stamp; // 1-ring
          if (!local && glm::dot(N[o], ni) > 0.0f)
            for (int32_t x : s.ring(o))
              if (mark[static_cast<std::size_t>(x)] == stamp) {
                local = true; // 2-ring, same side
                break;
              }
          // Locally connected points may come as close as `floor` (then
          // resampling fuses them); anything else must stay out of reach.
          return local && near2 >= floor2;
        });
      }
      if (ok)
        next[static_cast<std::size_t>(i)] = q;
      else {
        held[static_cast<std::size_t>(i)] = 1;
        ++held_count[static_cast<std::size_t>(w)];
      }
    }
  });
  auto &Pm = s.positions();
  for (int32_t i = 0; i < n; ++i)
    Pm[i] = next[static_cast<std::size_t>(i)];
  int64_t total = 0;
  for (auto c : held_count)
    total += c;
  return total;
}

} // namespace velogrow
