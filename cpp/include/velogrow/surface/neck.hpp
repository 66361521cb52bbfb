#pragma once
// Necks: 3-cycles of edges that bound no triangle. Where the surface is
// pinched thinner than its sampling holds, three points can be linked in a
// ring around it; the link condition then refuses to fuse any of the three
// edges, since that would join two sheets along an edge (the surface would
// stop being a 2-manifold there).
//
// Resampling removes the smaller side of a neck when it is a small tip
// (cap_thin_neck in resample.cpp). When neither side is (a *waist*: a sphere
// squeezed into two lobes joined by three points), no fuse can remove its
// edges without cutting the surface in two, which would break the invariant
// that each component stays connected; check() tolerates its edges below
// 0.5 r_min and reports them.
#include <cstdint>
#include <vector>

#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Sides of a neck of at most this many points, off the boundary, are tips
/// that resampling may remove.
inline constexpr int kMaxNeckTip = 48;

/// The points of one side of the neck cycle (p, q, r): from the point after
/// q in p's ring, every point reachable without crossing p, q or r. Returns
/// false, with `pts` partial, as soon as the side would hold more than
/// `max_points` or reaches a boundary point, or when it is empty (p, q, r is
/// a triangle on that side).
bool neck_side(const Surface &s, int32_t p, int32_t q, int32_t r, int max_points,
               std::vector<int32_t> &pts);

/// Whether edge (i, j), off the boundary, lies on a waist: a common neighbour
/// x, not opposite the edge and off the boundary, closes a 3-cycle neither
/// of whose sides is a tip (neck_side fails on both with kMaxNeckTip).
bool on_waist(const Surface &s, int32_t i, int32_t j);

} // namespace velogrow
