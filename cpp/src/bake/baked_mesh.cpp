#include "velogrow/bake/baked_mesh.hpp"

#include <cmath>
#include <numeric>
#include <string>

#include "velogrow/core/errors.hpp"

namespace velogrow {

namespace {
int32_t find_root(std::vector<int32_t> &parent, int32_t v) {
  while (parent[v] != v) {
    parent[v] = parent[parent[v]];
    v = parent[v];
  }
  return v;
}
} // namespace

MeshTopology mesh_topology(const BakeMesh &mesh) {
  MeshTopology t;
  t.vertices = static_cast<int64_t>(mesh.n_vertices());
  t.edges = static_cast<int64_t>(mesh.n_edges());
  t.faces = static_cast<int64_t>(mesh.n_faces());
  t.euler = t.vertices - t.edges + t.faces;
  std::vector<uint8_t> seen(mesh.n_halfedges(), 0);
  std::vector<int32_t> boundary_out(mesh.n_vertices(), 0);
  for (auto h : mesh.halfedges()) {
    if (!mesh.is_boundary(h))
      continue;
    ++boundary_out[mesh.from_vertex_handle(h).idx()];
    if (seen[h.idx()])
      continue;
    ++t.boundary_loops;
    auto g = h;
    // A broken next-cycle would loop forever; the count bounds the walk.
    for (std::size_t guard = 0; !seen[g.idx()] && guard < mesh.n_halfedges(); ++guard) {
      seen[g.idx()] = 1;
      g = mesh.next_halfedge_handle(g);
    }
  }
  std::vector<int32_t> parent(mesh.n_vertices());
  std::iota(parent.begin(), parent.end(), 0);
  for (auto e : mesh.edges()) {
    const auto h = mesh.halfedge_handle(e, 0);
    const int32_t a = find_root(parent, mesh.from_vertex_handle(h).idx());
    const int32_t b = find_root(parent, mesh.to_vertex_handle(h).idx());
    if (a != b)
      parent[a] = b;
  }
  for (auto v : mesh.vertices()) {
    if (find_root(parent, v.idx()) == v.idx())
      ++t.components;
    if (boundary_out[v.idx()] > 1)
      ++t.nonmanifold_vertices;
  }
  std::vector<uint8_t> in_face(mesh.n_vertices(), 0);
  double vol = 0.0;
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    const auto a = mesh.to_vertex_handle(h);
    h = mesh.next_halfedge_handle(h);
    const auto b = mesh.to_vertex_handle(h);
    h = mesh.next_halfedge_handle(h);
    const auto c = mesh.to_vertex_handle(h);
    in_face[a.idx()] = in_face[b.idx()] = in_face[c.idx()] = 1;
    const auto pa = OpenMesh::vector_cast<OpenMesh::Vec3d>(mesh.point(a));
    const auto pb = OpenMesh::vector_cast<OpenMesh::Vec3d>(mesh.point(b));
    const auto pc = OpenMesh::vector_cast<OpenMesh::Vec3d>(mesh.point(c));
    vol += (pa | (pb % pc)) / 6.0;
  }
  t.signed_volume = vol;
  for (uint8_t u : in_face)
    t.unused_vertices += u ? 0 : 1;
  return t;
}

std::vector<std::array<int32_t, 3>> BakedMesh::face_list() const {
  std::vector<std::array<int32_t, 3>> out;
  out.reserve(mesh.n_faces());
  for (auto f : mesh.faces()) {
    auto h = mesh.halfedge_handle(f);
    std::array<int32_t, 3> t;
    for (int k = 0; k < 3; ++k) {
      t[k] = mesh.from_vertex_handle(h).idx();
      h = mesh.next_halfedge_handle(h);
    }
    out.push_back(t);
  }
  return out;
}

BakedMesh baked_mesh_from_arrays(std::span<const std::array<float, 3>> points,
                                 std::span<const std::array<float, 3>> normals,
                                 std::span<const std::array<float, 2>> uvs,
                                 std::span<const std::array<uint8_t, 3>> colors,
                                 std::span<const std::array<int32_t, 3>> faces,
                                 std::span<const int32_t> point_index, const BakeStats &stats) {
  const std::size_t n = points.size();
  const auto count = [n](const char *what, std::size_t got) {
    if (got != n)
      throw InvalidInput(std::string("a mesh with ") + std::to_string(n) + " vertices needs " +
                         std::to_string(n) + " " + what + ", got " + std::to_string(got));
  };
  count("normals", normals.size());
  count("uvs", uvs.size());
  count("colors", colors.size());
  count("point indices", point_index.size());
  const auto finite = [](const float *v, int k, const char *what, std::size_t i) {
    for (int c = 0; c < k; ++c)
      if (!std::isfinite(v[c]))
        throw InvalidInput(std::string("vertex ") + std::to_string(i) + " has a non-finite " +
                           what);
  };
  BakedMesh out;
  out.stats = stats;
  out.mesh.reserve(n, 3 * faces.size() / 2 + 3, faces.size());
  for (std::size_t i = 0; i < n; ++i) {
    finite(points[i].data(), 3, "position", i);
    finite(normals[i].data(), 3, "normal", i);
    finite(uvs[i].data(), 2, "uv", i);
    if (point_index[i] < 0)
      throw InvalidInput("vertex " + std::to_string(i) + " has the negative point index " +
                         std::to_string(point_index[i]));
    const auto v = out.mesh.add_vertex({points[i][0], points[i][1], points[i][2]});
    out.mesh.set_normal(v, {normals[i][0], normals[i][1], normals[i][2]});
    out.mesh.set_texcoord2D(v, {uvs[i][0], uvs[i][1]});
    out.mesh.set_color(v, {colors[i][0], colors[i][1], colors[i][2]});
  }
  out.point_index.assign(point_index.begin(), point_index.end());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    const auto &t = faces[f];
    for (int32_t k : t)
      if (k < 0 || static_cast<std::size_t>(k) >= n)
        throw InvalidInput("face " + std::to_string(f) + " uses vertex " + std::to_string(k) +
                           " of a mesh of " + std::to_string(n));
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
      throw InvalidInput("face " + std::to_string(f) + " repeats a vertex");
    // OpenMesh reports a face that does not fit (a third face on an edge, a
    // flipped neighbour) by its message log and an invalid handle.
    const auto h = out.mesh.add_face(BakeMesh::VertexHandle(t[0]), BakeMesh::VertexHandle(t[1]),
                                     BakeMesh::VertexHandle(t[2]));
    if (!h.is_valid())
      throw InvalidInput("face " + std::to_string(f) + " (" + std::to_string(t[0]) + ", " +
                         std::to_string(t[1]) + ", " + std::to_string(t[2]) +
                         ") does not fit a manifold, consistently oriented mesh");
    // face_list() starts at the face's halfedge: make that t[0] -> t[1], so
    // the triangles come back as given, not rotated.
    out.mesh.set_halfedge_handle(
        h, out.mesh.find_halfedge(BakeMesh::VertexHandle(t[0]), BakeMesh::VertexHandle(t[1])));
  }
  out.stats.topology = mesh_topology(out.mesh);
  return out;
}

} // namespace velogrow
