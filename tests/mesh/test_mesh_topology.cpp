#include "crust/mesh/mesh_topology.hpp"

#include <gtest/gtest.h>

#include <numbers>

#include "crust/util/error.hpp"
#include "support/meshes.hpp"

namespace crust {
namespace {

using test::annulus;
using test::concatenate;
using test::octahedron;
using test::square_grid;
using test::tetrahedron;
using test::torus_grid;

Mesh with_vertices(std::size_t n, std::vector<Triangle> triangles) {
  Mesh mesh;
  for (std::size_t i = 0; i < n; ++i) mesh.vertices.push_back({double(i), double(i * i), 1});
  mesh.triangles = std::move(triangles);
  return mesh;
}

TEST(MeshTopology, EmptyMesh) {
  const Topology t = analyze_topology(Mesh{});
  EXPECT_EQ(t.triangles, 0u);
  EXPECT_EQ(t.edges, 0u);
  EXPECT_EQ(t.components, 0u);
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_EQ(signed_volume(Mesh{}), 0.0);
}

TEST(MeshTopology, TetrahedronIsAClosedOrientedSphere) {
  const Mesh mesh = tetrahedron();
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.vertices, 4u);
  EXPECT_EQ(t.referenced_vertices, 4u);
  EXPECT_EQ(t.triangles, 4u);
  EXPECT_EQ(t.edges, 6u);
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.boundary_loops, 0u);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_TRUE(t.is_closed_manifold());
  EXPECT_TRUE(t.is_consistently_oriented());
  EXPECT_EQ(t.genus(), 0);
  EXPECT_NEAR(signed_volume(mesh), 1.0 / 6.0, 1e-15);
}

TEST(MeshTopology, FlippedFaceMakesItsThreeEdgesInconsistent) {
  Mesh mesh = tetrahedron();
  test::flip_triangle(mesh, 2);
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.inconsistent_edges, 3u);
  EXPECT_FALSE(t.is_consistently_oriented());
  EXPECT_TRUE(t.is_closed_manifold());
}

TEST(MeshTopology, InwardOrientationGivesNegativeVolume) {
  Mesh mesh = tetrahedron();
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f) test::flip_triangle(mesh, f);
  EXPECT_TRUE(analyze_topology(mesh).is_consistently_oriented());
  EXPECT_NEAR(signed_volume(mesh), -1.0 / 6.0, 1e-15);
}

TEST(MeshTopology, VolumeOfClosedMeshIgnoresTranslation) {
  const Mesh mesh = concatenate(Mesh{}, octahedron(), {10, -20, 30});
  EXPECT_NEAR(signed_volume(mesh), 4.0 / 3.0, 1e-12);
}

TEST(MeshTopology, Octahedron) {
  const Mesh mesh = octahedron();
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.referenced_vertices, 6u);
  EXPECT_EQ(t.edges, 12u);
  EXPECT_EQ(t.triangles, 8u);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_TRUE(t.is_closed_manifold());
  EXPECT_TRUE(t.is_consistently_oriented());
  EXPECT_EQ(t.genus(), 0);
  EXPECT_NEAR(signed_volume(mesh), 4.0 / 3.0, 1e-15);
}

TEST(MeshTopology, TorusGridHasGenusOne) {
  const Mesh mesh = torus_grid(8, 6, 2.0, 0.5);
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.referenced_vertices, 48u);
  EXPECT_EQ(t.triangles, 96u);
  EXPECT_EQ(t.edges, 144u);
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_TRUE(t.is_closed_manifold());
  EXPECT_TRUE(t.is_consistently_oriented());
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.genus(), 1);
  const double exact = 2 * std::numbers::pi * std::numbers::pi * 2.0 * 0.25;
  EXPECT_GT(signed_volume(mesh), 0.6 * exact);
  EXPECT_LT(signed_volume(mesh), exact);  // an inscribed polyhedron
}

TEST(MeshTopology, OpenSquareGridHasOneBoundaryLoop) {
  const Topology t = analyze_topology(square_grid(4, 3));
  EXPECT_EQ(t.referenced_vertices, 20u);
  EXPECT_EQ(t.triangles, 24u);
  EXPECT_EQ(t.edges, 4u * 4 + 3u * 5 + 12u);  // horizontal, vertical, diagonal
  EXPECT_EQ(t.boundary_edges, 2u * (4 + 3));
  EXPECT_EQ(t.boundary_loops, 1u);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_EQ(t.euler_characteristic, 1);
  EXPECT_TRUE(t.is_consistently_oriented());
  EXPECT_FALSE(t.is_closed_manifold());
  EXPECT_EQ(t.genus(), -1);
}

