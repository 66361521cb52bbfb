#pragma once
// Surfaces from arbitrary polygon meshes, as Blender hands them over: vertex
// positions, the flattened vertex indices of every polygon's loops and the
// polygon sizes. The mesh is welded, triangulated, oriented and remeshed to
// the surface density without changing its topology, so a closed genus-g
// part stays a closed genus-g part, an open part keeps its boundary loops and
// k loose parts stay k components.
#include <array>
#include <cstdint>
#include <span>

#include <glm/vec3.hpp>

#include "velogrow/core/params.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

/// Builds a surface from a polygon mesh. `face_indices` holds the vertex
/// indices of all polygons one after another, `face_sizes` the number of
/// vertices of each polygon (>= 3; n-gons are triangulated by ear clipping).
/// Steps: validation; welding of vertices closer than 1e-6 x the bounding box
/// diagonal; triangulation (zero-area triangles and duplicate faces are
/// dropped; unused vertices ignored); consistent orientation per connected
/// part (closed parts outward, open parts agreeing with most input polygons);
/// remeshing by edge split, collapse and flip (with tangential relaxation)
/// until edge lengths are in [r_min, r_max] and valences <= kMaxValence;
/// Surface::from_triangles; resample_to_density only if edges are still out
/// of range (its relaxation would round off creases). Normals are computed from
/// the triangles, uv is the xy position mapped over the bounding box to
/// [0, 1], colors are white.
///
/// Throws InvalidInput (with the offending index or value) for: no vertices
/// or polygons, a non-finite coordinate, an index out of range, a polygon
/// with fewer than 3 vertices, sizes not adding up to the index count, an
/// edge shared by more than two polygons, a vertex where separate fans of
/// polygons meet, a non-orientable part, and a part too small to hold a
/// surface at this spacing (the message says which r_max would fit).
Surface from_mesh(std::span<const glm::vec3> vertices, std::span<const int32_t> face_indices,
                  std::span<const int32_t> face_sizes, const Params &params);

/// The same for a triangle list (need not be oriented or welded).
Surface from_mesh(std::span<const glm::vec3> vertices,
                  std::span<const std::array<int32_t, 3>> triangles, const Params &params);

} // namespace velogrow
