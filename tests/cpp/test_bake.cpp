// Bake: every surface kind, both methods, with and without decimation, gives
// a consistently oriented 2-manifold mesh on the surface's points, with the
// surface's topology and (checked by CGAL) no self-intersection.
#include <OpenMesh/Core/IO/MeshIO.hh>

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <glm/geometric.hpp>

#if VELOGROW_HAVE_CGAL
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#endif

#include "fixtures.hpp"
#include "velogrow/bake/bake.hpp"
#include "velogrow/bake/baked_mesh.hpp"
#include "velogrow/bake/mesh_export.hpp"
#include "velogrow/bake/outermost.hpp"
#include "velogrow/geom/self_intersections.hpp"
#include "velogrow/core/errors.hpp"
#include "point_triangle.hpp"
#include "velogrow/surface/check.hpp"
#include "velogrow/surface/from_mesh.hpp"
#include "velogrow/surface/primitives.hpp"

using namespace velogrow;

namespace {

using Tri = std::array<int32_t, 3>;

struct Expect {
  int64_t euler;
  int64_t boundary_loops;
  bool closed;
};

std::vector<glm::vec3> points_of(const BakedMesh &b) {
  std::vector<glm::vec3> p;
  for (auto v : b.mesh.vertices()) {
    const auto &q = b.mesh.point(v);
    p.push_back({q[0], q[1], q[2]});
  }
  return p;
}

#if VELOGROW_HAVE_CGAL
bool cgal_self_intersects(const std::vector<glm::vec3> &pts, const std::vector<Tri> &faces) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Mesh = CGAL::Surface_mesh<K::Point_3>;
  Mesh m;
  std::vector<Mesh::Vertex_index> vi;
  for (const auto &p : pts)
    vi.push_back(m.add_vertex(K::Point_3(p.x, p.y, p.z)));
  for (const auto &f : faces) {
    const auto fh = m.add_face(vi[f[0]], vi[f[1]], vi[f[2]]);
    EXPECT_NE(fh, Mesh::null_face()) << "CGAL refused face " << f[0] << " " << f[1] << " " << f[2];
  }
  return CGAL::Polygon_mesh_processing::does_self_intersect(m);
}
#endif

