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
//   substep) if it turns one of i's triangles over or makes two of them
//   fold through each other (fold guard; geom/fan.hpp), or if i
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
//
// Evaluation (the rule itself is above): points are visited cell by cell.
// For each cell, the points that could matter to any of its points (those
// whose position or destination lies within reach of the box of the cell's
// destinations) are gathered once into flat arrays; a branch-free pass over
// them sets a bit for each that passes the distance and approach tests, with
// a small margin for rounding, and only those are judged (both kernels in
// candidate_filter.hpp). Only when one of them would hold the move is the
// exact grid query run (same candidates in the same order as a plain query,
// so the same reason is reported). The fix-up pass (points that were judged
// against a neighbour's move that did not happen, and fans of points at
// rest) looks only around held, off-plan and listed points: there it also
// holds the moving corners of two triangles sharing no point, with a corner
// within two edges of such a point, that the move would push through each
// other (sim/local_crossings.hpp).
#include <algorithm>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "velogrow/sim/grid.hpp"
#include "velogrow/sim/local_crossings.hpp"
#include "velogrow/sim/parallel.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Scratch for controlled_move (per-worker stamp arrays, held lists and
/// lists of points to scan, the destinations, the fix-up worklist), kept
/// across calls.
struct EvolutionScratch {
  /// Candidates around one cell, structure of arrays: position, position
  /// after the move, entry in the grid; bits (one per candidate) is
  /// per-query scratch.
  struct Gather {
    std::vector<float> x, y, z, x2, y2, z2;
    std::vector<int32_t> entry;
    std::vector<uint64_t> bits;
    void reserve(std::size_t n) {
      if (x.size() >= n)
        return;
      const std::size_t cap = std::max<std::size_t>(64, 2 * n);
      for (auto *v : {&x, &y, &z, &x2, &y2, &z2})
        v->resize(cap);
      entry.resize(cap);
      bits.resize(cap / 64 + 1);
    }
  };
  std::vector<Gather> gathers;
  std::vector<std::vector<uint64_t>> marks2;
  std::vector<std::vector<int32_t>> held_lists;
  // Points that moved by their velocity alone, and points at rest whose fan
  // may go wrong as their ring moves.
  std::vector<std::vector<int32_t>> recheck_lists;
  std::vector<std::vector<int32_t>> scan_lists;
  std::vector<glm::vec3> next;
  std::vector<uint8_t> moves; // whether each point's displacement is not zero
  std::vector<int32_t> candidates, fresh;
  std::vector<int32_t> patches, todo, hits; // centres of patches to look at for crossings
  NearbyScratch nearby;
  uint64_t generation = 0;
};

/// Moves each point by disp[i] unless the rule above holds it; max_move
/// bounds |disp[i]|. vel_only (may be null) is the displacement without
/// relaxation, tried when the full one is refused. `grid` must
/// hold the current positions and, in its entries, disp. Writes held[i]:
/// 0 moved, 1 fold guard, 2 out of reach of another part, 3 linked floor,
/// 4 linked floor against a held neighbour. Returns the number of held
/// points.
///
/// If `to_scan` is given, it receives (in no order, maybe repeated) at least
/// one end of every edge outside [r_min, r_max] after the move: the fold
/// guard has a moving point's edges where it and its neighbours are going,
/// which is where they end unless a neighbour is held or moved by vel_only
/// instead (that neighbour is listed), so besides the points whose guard saw
/// an edge out of range only the held points, those that moved by vel_only
/// and those with no displacement are listed. Resampling then scans these
/// instead of every edge.
int64_t controlled_move(Surface &s, std::span<const glm::vec3> disp, const glm::vec3 *vel_only,
                        const SpatialHash &grid, float reach, float floor, float max_move,
                        Workers workers, EvolutionScratch &scratch, std::vector<uint8_t> &held,
                        std::vector<int32_t> *to_scan = nullptr);

} // namespace velogrow
