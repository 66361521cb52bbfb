#pragma once
// Decimation of a baked mesh (OpenMesh Decimater: quadric priority) that
// keeps the bake's guarantees.
#include <cstdint>

#include "velogrow/bake/baked_mesh.hpp"

namespace velogrow {

/// Normal deviation (degrees) a collapse may cause on any face it moves.
inline constexpr double kDecimateMaxNormalDeviation = 45.0;
/// Decimation passes before giving up and keeping the undecimated mesh.
inline constexpr int kDecimateMaxRounds = 6;

/// Collapses edges of `baked.mesh` by increasing quadric error down to
/// `target_faces` faces (0: no face target) while every removed point stays
/// within `max_error` of the result (0: no bound). Halfedge collapses keep
/// surviving vertices at their points, so `point_index` maps each vertex to
/// its surface point. After each pass the result is verified: same boundary
/// loops, components and Euler characteristic, no non-manifold vertex, no
/// self-intersection. A pass that introduced intersections is re-run from the
/// undecimated mesh with the points around them locked; a topology change
/// locks the boundary. If kDecimateMaxRounds passes fail, the mesh is left
/// undecimated and `stats.decimation_undone` is set. Fills the decimation
/// fields of `baked.stats`.
void decimate(BakedMesh &baked, int64_t target_faces, double max_error);

} // namespace velogrow
