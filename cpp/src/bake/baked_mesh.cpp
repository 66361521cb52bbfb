#include "velogrow/bake/baked_mesh.hpp"

#include <numeric>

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

} // namespace velogrow