// Checks the guarantees from the raw face list, independently of OpenMesh.
void verify(const BakedMesh &b, const Expect &want, const std::string &what) {
  SCOPED_TRACE(what);
  const auto faces = b.face_list();
  const auto pts = points_of(b);
  const auto nv = static_cast<int32_t>(pts.size());
  ASSERT_GT(faces.size(), 0u);
  std::map<std::pair<int32_t, int32_t>, int> directed;
  std::vector<int> uses(static_cast<std::size_t>(nv), 0);
  double volume = 0.0;
  for (const auto &f : faces) {
    ASSERT_TRUE(f[0] != f[1] && f[1] != f[2] && f[0] != f[2]);
    for (int k = 0; k < 3; ++k) {
      ASSERT_TRUE(f[k] >= 0 && f[k] < nv);
      ++uses[f[k]];
      const int count = ++directed[std::make_pair(f[k], f[(k + 1) % 3])];
      ASSERT_EQ(count, 1) << "half-edge " << f[k] << "->" << f[(k + 1) % 3]
                          << " twice (inconsistent orientation)";
    }
    const glm::dvec3 a(pts[f[0]]), c(pts[f[1]]), d(pts[f[2]]);
    volume += glm::dot(a, glm::cross(c, d)) / 6.0;
  }
  for (int32_t v = 0; v < nv; ++v)
    ASSERT_GT(uses[v], 0) << "vertex " << v << " unused";
  int64_t edges = 0, boundary = 0;
  std::map<int32_t, int32_t> boundary_next;
  for (const auto &[e, c] : directed) {
    const bool twin = directed.count({e.second, e.first}) > 0;
    if (!twin) {
      ++boundary;
      ++edges;
      // The boundary runs opposite to the missing face: e.second -> e.first.
      ASSERT_EQ(boundary_next.count(e.second), 0u) << "vertex " << e.second << " pinched";
      boundary_next[e.second] = e.first;
    } else if (e.first < e.second) {
      ++edges;
    }
  }
  // Vertex fans: faces around each vertex connected through shared edges.
  std::vector<std::vector<int32_t>> vf(static_cast<std::size_t>(nv));
  for (int32_t i = 0; i < static_cast<int32_t>(faces.size()); ++i)
    for (int32_t v : faces[i])
      vf[v].push_back(i);
  for (int32_t v = 0; v < nv; ++v) {
    std::map<int32_t, int32_t> next; // around v: from "in" neighbour to "out"
    for (int32_t fi : vf[v]) {
      const auto &f = faces[fi];
      int k = 0;
      while (f[k] != v)
        ++k;
      next[f[(k + 1) % 3]] = f[(k + 2) % 3];
    }
    // Follow the fan from a start with no predecessor (boundary) or any.
    std::set<int32_t> targets;
    for (auto &[a, c] : next)
      targets.insert(c);
    int32_t start = next.begin()->first;
    for (auto &[a, c] : next)
      if (!targets.count(a))
        start = a;
    std::size_t walked = 0;
    for (int32_t x = start; next.count(x) && walked <= next.size();) {
      ++walked;
      x = next[x];
      if (x == start)
        break;
    }
    ASSERT_EQ(walked, next.size()) << "faces at vertex " << v << " form more than one fan";
  }
  int64_t loops = 0;
  std::set<int32_t> seen;
  for (const auto &[s, t] : boundary_next) {
    if (seen.count(s))
      continue;
    ++loops;
    for (int32_t x = s; !seen.count(x); x = boundary_next.at(x))
      seen.insert(x);
  }
  EXPECT_EQ(loops, want.boundary_loops);
  if (want.closed) {
    EXPECT_EQ(boundary, 0);
    EXPECT_GT(volume, 0.0) << "closed mesh faces inward";
  }
  EXPECT_EQ(nv - edges + static_cast<int64_t>(faces.size()), want.euler);
  EXPECT_EQ(b.stats.topology.euler, want.euler);
  EXPECT_EQ(b.stats.topology.boundary_loops, want.boundary_loops);
  EXPECT_EQ(b.stats.non_edge_faces, 0);
  EXPECT_TRUE(find_self_intersections(pts, faces).empty());
#if VELOGROW_HAVE_CGAL
  EXPECT_FALSE(cgal_self_intersects(pts, faces)) << "CGAL found a self-intersection";
#endif
}

// Both methods, and decimated to a quarter of the faces.
void verify_all(const Surface &s, const Expect &want, const std::string &what) {
  ASSERT_TRUE(measure(s).ok) << what << ": " << measure(s).problem;
  for (BakeMethod m : {BakeMethod::Triangulation, BakeMethod::Outermost}) {
    BakeOptions o;
    o.method = m;
    const BakedMesh b = bake(s, o);
    const std::string tag = what + " / " + to_string(m);
    verify(b, want, tag);
    ASSERT_EQ(static_cast<int32_t>(b.mesh.n_vertices()), s.num_points()) << tag;
    for (int32_t i = 0; i < s.num_points(); ++i) {
      const auto &p = b.mesh.point(b.mesh.vertex_handle(static_cast<unsigned>(i)));
      ASSERT_EQ(p[0], s.positions()[i].x);
      ASSERT_EQ(p[2], s.positions()[i].z);
    }
    if (m == BakeMethod::Triangulation) {
      EXPECT_EQ(b.stats.repairs, 0);
    }
    std::printf("[ bake ] %-28s %-13s faces %7lld  selected %7lld  repairs %5lld (removed %lld "
                "flipped %lld filled %lld)\n",
                what.c_str(), to_string(m).c_str(), static_cast<long long>(b.stats.topology.faces),
                static_cast<long long>(b.stats.selected_faces),
                static_cast<long long>(b.stats.repairs),
                static_cast<long long>(b.stats.removed_faces),
                static_cast<long long>(b.stats.flipped_faces),
                static_cast<long long>(b.stats.filled_faces));
  }
  BakeOptions d;
  d.target_faces = static_cast<int64_t>(s.triangle_list().size()) / 4;
  const BakedMesh dec = bake(s, d);
  verify(dec, want, what + " / decimated");
  EXPECT_FALSE(dec.stats.decimation_undone);
  EXPECT_LT(dec.stats.topology.faces, dec.stats.faces_before_decimation);
  for (auto v : dec.mesh.vertices()) {
    // Decimation keeps surviving vertices on their points.
    const int32_t p = dec.point_index[v.idx()];
    ASSERT_EQ(dec.mesh.point(v)[1], s.positions()[p].y);
  }
}

