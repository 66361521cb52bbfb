#pragma once
// Repair of a face selection within the surface's own points and edges.
#include <array>
#include <cstdint>
#include <vector>

#include "velogrow/surface/surface.hpp"

namespace velogrow {

struct RepairCounts {
  int64_t removed = 0; ///< faces dropped: duplicates, and 3-cycles that are not ring faces
  int64_t flipped = 0; ///< ring faces selected with the wrong orientation
  int64_t filled = 0;  ///< ring faces added to close holes
  int64_t total() const { return removed + flipped + filled; }
};

/// Turns `faces` into the surface's ring triangulation, keeping every face of
/// the selection that belongs to it and counting what it changes. Why a
/// non-ring 3-cycle is always dropped: on a 2-manifold triangulation a 3-cycle
/// that is not a face encloses points on both sides, so keeping it would
/// either leave those points unused or put a third face on one of its edges.
/// Holes are closed with the ring faces they are missing, which use existing
/// edges only, so no repair needs a non-edge.
RepairCounts repair_selection(const Surface &surface, std::vector<std::array<int32_t, 3>> &faces);

} // namespace velogrow
