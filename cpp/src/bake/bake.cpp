#include "velogrow/bake/bake.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "velogrow/bake/decimate.hpp"
#include "velogrow/bake/outermost.hpp"
#include "velogrow/bake/repair.hpp"
#include "velogrow/geom/self_intersections.hpp"
#include "velogrow/core/errors.hpp"
#include "velogrow/surface/check.hpp"

namespace velogrow {

namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// Builds the halfedge structure directly: every face edge is a volatile
// edge, so the ring slot of u -> v names its halfedge, and there is no need
// for OpenMesh's add_face searches (about 4x faster at 1M points).
BakeMesh build_mesh(const Surface &s, const std::vector<std::array<int32_t, 3>> &faces) {
  const int32_t n = s.num_points();
  std::vector<int64_t> offs(static_cast<std::size_t>(n) + 1, 0);
  for (int32_t i = 0; i < n; ++i)
    offs[i + 1] = offs[i] + s.valence(i);
  std::vector<int32_t> he(static_cast<std::size_t>(offs[n]), -1);
  BakeMesh m;
  m.reserve(static_cast<std::size_t>(n), static_cast<std::size_t>(offs[n] / 2), faces.size());
  const auto &P = s.positions();
  for (int32_t i = 0; i < n; ++i)
    m.new_vertex(BakeMesh::Point(P[i].x, P[i].y, P[i].z));
  auto halfedge = [&](int32_t u, int32_t v) {
    const int k = s.find_in_ring(u, v);
    if (k < 0)
      throw InvariantError("bake: face edge " + std::to_string(u) + "-" + std::to_string(v) +
                           " is not a volatile edge");
    int32_t &h = he[offs[u] + k];
    if (h < 0) {
      const auto h0 = m.new_edge(m.vertex_handle(static_cast<unsigned>(u)),
                                 m.vertex_handle(static_cast<unsigned>(v)));
      h = h0.idx();
      he[offs[v] + s.find_in_ring(v, u)] = m.opposite_halfedge_handle(h0).idx();
    }
    return BakeMesh::HalfedgeHandle(h);
  };
  for (const auto &f : faces) {
    const BakeMesh::HalfedgeHandle h[3] = {halfedge(f[0], f[1]), halfedge(f[1], f[2]),
                                           halfedge(f[2], f[0])};
    const auto fh = m.new_face();
    for (int k = 0; k < 3; ++k) {
      if (m.face_handle(h[k]).is_valid())
        throw InvariantError("bake: half-edge " + std::to_string(f[k]) + "->" +
                             std::to_string(f[(k + 1) % 3]) + " is in two faces");
      m.set_face_handle(h[k], fh);
      m.set_next_halfedge_handle(h[k], h[(k + 1) % 3]);
    }
    m.set_halfedge_handle(fh, h[0]);
  }
  // Boundary halfedges chain head to tail: the one into v continues with the
  // one out of v, unique because every point's faces form one fan.
  for (int32_t v = 0; v < n; ++v) {
    BakeMesh::HalfedgeHandle out_boundary, in_boundary, any_out;
    int out_count = 0;
    for (int64_t k = offs[v]; k < offs[v + 1]; ++k) {
      if (he[k] < 0)
        continue;
      const BakeMesh::HalfedgeHandle h(he[k]);
      any_out = h;
      if (!m.face_handle(h).is_valid()) {
        out_boundary = h;
        ++out_count;
      }
      const auto o = m.opposite_halfedge_handle(h);
      if (!m.face_handle(o).is_valid())
        in_boundary = o;
    }
    if (!any_out.is_valid())
      throw InvariantError("bake: point " + std::to_string(v) + " is in no face");
    if (out_count > 1)
      throw InvariantError("bake: the faces at point " + std::to_string(v) +
                           " form more than one fan");
    const auto vh = m.vertex_handle(static_cast<unsigned>(v));
    if (out_boundary.is_valid()) {
      m.set_halfedge_handle(vh, out_boundary);
      m.set_next_halfedge_handle(in_boundary, out_boundary);
    } else {
      m.set_halfedge_handle(vh, any_out);
    }
  }
  return m;
}

unsigned char to_byte(float c) {
  return static_cast<unsigned char>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f));
}