Surface inflated_sphere() {
  Surface s = make_sphere(4.0f, Params{});
  for (int step = 0; step < 30; ++step) {
    for (int32_t i = 0; i < s.num_points(); ++i)
      s.velocities()[i] = s.normals()[i] * 2.0f;
    s.step();
  }
  return s;
}

Surface gaussian_bump() {
  Surface s = make_plane(14.0f, 14.0f, Params{});
  for (int step = 0; step < 20; ++step) {
    for (int32_t i = 0; i < s.num_points(); ++i) {
      const glm::vec3 p = s.positions()[i];
      s.velocities()[i] = {0.0f, 0.0f, 4.0f * std::exp(-(p.x * p.x + p.y * p.y) / 8.0f)};
    }
    s.step();
  }
  return s;
}

Surface concave_dent() {
  Surface s = make_sphere(6.0f, Params{});
  for (int step = 0; step < 20; ++step) {
    for (int32_t i = 0; i < s.num_points(); ++i) {
      const glm::vec3 p = s.positions()[i];
      const float d2 = p.x * p.x + p.y * p.y;
      const float w = p.z > 0.0f ? std::exp(-d2 / 6.0f) : 0.0f;
      s.velocities()[i] = -s.normals()[i] * (3.0f * w);
    }
    s.step();
  }
  return s;
}

Surface approaching_sheets() {
  Surface s = velogrow::testing::facing_sheets(2.0f);
  for (int step = 0; step < 60; ++step) {
    for (int32_t i = 0; i < s.num_points(); ++i)
      s.velocities()[i] = {0.0f, 0.0f, s.positions()[i].z < 0.0f ? 1.0f : -1.0f};
    s.step();
  }
  return s;
}

Surface torus_from_mesh() {
  std::vector<glm::vec3> v;
  std::vector<int32_t> idx, sizes;
  const int nu = 24, nv = 12;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const float u = 2.0f * std::numbers::pi_v<float> * i / nu;
      const float w = 2.0f * std::numbers::pi_v<float> * j / nv;
      v.push_back({(6.0f + 2.0f * std::cos(w)) * std::cos(u),
                   (6.0f + 2.0f * std::cos(w)) * std::sin(u), 2.0f * std::sin(w)});
    }
  auto id = [&](int i, int j) { return static_cast<int32_t>((i % nu) * nv + (j % nv)); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      idx.insert(idx.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      sizes.push_back(4);
    }
  return from_mesh(v, idx, sizes, Params{});
}

Surface cube_from_mesh() {
  std::vector<glm::vec3> v;
  for (int k = 0; k < 8; ++k)
    v.push_back({k & 1 ? 3.0f : -3.0f, k & 2 ? 3.0f : -3.0f, k & 4 ? 3.0f : -3.0f});
  const std::vector<int32_t> idx = {0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4,
                                    2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5};
  const std::vector<int32_t> sizes(6, 4);
  return from_mesh(v, idx, sizes, Params{});
}

