#pragma once
// The polygon mesh a bake produces (thesis 6.1): an OpenMesh triangle mesh
// whose vertices are surface points, with the points' normals, colors and uvs
// (colors as bytes) as vertex properties, and the figures the bake measured.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

namespace velogrow {

struct BakeTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3f Point;
  typedef OpenMesh::Vec3f Normal;
  typedef OpenMesh::Vec3uc Color; ///< bytes, as the file formats hold them
  typedef OpenMesh::Vec2f TexCoord2D;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::Color |
                   OpenMesh::Attributes::TexCoord2D);
  HalfedgeAttributes(OpenMesh::Attributes::PrevHalfedge);
};
using BakeMesh = OpenMesh::TriMesh_ArrayKernelT<BakeTraits>;

/// Combinatorial figures of a mesh.
struct MeshTopology {
  int64_t vertices = 0, edges = 0, faces = 0;
  int64_t boundary_loops = 0;
  int64_t components = 0;           ///< face-connected parts (isolated vertices count one each)
  int64_t euler = 0;                ///< V - E + F
  int64_t unused_vertices = 0;      ///< vertices in no face
  int64_t nonmanifold_vertices = 0; ///< vertices whose faces form more than one fan
  double signed_volume = 0.0;       ///< sum over faces of det(a, b, c) / 6
};

/// Measures a mesh (any OpenMesh halfedge mesh of this type).
MeshTopology mesh_topology(const BakeMesh &mesh);

/// What a bake did and measured. Counts are of the final mesh unless named
/// otherwise; `repairs` is the sum of the repair counts.
struct BakeStats {
  std::string method;
  MeshTopology topology;
  int64_t selected_faces = 0; ///< faces the selection rule chose, before repair
  int64_t removed_faces = 0;  ///< selected faces dropped (overlaps, non-manifold spots)
  int64_t flipped_faces = 0;  ///< selected faces re-oriented
  int64_t filled_faces = 0;   ///< faces added to close holes
  int64_t repairs = 0;
  int64_t non_edge_faces = 0;          ///< final faces using a pair of points that is not an edge
  int64_t faces_before_decimation = 0; ///< 0 when not decimated
  int decimation_rounds = 0;           ///< decimation passes run (re-run with locks after a defect)
  int64_t locked_points = 0;           ///< points decimation had to keep to stay intersection-free
  bool decimation_undone = false;      ///< decimation could not keep the guarantees; undecimated
  int64_t self_intersections = -1;     ///< intersecting face pairs; -1 when not checked
  double ms_select = 0.0, ms_build = 0.0, ms_decimate = 0.0, ms_total = 0.0;
};

/// A baked mesh. `point_index[v]` is the surface point vertex v stands for
/// (the identity unless decimated).
struct BakedMesh {
  BakeMesh mesh;
  BakeStats stats;
  std::vector<int32_t> point_index;

  /// Faces as vertex index triples, counter-clockwise seen from outside.
  std::vector<std::array<int32_t, 3>> face_list() const;
};

/// A baked mesh rebuilt from its arrays (how a pickled velogrow.Mesh comes
/// back): per vertex a position, a normal, a uv, a byte color and a surface
/// point index; triangles as vertex index triples. The topology figures are
/// measured again; the rest of `stats` is kept. Throws InvalidInput when the
/// sizes disagree, a value is not finite, an index is out of range or a
/// triangle repeats a vertex or does not fit a manifold mesh.
BakedMesh baked_mesh_from_arrays(std::span<const std::array<float, 3>> points,
                                 std::span<const std::array<float, 3>> normals,
                                 std::span<const std::array<float, 2>> uvs,
                                 std::span<const std::array<uint8_t, 3>> colors,
                                 std::span<const std::array<int32_t, 3>> faces,
                                 std::span<const int32_t> point_index, const BakeStats &stats);

} // namespace velogrow
