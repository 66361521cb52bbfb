#pragma once
// Surface evolution control (thesis 4.2), by neighbourhood instead of cells.
//
// The thesis lets a point enter a cell only if the cell is empty or holds a
// point linked to the point's own cell; a point alone in its cell then cannot
// enter a cell holding only its neighbours' neighbours and is held for no
// reason. The rule here keeps the guarantee -- no point comes within `reach`
// of a part of the surface it is not locally connected to -- and judges the
// destination by topology:
//
//   A move of point i from p to p' is refused (i is "held" for this
//   substep) if it turns one of i's triangles over (fold guard), or if i
//   approaches a point q (|q - p'| < |q - p|, with q taken both where it is
//   and where it is about to move) that is
//     - not locally connected and comes within `reach`, or
//     - locally connected -- in i's 1-ring, or within three edges of i with a
//       normal facing the same side (n_i . n_q > 0) -- and comes within
//       `floor`.
//   The second clause stops linked points from passing through each other
//   under compression before resampling can fuse them.
//
// Moves are judged against the state at the start of the substep (Jacobi
// order), so the result does not depend on the order or thread count.
// Because every point is checked against where its neighbours are and where
// they are going, two unrelated points never end closer than
// reach - max_move, and an edge never shrinks below `floor` by motion.
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "velogrow/sim/grid.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Per-worker scratch for controlled_move (stamp arrays), kept across calls.
struct EvolutionScratch {
  std::vector<std::vector<uint64_t>> marks, marks2;
  uint64_t generation = 0;
};

/// Moves each point by disp[i] unless the rule above holds it; max_move
/// bounds |disp[i]|. vel_only (may be null) is the displacement without
/// relaxation, tried when the full one is refused. `grid` must
/// hold the current positions. Writes held[i]: 0 moved, 1 fold guard, 2 out of
/// reach of another part, 3 linked floor, 4 linked floor against a held
/// neighbour. Returns the number
/// of held points.
int64_t controlled_move(Surface &s, std::span<const glm::vec3> disp, const glm::vec3 *vel_only,
                        const SpatialHash &grid, float reach, float floor, float max_move,
                        int workers, EvolutionScratch &scratch, std::vector<uint8_t> &held);

} // namespace velogrow
