#pragma once
// Bake: a Volipoc surface to a watertight triangle mesh (thesis 6.1 and
// Appendix A) whose vertices are exactly the surface's points.
#include <cstdint>
#include <string>
#include <string_view>

#include "velogrow/bake/baked_mesh.hpp"
#include "velogrow/surface/surface.hpp"

namespace velogrow {

enum class BakeMethod {
  /// The surface's own triangles (consecutive ring neighbours), already a
  /// consistently oriented 2-manifold by construction. The default.
  Triangulation,
  /// The thesis' rule: spanning tree from the top-most point, closing-loop
  /// edges chosen by the outermost-triangle test, then repaired (see
  /// outermost.hpp). Kept to compare with the thesis.
  Outermost,
};

enum class BakeNormals {
  Points, ///< the points' normals
  Faces,  ///< recomputed from the final faces (area weighted)
};

struct BakeOptions {
  BakeMethod method = BakeMethod::Triangulation;
  BakeNormals normals = BakeNormals::Points;
  /// Decimate (quadric collapses) down to this many faces; 0: no face target.
  int64_t target_faces = 0;
  /// Decimate while every removed point stays within this distance of the
  /// decimated surface (Hausdorff tolerance, scene units); 0: no bound. With
  /// both 0 there is no decimation; with only a face target, collapses stop
  /// at the target whatever the error.
  double max_error = 0.0;
  /// Count self-intersecting face pairs of the result into the stats (costs
  /// about as much as the bake; decimation always checks its own result).
  bool check_self_intersections = false;
};

/// Parses "triangulation" / "outermost"; "points" / "faces". Throw
/// InvalidInput naming the value received.
BakeMethod parse_bake_method(std::string_view name);
BakeNormals parse_bake_normals(std::string_view name);
std::string to_string(BakeMethod m);

/// Bakes the surface. The result: every surface point is a vertex (in point
/// order) and is used by a face; every edge is in two faces, or one on a
/// boundary; the orientation is consistent and follows the point normals
/// (outward, positive volume, for a closed surface whose normals point out);
/// the boundary loops, components and Euler characteristic are the
/// surface's. Decimation keeps these (vertices become a subset of the
/// points, see BakedMesh::point_index) and adds no self-intersection. Throws
/// InvalidInput for an empty surface or one whose invariants fail (the
/// message names the problem), or for negative decimation targets.
BakedMesh bake(const Surface &surface, const BakeOptions &options = {});

} // namespace velogrow