TEST(MeshTopology, AnnulusHasTwoBoundaryLoops) {
  const Topology t = analyze_topology(annulus(8, 2));
  EXPECT_EQ(t.referenced_vertices, 24u);
  EXPECT_EQ(t.triangles, 32u);
  EXPECT_EQ(t.edges, 56u);
  EXPECT_EQ(t.boundary_edges, 16u);
  EXPECT_EQ(t.boundary_loops, 2u);
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_TRUE(t.is_consistently_oriented());
}

TEST(MeshTopology, TwoDisjointTetrahedraAreTwoComponents) {
  const Topology t = analyze_topology(concatenate(tetrahedron(), tetrahedron(), {5, 0, 0}));
  EXPECT_EQ(t.components, 2u);
  EXPECT_EQ(t.euler_characteristic, 4);
  EXPECT_TRUE(t.is_closed_manifold());
  EXPECT_EQ(t.genus(), -1);  // genus is defined for a single component only
}

TEST(MeshTopology, BowtieHasOneNonmanifoldVertex) {
  const Topology t = analyze_topology(with_vertices(5, {{0, 1, 2}, {0, 3, 4}}));
  EXPECT_EQ(t.nonmanifold_vertices, 1u);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.components, 2u);
  EXPECT_EQ(t.boundary_edges, 6u);
  // Documented rule: loops touching at a vertex form one component of the boundary graph.
  EXPECT_EQ(t.boundary_loops, 1u);
}

TEST(MeshTopology, TetrahedraSharingAVertexPinch) {
  Mesh mesh = tetrahedron();
  mesh.vertices.push_back({-1, 0, 0});
  mesh.vertices.push_back({0, -1, 0});
  mesh.vertices.push_back({0, 0, -1});
  mesh.triangles.insert(mesh.triangles.end(), {{0, 4, 5}, {0, 6, 4}, {0, 5, 6}, {4, 6, 5}});
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.nonmanifold_vertices, 1u);
  EXPECT_EQ(t.boundary_edges, 0u);
  EXPECT_EQ(t.components, 2u);
  EXPECT_FALSE(t.is_closed_manifold());
}

TEST(MeshTopology, ThreeTrianglesOnOneEdge) {
  const Topology t = analyze_topology(with_vertices(5, {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}));
  EXPECT_EQ(t.edges, 7u);
  EXPECT_EQ(t.nonmanifold_edges, 1u);
  EXPECT_EQ(t.boundary_edges, 6u);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);  // the shared edge joins the fans of its ends
  EXPECT_EQ(t.inconsistent_edges, 0u);    // only two-triangle edges can be inconsistent
  EXPECT_EQ(t.components, 1u);
  EXPECT_FALSE(t.is_closed_manifold());
}

TEST(MeshTopology, DegenerateTriangleIsCountedAndOtherwiseIgnored) {
  Mesh mesh = tetrahedron();
  mesh.triangles.push_back({0, 0, 1});
  mesh.triangles.push_back({2, 2, 2});
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.triangles, 6u);
  EXPECT_EQ(t.degenerate_triangles, 2u);
  EXPECT_EQ(t.edges, 6u);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.euler_characteristic, 2);
  EXPECT_FALSE(t.is_closed_manifold());
  EXPECT_NEAR(signed_volume(mesh), 1.0 / 6.0, 1e-15);
}

TEST(MeshTopology, DuplicateTrianglesCountedOncePerExtraCopy) {
  Mesh mesh = tetrahedron();
  mesh.triangles.push_back(mesh.triangles[0]);
  mesh.triangles.push_back({mesh.triangles[0][1], mesh.triangles[0][0], mesh.triangles[0][2]});
  mesh.triangles.push_back({mesh.triangles[3][2], mesh.triangles[3][0], mesh.triangles[3][1]});
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.duplicate_triangles, 3u);
  EXPECT_EQ(t.nonmanifold_edges, 5u);  // all but edge 0-3, which no copied face contains
  EXPECT_FALSE(t.is_closed_manifold());
}

TEST(MeshTopology, UnreferencedVerticesAreNotInTheEulerCharacteristic) {
  Mesh mesh = tetrahedron();
  mesh.vertices.push_back({7, 7, 7});
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.vertices, 5u);
  EXPECT_EQ(t.referenced_vertices, 4u);
  EXPECT_EQ(t.euler_characteristic, 2);
}

TEST(MeshTopology, OutOfRangeIndexThrows) {
  Mesh mesh = tetrahedron();
  mesh.triangles.push_back({0, 1, 4});
  EXPECT_THROW(analyze_topology(mesh), Error);
  EXPECT_THROW(signed_volume(mesh), Error);
}

TEST(MeshTopology, LargeTorusGrid) {
  const Topology t = analyze_topology(torus_grid(600, 400));
  EXPECT_EQ(t.triangles, 480000u);
  EXPECT_EQ(t.edges, 720000u);
  EXPECT_EQ(t.euler_characteristic, 0);
  EXPECT_EQ(t.genus(), 1);
  EXPECT_TRUE(t.is_consistently_oriented());
}

}  // namespace
}  // namespace crust