void set_face_normals(BakeMesh &m) {
  std::vector<OpenMesh::Vec3d> acc(m.n_vertices(), OpenMesh::Vec3d(0.0, 0.0, 0.0));
  for (auto f : m.faces()) {
    auto h = m.halfedge_handle(f);
    const auto a = m.to_vertex_handle(h);
    const auto b = m.to_vertex_handle(h = m.next_halfedge_handle(h));
    const auto c = m.to_vertex_handle(m.next_halfedge_handle(h));
    const auto pa = OpenMesh::vector_cast<OpenMesh::Vec3d>(m.point(a));
    const auto n = (OpenMesh::vector_cast<OpenMesh::Vec3d>(m.point(b)) - pa) %
                   (OpenMesh::vector_cast<OpenMesh::Vec3d>(m.point(c)) - pa);
    acc[a.idx()] += n;
    acc[b.idx()] += n;
    acc[c.idx()] += n;
  }
  for (auto v : m.vertices()) {
    const double len = acc[v.idx()].norm();
    if (len > 0.0)
      m.set_normal(v, OpenMesh::vector_cast<BakeMesh::Normal>(acc[v.idx()] / len));
  }
}

} // namespace

BakeMethod parse_bake_method(std::string_view name) {
  if (name == "triangulation")
    return BakeMethod::Triangulation;
  if (name == "outermost")
    return BakeMethod::Outermost;
  throw InvalidInput("unknown bake method '" + std::string(name) +
                     "' (use 'triangulation' or 'outermost')");
}

BakeNormals parse_bake_normals(std::string_view name) {
  if (name == "points")
    return BakeNormals::Points;
  if (name == "faces")
    return BakeNormals::Faces;
  throw InvalidInput("unknown normals source '" + std::string(name) +
                     "' (use 'points' or 'faces')");
}

std::string to_string(BakeMethod m) {
  return m == BakeMethod::Outermost ? "outermost" : "triangulation";
}

BakedMesh bake(const Surface &surface, const BakeOptions &options) {
  const auto t0 = Clock::now();
  if (surface.num_points() == 0)
    throw InvalidInput("cannot bake an empty surface (0 points)");
  if (options.target_faces < 0)
    throw InvalidInput("decimation target must be >= 0 faces, got " +
                       std::to_string(options.target_faces));
  if (!(options.max_error >= 0.0) || !std::isfinite(options.max_error))
    throw InvalidInput("decimation max_error must be a finite distance >= 0, got " +
                       std::to_string(options.max_error));
  const CheckReport rep = measure(surface);
  if (!rep.ok)
    throw InvalidInput("cannot bake a surface whose invariants fail: " + rep.problem);

  BakedMesh out;
  BakeStats &st = out.stats;
  st.method = to_string(options.method);
  std::vector<std::array<int32_t, 3>> faces;
  if (options.method == BakeMethod::Triangulation) {
    faces = surface.triangle_list();
    st.selected_faces = static_cast<int64_t>(faces.size());
  } else {
    faces = select_outermost(surface);
    st.selected_faces = static_cast<int64_t>(faces.size());
    const RepairCounts rc = repair_selection(surface, faces);
    st.removed_faces = rc.removed;
    st.flipped_faces = rc.flipped;
    st.filled_faces = rc.filled;
    st.repairs = rc.total();
  }
  for (const auto &f : faces)
    for (int k = 0; k < 3; ++k)
      if (!surface.has_edge(f[k], f[(k + 1) % 3])) {
        ++st.non_edge_faces;
        break;
      }
  st.ms_select = ms_since(t0);

  const auto t1 = Clock::now();
  out.mesh = build_mesh(surface, faces);
  const int32_t n = surface.num_points();
  const auto &N = surface.normals();
  const auto &C = surface.colors();
  const auto &U = surface.uvs();
  for (int32_t i = 0; i < n; ++i) {
    const auto vh = out.mesh.vertex_handle(static_cast<unsigned>(i));
    out.mesh.set_normal(vh, BakeMesh::Normal(N[i].x, N[i].y, N[i].z));
    out.mesh.set_color(vh, BakeMesh::Color(to_byte(C[i].x), to_byte(C[i].y), to_byte(C[i].z)));
    out.mesh.set_texcoord2D(vh, BakeMesh::TexCoord2D(U[i].x, U[i].y));
  }
  out.point_index.resize(static_cast<std::size_t>(n));
  std::iota(out.point_index.begin(), out.point_index.end(), 0);
  st.ms_build = ms_since(t1);

  if (options.target_faces > 0 || options.max_error > 0.0) {
    const auto t2 = Clock::now();
    decimate(out, options.target_faces, options.max_error);
    st.ms_decimate = ms_since(t2);
  }
  if (options.normals == BakeNormals::Faces)
    set_face_normals(out.mesh);
  st.topology = mesh_topology(out.mesh);
  if (options.check_self_intersections) {
    std::vector<glm::vec3> pts(out.mesh.n_vertices());
    for (auto v : out.mesh.vertices()) {
      const auto &p = out.mesh.point(v);
      pts[v.idx()] = {p[0], p[1], p[2]};
    }
    st.self_intersections =
        static_cast<int64_t>(find_self_intersections(pts, out.face_list()).size());
  }
  st.ms_total = ms_since(t0);
  return out;
}

} // namespace velogrow
