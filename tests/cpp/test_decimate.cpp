// The decimater's topological test before each collapse (collapse_is_ok):
// each of its rules refuses the collapse it is for, and lets an ordinary one
// through.
#include <gtest/gtest.h>

#include <vector>

#include "velogrow/bake/decimate.hpp"

using namespace velogrow;

namespace {

using V = BakeMesh::VertexHandle;

struct Built {
  BakeMesh mesh;
  std::vector<V> v;
};

Built build(int points, const std::vector<std::array<int, 3>> &faces) {
  Built b;
  for (int k = 0; k < points; ++k)
    b.v.push_back(b.mesh.add_vertex({static_cast<float>(k), static_cast<float>(k % 3), 0.0f}));
  for (const auto &f : faces)
    EXPECT_TRUE(b.mesh.add_face(b.v[f[0]], b.v[f[1]], b.v[f[2]]).is_valid());
  return b;
}

bool ok(const Built &b, int from, int to) {
  const auto h = b.mesh.find_halfedge(b.v[from], b.v[to]);
  EXPECT_TRUE(h.is_valid()) << from << " -> " << to;
  std::vector<int> scratch;
  return collapse_is_ok(b.mesh, h, scratch);
}

} // namespace

TEST(Decimate, CollapseOfAnOrdinaryEdgeIsOk) {
  // A hexagonal fan: centre 0, ring 1..6 (all on the boundary).
  const Built b = build(7, {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 6}, {0, 6, 1}});
  EXPECT_TRUE(ok(b, 0, 1)); // interior edge, one end inside
  EXPECT_TRUE(ok(b, 1, 0));
  EXPECT_TRUE(ok(b, 1, 2)); // boundary edge
  EXPECT_TRUE(ok(b, 2, 1));
}

TEST(Decimate, CollapseOfAnEarIsRefused) {
  // A lone triangle: each edge's triangle has its other two on the boundary.
  const Built b = build(3, {{0, 1, 2}});
  EXPECT_FALSE(ok(b, 0, 1)); // the triangle on the halfedge's side
  EXPECT_FALSE(ok(b, 1, 0)); // on the opposite's side
  EXPECT_FALSE(ok(b, 2, 0));
}

TEST(Decimate, CollapseOfAnInteriorEdgeBetweenBoundaryPointsIsRefused) {
  // A strip: bottom 0..3, top 4..7; every point on the boundary. The rung
  // (1, 5) is interior, its triangles are no ears and its ends' common
  // neighbours are its apexes 0 and 6: only the boundary rule refuses it.
  const Built b = build(8, {{0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}});
  EXPECT_FALSE(ok(b, 1, 5));
  EXPECT_FALSE(ok(b, 5, 1));
  EXPECT_TRUE(ok(b, 1, 2)); // a boundary edge of the same strip
}

TEST(Decimate, CollapseBreakingTheLinkConditionIsRefused) {
  // A tetrahedron 0, 1, 2, 3 with face (0, 1, 2) split at a point 4 inside
  // it: 0 and 1 share the neighbour 2, which is neither apex of (0, 1) (4 and
  // 3), so collapsing (0, 1) would fold the surface along 0-2 and 1-2.
  const Built b = build(5, {{0, 1, 4}, {1, 2, 4}, {2, 0, 4}, {1, 0, 3}, {2, 1, 3}, {0, 2, 3}});
  EXPECT_FALSE(ok(b, 0, 1));
  EXPECT_FALSE(ok(b, 1, 0));
  EXPECT_TRUE(ok(b, 4, 0)); // the split point's edges pass (its ring is a triangle)
}

TEST(Decimate, CollapseOfADeletedEdgeIsRefused) {
  Built b = build(7, {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 5}, {0, 5, 6}, {0, 6, 1}});
  b.mesh.request_edge_status();
  b.mesh.request_vertex_status();
  ASSERT_TRUE(ok(b, 0, 1));
  b.mesh.status(b.mesh.edge_handle(b.mesh.find_halfedge(b.v[0], b.v[1]))).set_deleted(true);
  EXPECT_FALSE(ok(b, 0, 1));
  EXPECT_TRUE(ok(b, 0, 2));
  b.mesh.status(b.v[2]).set_deleted(true);
  EXPECT_FALSE(ok(b, 0, 2));
}
