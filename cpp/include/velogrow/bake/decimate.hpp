#pragma once
// Decimation of a baked mesh (OpenMesh Decimater: quadric priority) that
// keeps the bake's guarantees.
#include <cstdint>
#include <vector>

#include "velogrow/bake/baked_mesh.hpp"

namespace velogrow {

/// Normal deviation (degrees) a collapse may cause on any face it moves.
inline constexpr double kDecimateMaxNormalDeviation = 45.0;
/// Decimation passes before giving up and keeping the undecimated mesh.
inline constexpr int kDecimateMaxRounds = 6;

/// Whether collapsing the halfedge v0v1 (v0 into v1) keeps the mesh a
/// manifold with the same topology, the decimater's test before each
/// collapse: neither v0v1 nor its ends are deleted (when the mesh has
/// status); neither triangle at the edge is an ear (its other two edges on
/// the boundary); the apexes vl and vr of those triangles differ and are not
/// both missing; v0 and v1 have no common neighbour but vl and vr (the link
/// condition); and an edge between two boundary points is a boundary edge.
/// `scratch` holds v1's neighbours (kept to avoid allocating per call).
bool collapse_is_ok(const BakeMesh &m, BakeMesh::HalfedgeHandle v0v1, std::vector<int> &scratch);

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