// A corner of a cube cut off: three faces on the axis planes and a slanted
// one, x + y + z = 9, whose fan faces are coplanar up to float rounding.
Surface tetrahedron_from_mesh() {
  const std::vector<glm::vec3> v = {{0, 0, 0}, {9, 0, 0}, {0, 9, 0}, {0, 0, 9}};
  const std::vector<std::array<int32_t, 3>> f = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return from_mesh(v, f, Params{});
}

} // namespace

TEST(Bake, Primitives) {
  verify_all(make_sphere(5.0f, Params{}), {2, 0, true}, "sphere");
  verify_all(make_disc(5.0f, Params{}), {1, 1, false}, "disc");
  verify_all(make_plane(8.0f, 6.0f, Params{}), {1, 1, false}, "plane");
}

TEST(Bake, SurfacesFromMeshes) {
  verify_all(cube_from_mesh(), {2, 0, true}, "cube from_mesh");
  verify_all(torus_from_mesh(), {0, 0, true}, "torus from_mesh");
  // Orientations evaluated in double alone found a few hundred touching
  // pairs among the slanted face's fans; each decimation round then failed
  // its check and the mesh came back undecimated.
  verify_all(tetrahedron_from_mesh(), {2, 0, true}, "tetrahedron from_mesh");
}

TEST(Bake, GrownSurfaces) {
  verify_all(inflated_sphere(), {2, 0, true}, "inflated sphere");
  verify_all(gaussian_bump(), {1, 1, false}, "gaussian bump");
  verify_all(concave_dent(), {2, 0, true}, "concave dent");
  const Surface sheets = approaching_sheets();
  ASSERT_EQ(sheets.count_components(), 2);
  verify_all(sheets, {2, 2, false}, "two held sheets");
}

TEST(Bake, OutermostRuleMatchesTheRingsOnASphere) {
  // On a convex, evenly sampled sphere the thesis' rule alone should pick the
  // surface's own triangles.
  const Surface s = make_sphere(5.0f, Params{});
  const BakedMesh b = bake(s, {.method = BakeMethod::Outermost});
  EXPECT_EQ(b.stats.selected_faces, static_cast<int64_t>(s.triangle_list().size()));
  EXPECT_EQ(b.stats.repairs, 0);
}

