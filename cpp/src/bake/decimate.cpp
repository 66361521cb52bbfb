#include "velogrow/bake/decimate.hpp"

#include <algorithm>
#include <array>
#include <set>

#include <OpenMesh/Tools/Decimater/DecimaterT.hh>
#include <OpenMesh/Tools/Decimater/ModHausdorffT.hh>
#include <OpenMesh/Tools/Decimater/ModNormalFlippingT.hh>
#include <OpenMesh/Tools/Decimater/ModQuadricT.hh>

#include <glm/vec3.hpp>

#include "velogrow/geom/self_intersections.hpp"

namespace velogrow {

namespace {

// The mesh the decimater works on: a BakeMesh whose is_collapse_ok, the
// topological test the decimater asks before every collapse, is
// collapse_is_ok: OpenMesh 9's own allocates and compares vectors on every
// call, and took about 60% of decimating a bake. (The decimater calls
// mesh_.is_collapse_ok on its mesh type, so this one hides the base's.)
class DecimationMesh : public BakeMesh {
public:
  explicit DecimationMesh(const BakeMesh &m) : BakeMesh(m) {}
  bool is_collapse_ok(HalfedgeHandle v0v1) const { return collapse_is_ok(*this, v0v1, ring_); }

private:
  mutable std::vector<int> ring_; // collapse_is_ok's scratch, kept between calls
};

using Decimater = OpenMesh::Decimater::DecimaterT<DecimationMesh>;

bool same_topology(const MeshTopology &a, const MeshTopology &b) {
  return a.boundary_loops == b.boundary_loops && a.components == b.components &&
         a.euler == b.euler && b.nonmanifold_vertices == 0 && b.unused_vertices == 0;
}

// A face pair named by its corners (sorted, each face's corners sorted), so
// it can be recognised after decimation renumbers faces.
using FacePairKey = std::array<int32_t, 6>;

FacePairKey pair_key(std::array<int32_t, 3> a, std::array<int32_t, 3> b) {
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  if (b < a)
    std::swap(a, b);
  return {a[0], a[1], a[2], b[0], b[1], b[2]};
}

std::vector<glm::vec3> points_of(const BakeMesh &m) {
  std::vector<glm::vec3> p(m.n_vertices());
  for (auto v : m.vertices()) {
    const auto &q = m.point(v);
    p[v.idx()] = {q[0], q[1], q[2]};
  }
  return p;
}

} // namespace

bool collapse_is_ok(const BakeMesh &m, BakeMesh::HalfedgeHandle v0v1, std::vector<int> &scratch) {
  using H = BakeMesh::HalfedgeHandle;
  using V = BakeMesh::VertexHandle;
  if (m.has_edge_status() && m.status(m.edge_handle(v0v1)).deleted())
    return false;
  const H v1v0 = m.opposite_halfedge_handle(v0v1);
  const V v0 = m.to_vertex_handle(v1v0), v1 = m.to_vertex_handle(v0v1);
  if (m.has_vertex_status() && (m.status(v0).deleted() || m.status(v1).deleted()))
    return false;
  // Whether the triangle on h's side is an ear (its other two edges on the
  // boundary); its apex to `apex`.
  auto ear = [&](H h, V &apex) {
    const H h1 = m.next_halfedge_handle(h), h2 = m.next_halfedge_handle(h1);
    apex = m.to_vertex_handle(h1);
    return m.is_boundary(m.opposite_halfedge_handle(h1)) &&
           m.is_boundary(m.opposite_halfedge_handle(h2));
  };
  V vl, vr;
  if (!m.is_boundary(v0v1) && ear(v0v1, vl))
    return false;
  if (!m.is_boundary(v1v0) && ear(v1v0, vr))
    return false;
  if (vl == vr) // the same apex, or an edge with no triangle
    return false;
  scratch.clear();
  for (V w : m.vv_range(v1))
    scratch.push_back(w.idx());
  for (V w : m.vv_range(v0))
    if (w != vl && w != vr && std::find(scratch.begin(), scratch.end(), w.idx()) != scratch.end())
      return false;
  return !(m.is_boundary(v0) && m.is_boundary(v1) && !m.is_boundary(v0v1) && !m.is_boundary(v1v0));
}

void decimate(BakedMesh &baked, int64_t target_faces, double max_error) {
  const BakeMesh &original = baked.mesh;
  const MeshTopology topo0 = mesh_topology(original);
  baked.stats.faces_before_decimation = topo0.faces;
  const auto n = static_cast<std::size_t>(original.n_vertices());
  std::vector<uint8_t> locked(n, 0);
  std::set<FacePairKey> existing;
  {
    // Intersections the bake already has are not decimation's to fix; keep
    // them as they are so the verification below judges only new ones.
    const auto pts = points_of(original);
    const auto faces = baked.face_list();
    for (const auto &pr : find_self_intersections(pts, faces)) {
      existing.insert(pair_key(faces[pr[0]], faces[pr[1]]));
      for (int32_t f : pr)
        for (int32_t v : faces[f])
          locked[v] = 1;
    }
  }
  bool lock_boundary = false;
  for (int round = 1; round <= kDecimateMaxRounds; ++round) {
    baked.stats.decimation_rounds = round;
    DecimationMesh m(original);
    m.request_vertex_status();
    m.request_edge_status();
    m.request_halfedge_status();
    m.request_face_status();
    m.request_face_normals();
    m.update_face_normals();
    OpenMesh::VPropHandleT<int32_t> source;
    m.add_property(source);
    for (auto v : m.vertices()) {
      m.property(source, v) = v.idx();
      if (locked[v.idx()] || (lock_boundary && m.is_boundary(v)))
        m.status(v).set_locked(true);
    }
    {
      Decimater dec(m);
      OpenMesh::Decimater::ModQuadricT<DecimationMesh>::Handle quadric;
      OpenMesh::Decimater::ModNormalFlippingT<DecimationMesh>::Handle flipping;
      OpenMesh::Decimater::ModHausdorffT<DecimationMesh>::Handle hausdorff;
      dec.add(quadric);
      dec.module(quadric).unset_max_err();
      dec.add(flipping);
      dec.module(flipping).set_max_normal_deviation(kDecimateMaxNormalDeviation);
      if (max_error > 0.0) {
        dec.add(hausdorff);
        dec.module(hausdorff).set_tolerance(static_cast<float>(max_error));
      }
      dec.initialize();
      if (target_faces > 0)
        dec.decimate_to_faces(0, static_cast<std::size_t>(target_faces));
      else
        dec.decimate();
    }
    m.garbage_collection();
    const MeshTopology topo = mesh_topology(m);
    if (!same_topology(topo0, topo)) {
      lock_boundary = true;
      continue;
    }
    BakedMesh trial;
    trial.mesh = m;
    const auto faces = trial.face_list();
    std::vector<std::array<int32_t, 2>> hits;
    {
      // Only new intersections count: the locked faces of those the bake
      // had are still there (counting them failed every round).
      auto source_of = [&](const std::array<int32_t, 3> &f) {
        std::array<int32_t, 3> out{};
        for (int k = 0; k < 3; ++k)
          out[k] = m.property(source, m.vertex_handle(static_cast<unsigned>(f[k])));
        return out;
      };
      for (const auto &pr : find_self_intersections(points_of(m), faces))
        if (!existing.contains(pair_key(source_of(faces[pr[0]]), source_of(faces[pr[1]]))))
          hits.push_back(pr);
    }
    if (hits.empty()) {
      baked.point_index.assign(m.n_vertices(), 0);
      for (auto v : m.vertices())
        baked.point_index[v.idx()] = m.property(source, v);
      m.remove_property(source);
      m.release_face_normals();
      m.release_face_status();
      m.release_halfedge_status();
      m.release_edge_status();
      m.release_vertex_status();
      baked.mesh = std::move(static_cast<BakeMesh &>(m));
      int64_t count = 0;
      for (uint8_t l : locked)
        count += l;
      baked.stats.locked_points = count;
      return;
    }
    // Keep the undecimated faces around each intersection next time: lock
    // the intersecting faces' points and the original one-ring of each.
    for (const auto &pr : hits)
      for (int32_t f : pr)
        for (int32_t v : faces[f]) {
          const auto vh = original.vertex_handle(
              static_cast<unsigned>(m.property(source, m.vertex_handle(static_cast<unsigned>(v)))));
          locked[vh.idx()] = 1;
          for (auto w : original.vv_range(vh))
            locked[w.idx()] = 1;
        }
  }
  baked.stats.decimation_undone = true;
}

} // namespace velogrow
