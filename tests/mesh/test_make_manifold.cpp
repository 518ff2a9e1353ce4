// Issue 37: no non-manifold edge or vertex reaches an output (make_manifold, the last check).
#include <gtest/gtest.h>

#include <vector>

#include "crust/mesh/make_manifold.hpp"
#include "crust/mesh/mesh_topology.hpp"

namespace crust {
namespace {

/// A closed tetrahedron over vertices a, b, c, d (outward for a positive orientation).
void add_tetrahedron(std::vector<Triangle>& t, PointId a, PointId b, PointId c, PointId d) {
  t.push_back({a, c, b}), t.push_back({a, b, d}), t.push_back({a, d, c}), t.push_back({b, c, d});
}

TEST(MakeManifold, TwoTetrahedraSharingAVertexBecomeTwoClosedSurfacesThroughOneInputPoint) {
  Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  mesh.vertex_input_index = {10, 11, 12, 13, 14, 15, 16};
  add_tetrahedron(mesh.triangles, 0, 1, 2, 3);
  add_tetrahedron(mesh.triangles, 0, 5, 4, 6);
  ASSERT_EQ(analyze_topology(mesh).nonmanifold_vertices, 1u);
  const ManifoldRepair r = make_manifold(mesh);
  EXPECT_EQ(r.pinched_vertices, 1u);
  EXPECT_EQ(r.vertices_split, 1u);
  EXPECT_EQ(r.triangles_removed, 0u);
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_TRUE(t.is_closed_manifold());
  EXPECT_EQ(t.components, 2u);
  ASSERT_EQ(mesh.vertices.size(), 8u);
  EXPECT_EQ(mesh.vertices[7], mesh.vertices[0]) << "the copy is at the same point";
  EXPECT_EQ(mesh.vertex_input_index[7], 10u) << "and stands for the same input point";
}

TEST(MakeManifold, AnEdgeOfThreeTrianglesKeepsAConsistentPair) {
  // a fin: triangles (0 1 2) and (1 0 3) are a consistently oriented pair over edge 0-1, and a
  // third (0 1 4) runs it the way the first does
  Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  mesh.triangles = {{0, 1, 2}, {0, 1, 4}, {1, 0, 3}};
  ASSERT_EQ(analyze_topology(mesh).nonmanifold_edges, 1u);
  const ManifoldRepair r = make_manifold(mesh);
  EXPECT_EQ(r.nonmanifold_edges, 1u);
  EXPECT_EQ(r.triangles_removed, 1u);
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_TRUE(t.is_consistently_oriented());
  EXPECT_EQ(mesh.triangles, (std::vector<Triangle>{{0, 1, 2}, {1, 0, 3}}));
}

TEST(MakeManifold, AManifoldMeshComesBackUnchanged) {
  Mesh mesh;
  mesh.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  add_tetrahedron(mesh.triangles, 0, 1, 2, 3);
  const Mesh before = mesh;
  const ManifoldRepair r = make_manifold(mesh);
  EXPECT_EQ(r.nonmanifold_edges + r.pinched_vertices, 0u);
  EXPECT_EQ(mesh.triangles, before.triangles);
  EXPECT_EQ(mesh.vertices, before.vertices);
}

}  // namespace
}  // namespace crust