TEST(Bake, OutermostSkipsASunkenPointAndTheRepairRestoresIt) {
  // An octahedron whose top face carries a centre point of valence 3: the
  // 3-cycle of its neighbours is a candidate triangle. Sunk below that
  // triangle, the point is not outermost and the thesis' rule covers it.
  Params p;
  p.r_min = 0.1f;
  p.r_max = 10.0f;
  const float r = 2.0f;
  std::vector<glm::vec3> v = {{r, 0, 0}, {-r, 0, 0}, {0, r, 0}, {0, -r, 0}, {0, 0, r}, {0, 0, -r}};
  v.push_back((v[0] + v[2] + v[4]) / 3.0f * 0.7f);
  std::vector<Tri> f = {{0, 2, 6}, {2, 4, 6}, {4, 0, 6}, {2, 1, 4}, {1, 3, 4},
                        {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  Surface s = Surface::from_triangles(v, f, p);
  s.normals()[6] = glm::normalize(glm::vec3(1.0f, 1.0f, 1.0f));
  ASSERT_TRUE(measure(s).ok) << measure(s).problem;
  const auto raw = select_outermost(s);
  const bool covers = std::any_of(raw.begin(), raw.end(), [](const Tri &t) {
    return std::set<int32_t>(t.begin(), t.end()) == std::set<int32_t>{0, 2, 4};
  });
  EXPECT_TRUE(covers) << "the rule should choose the outer triangle 0-2-4";
  const BakedMesh b = bake(s, {.method = BakeMethod::Outermost});
  EXPECT_GE(b.stats.removed_faces, 1);
  verify(b, {2, 0, true}, "sunken point");
}

TEST(Bake, NormalsColorsUvsFollowThePoints) {
  Surface s = make_sphere(4.0f, Params{});
  for (int32_t i = 0; i < s.num_points(); ++i)
    s.colors()[i] = {1.0f, 0.5f, 0.0f};
  const BakedMesh b = bake(s);
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const auto vh = b.mesh.vertex_handle(static_cast<unsigned>(i));
    EXPECT_EQ(b.mesh.normal(vh)[0], s.normals()[i].x);
    EXPECT_EQ(b.mesh.texcoord2D(vh)[1], s.uvs()[i].y);
    EXPECT_EQ(b.mesh.color(vh)[0], 255);
    EXPECT_EQ(b.mesh.color(vh)[1], 128);
    EXPECT_EQ(b.mesh.color(vh)[2], 0);
  }
  const BakedMesh f = bake(s, {.normals = BakeNormals::Faces});
  for (int32_t i = 0; i < s.num_points(); ++i) {
    const auto n = f.mesh.normal(f.mesh.vertex_handle(static_cast<unsigned>(i)));
    EXPECT_NEAR(n.norm(), 1.0, 1e-5);
    EXPECT_GT(glm::dot(glm::vec3(n[0], n[1], n[2]), glm::normalize(s.positions()[i])), 0.95f);
  }
}

TEST(Bake, DecimationToAnErrorKeepsFlatPlanesCheap) {
  const Surface s = make_plane(20.0f, 20.0f, Params{});
  BakeOptions o;
  o.max_error = 1e-3;
  const BakedMesh b = bake(s, o);
  verify(b, {1, 1, false}, "flat plane, max_error");
  EXPECT_LT(b.stats.topology.faces * 4, b.stats.faces_before_decimation);
}

TEST(Bake, DecimationToAnErrorKeepsEveryPointWithinIt) {
  // A curved surface, where the bound is what stops the collapses: every
  // point of the surface lies within max_error of the decimated mesh.
  Surface s = make_sphere(4.0f, Params{});
  for (int k = 0; k < 10; ++k) { // off round, so the error differs by place
    for (int32_t i = 0; i < s.num_points(); ++i) {
      const glm::vec3 p = s.positions()[i];
      s.velocities()[i] = s.normals()[i] * (1.0f + 0.8f * std::sin(1.3f * p.x) * std::cos(p.z));
    }
    s.step(1);
  }
  for (const double bound : {0.05, 0.2}) {
    BakeOptions o;
    o.max_error = bound;
    const BakedMesh b = bake(s, o);
    verify(b, {2, 0, true}, "bumpy sphere, max_error");
    EXPECT_LT(b.stats.topology.faces * 3, b.stats.faces_before_decimation * 2) << bound;
    const auto faces = b.face_list();
    const auto pts = points_of(b);
    double worst = 0.0;
    for (int32_t i = 0; i < s.num_points(); ++i) {
      const glm::dvec3 p(s.positions()[i]);
      double d2 = INFINITY;
      for (const auto &f : faces)
        d2 = std::min(d2, velogrow::testing::point_triangle_distance2(p, glm::dvec3(pts[f[0]]),
                                                                      glm::dvec3(pts[f[1]]),
                                                                      glm::dvec3(pts[f[2]])));
      worst = std::max(worst, std::sqrt(d2));
    }
    EXPECT_LE(worst, bound * (1.0 + 1e-4)) << bound;
    EXPECT_GT(worst, 0.3 * bound) << bound; // the bound, not the face count, held it back
  }
}

TEST(Bake, ExportRoundTrips) {
  Surface s = make_sphere(4.0f, Params{});
  for (int32_t i = 0; i < s.num_points(); ++i)
    s.colors()[i] = {0.2f, 0.4f, 1.0f};
  const BakedMesh b = bake(s);
  const auto dir =
      std::filesystem::temp_directory_path() / ("velogrow_bake_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  for (const char *ext : {".obj", ".ply", ".off", ".stl", ".PLY"}) {
    const std::string path = (dir / (std::string("m") + ext)).string();
    save_mesh(b, path);
    OpenMesh::TriMesh_ArrayKernelT<> back;
    OpenMesh::IO::Options opt;
    back.request_vertex_colors();
    back.request_vertex_texcoords2D();
    opt += OpenMesh::IO::Options::VertexColor;
    opt += OpenMesh::IO::Options::VertexTexCoord;
    ASSERT_TRUE(OpenMesh::IO::read_mesh(back, path, opt)) << path;
    EXPECT_EQ(back.n_vertices(), b.mesh.n_vertices()) << path;
    EXPECT_EQ(back.n_faces(), b.mesh.n_faces()) << path;
    if (std::string(ext) == ".ply") {
      EXPECT_TRUE(opt.vertex_has_color());
      EXPECT_EQ(back.color(back.vertex_handle(0))[2], 255);
    }
  }
  EXPECT_THROW(save_mesh(b, (dir / "m.xyz").string()), InvalidInput);
  EXPECT_THROW(save_mesh(b, (dir / "missing" / "m.obj").string()), IoError);
  std::filesystem::remove_all(dir);
}

TEST(Bake, BadInputIsRefused) {
  EXPECT_THROW(bake(Surface{}), InvalidInput);
  Surface s = make_sphere(4.0f, Params{});
  s.positions()[3] = {NAN, 0.0f, 0.0f};
  try {
    bake(s);
    FAIL() << "expected InvalidInput";
  } catch (const InvalidInput &e) {
    EXPECT_NE(std::string(e.what()).find("point 3"), std::string::npos) << e.what();
  }
  const Surface ok = make_sphere(4.0f, Params{});
  EXPECT_THROW(bake(ok, {.target_faces = -5}), InvalidInput);
  EXPECT_THROW(bake(ok, {.max_error = -1.0}), InvalidInput);
  EXPECT_THROW(parse_bake_method("delaunay"), InvalidInput);
  EXPECT_THROW(parse_bake_normals("vertex"), InvalidInput);
}

TEST(Bake, DecimationKeepsIntersectionsTheBakeAlreadyHad) {
  // Two loose cubes that overlap: the bake crosses itself where they meet,
  // and decimation must neither fix nor count those crossings (it used to
  // count them as its own in every round and give up undecimated).
  std::vector<glm::vec3> v;
  std::vector<int32_t> idx, sizes;
  const std::vector<int32_t> quads = {0, 2, 3, 1, 4, 5, 7, 6, 0, 1, 5, 4,
                                      2, 6, 7, 3, 0, 4, 6, 2, 1, 3, 7, 5};
  for (float shift : {0.0f, 4.1f}) {
    const auto base = static_cast<int32_t>(v.size());
    for (int k = 0; k < 8; ++k)
      v.push_back({(k & 1 ? 3.0f : -3.0f) + shift, k & 2 ? 3.0f : -3.0f, k & 4 ? 3.0f : -3.0f});
    for (int32_t q : quads)
      idx.push_back(base + q);
    sizes.insert(sizes.end(), 6, 4);
  }
  const Surface s = from_mesh(v, idx, sizes, Params{});
  const BakedMesh plain = bake(s);
  const auto crossings0 = find_self_intersections(points_of(plain), plain.face_list()).size();
  ASSERT_GT(crossings0, 0u);
  BakeOptions o;
  o.target_faces = static_cast<int64_t>(plain.mesh.n_faces()) / 4;
  const BakedMesh dec = bake(s, o);
  EXPECT_FALSE(dec.stats.decimation_undone);
  EXPECT_EQ(dec.stats.decimation_rounds, 1);
  EXPECT_LT(dec.stats.topology.faces, plain.stats.topology.faces / 2);
  EXPECT_EQ(dec.stats.topology.components, 2);
  EXPECT_EQ(find_self_intersections(points_of(dec), dec.face_list()).size(), crossings0);
}

TEST(Bake, SelfIntersectionFinderSeesACrossing) {
  const std::vector<glm::vec3> p = {{0, 0, 0},        {2, 0, 0},       {0, 2, 0},
                                    {0.5f, 0.5f, -1}, {0.5f, 0.5f, 1}, {3, 3, 0}};
  const std::vector<Tri> crossing = {{0, 1, 2}, {3, 4, 5}};
  EXPECT_EQ(find_self_intersections(p, crossing).size(), 1u);
  const std::vector<glm::vec3> q = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 1}, {5, 5, 5}};
  EXPECT_TRUE(find_self_intersections(q, std::vector<Tri>{{0, 1, 2}, {0, 3, 4}}).empty());
}

