#pragma once
// What the surface file formats share: the check that a surface's stored
// state is sound (run before saving and after loading, so a file that loads
// is one the simulation can work on), and the allocation of a surface of a
// given size for a loader to decode into.
#include <cstddef>
#include <cstdint>
#include <string>

#include "velogrow/core/params.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Most steps a stored surface may have done (2^53: exact as a double).
inline constexpr int64_t kMaxStepsDone = int64_t{1} << 53;

/// Describes the first defect of s's state, or returns "" when it is sound.
/// Checks: valid Params; finite time; steps_done in [0, kMaxStepsDone];
/// initial_components and appended_since_reorder >= 0; attribute arrays of num_points() entries; no
/// dead point; finite positions, normals, velocities, colors and uvs;
/// normals of unit length (within kUnitNormalTolerance);
/// valences in [2, kMaxValence] on the boundary and [3, kMaxValence] inside;
/// ring entries in range, not the point itself, not repeated; symmetric
/// edges (j in ring(i) iff i in ring(j)); every triangle (i, ring[k],
/// ring[k+1]) found in the same rotational order in the rings of its other two
/// vertices (which also makes the boundary flags consistent); channels with
/// non-empty, unique UTF-8 names of at most kMaxChannelNameLength bytes (surface.hpp), one finite
/// value per point; then find_active_defect. Valences are checked before any
/// ring is read.
std::string find_state_defect(const Surface &s);

/// The part of find_state_defect about the active operators: each has a
/// kind of 1 .. kMaxActiveKindLength bytes, a UTF-8 name of at most
/// kMaxChannelNameLength bytes unique among them, at most
/// kMaxActiveStateSize state values, a record make_active_operator accepts
/// (so a saved operator can be rebuilt), and channels of the right type
/// where they exist (ops/active.hpp).
std::string find_active_defect(const Surface &s);

/// A surface of n points (n == 0 or n >= 3) with the given (valid) params,
/// for a loader to overwrite: attributes hold placeholders, valences are 0
/// except for points 0-2, there are no channels. appended_since_reorder() is
/// `appended` (which may exceed n). Throws InvalidInput for n in {1, 2} or
/// n < 0.
Surface make_blank_surface(const Params &params, int32_t n, int64_t appended);

} // namespace velogrow
