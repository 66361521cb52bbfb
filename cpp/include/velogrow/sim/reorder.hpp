#pragma once
// Morton (Z-order) re-sorting of the point arrays. New points are appended in
// creation order, which scatters neighbours through memory; sorting by the
// Morton code of the grid cell brings them back together.
#include <cstdint>
#include <vector>

#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// The permutation that sorts points by the Morton code of their cell of
/// side `cell` (ties by index, so it is deterministic).
std::vector<int32_t> morton_order(const Surface &s, float cell);

/// Sorts the surface's points in Morton order (Surface::permute).
void morton_reorder(Surface &s, float cell);

} // namespace velogrow