namespace {
struct MeshArrays {
  std::vector<std::array<float, 3>> points, normals;
  std::vector<std::array<float, 2>> uvs;
  std::vector<std::array<uint8_t, 3>> colors;
  std::vector<std::array<int32_t, 3>> faces;
  std::vector<int32_t> index;
};
MeshArrays arrays_of(const BakedMesh &b) {
  MeshArrays a;
  for (auto v : b.mesh.vertices()) {
    const auto p = b.mesh.point(v), n = b.mesh.normal(v);
    const auto t = b.mesh.texcoord2D(v);
    const auto c = b.mesh.color(v);
    a.points.push_back({p[0], p[1], p[2]});
    a.normals.push_back({n[0], n[1], n[2]});
    a.uvs.push_back({t[0], t[1]});
    a.colors.push_back({c[0], c[1], c[2]});
  }
  a.faces = b.face_list();
  a.index = b.point_index;
  return a;
}
BakedMesh rebuild(const MeshArrays &a, const BakeStats &stats) {
  return baked_mesh_from_arrays(a.points, a.normals, a.uvs, a.colors, a.faces, a.index, stats);
}
} // namespace

TEST(Bake, AMeshRebuiltFromItsArraysIsTheSameMesh) {
  Surface s = make_sphere(5.0f, Params{});
  BakeOptions o;
  o.target_faces = 300;
  const BakedMesh b = bake(s, o);
  const MeshArrays a = arrays_of(b);
  const BakedMesh r = rebuild(a, b.stats);
  const MeshArrays ra = arrays_of(r);
  EXPECT_EQ(ra.points, a.points);
  EXPECT_EQ(ra.normals, a.normals);
  EXPECT_EQ(ra.uvs, a.uvs);
  EXPECT_EQ(ra.colors, a.colors);
  EXPECT_EQ(ra.faces, a.faces); // in the same order and rotation
  EXPECT_EQ(ra.index, a.index);
  EXPECT_EQ(r.stats.topology.euler, 2);
  EXPECT_EQ(r.stats.topology.boundary_loops, 0);
  EXPECT_EQ(r.stats.faces_before_decimation, b.stats.faces_before_decimation);
}

TEST(Bake, AMeshFromBadArraysIsRefused) {
  const BakedMesh b = bake(make_sphere(3.0f, Params{}), {});
  const MeshArrays good = arrays_of(b);
  const auto refused = [&](const MeshArrays &a, const std::string &words) {
    try {
      rebuild(a, b.stats);
      ADD_FAILURE() << "accepted; expected: " << words;
    } catch (const InvalidInput &e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  MeshArrays a = good;
  a.faces.push_back(a.faces[0]); // a third face on the edges of face 0
  refused(a, "does not fit a manifold");
  a = good;
  std::swap(a.faces[3][1], a.faces[3][2]); // turned against its neighbours
  refused(a, "does not fit a manifold");
  a = good;
  a.faces[2][1] = a.faces[2][0];
  refused(a, "repeats a vertex");
  a = good;
  a.faces[1][2] = static_cast<int32_t>(a.points.size());
  refused(a, "uses vertex");
  a = good;
  a.uvs.pop_back();
  refused(a, "uvs");
  a = good;
  a.normals[5][1] = std::nanf("");
  refused(a, "vertex 5 has a non-finite normal");
  a = good;
  a.index[7] = -1;
  refused(a, "negative point index");
}
