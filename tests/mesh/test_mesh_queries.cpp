// The mesh queries the repair, the replay and the translation back share.
#include <gtest/gtest.h>

#include "crust/mesh/mesh_queries.hpp"
#include "support/meshes.hpp"

namespace crust {
namespace {

TEST(MeshQueries, BoundaryEdgesOfAGridAreItsRim) {
  const Mesh grid = test::square_grid(7, 5);
  EXPECT_EQ(count_boundary_edges(grid.triangles, grid.vertices.size()), 2u * (7 + 5));
  const Mesh closed = test::octahedron();
  EXPECT_EQ(count_boundary_edges(closed.triangles, closed.vertices.size()), 0u);
}

TEST(MeshQueries, AFlippedTriangleIsTheOnlyFoldOver) {
  Mesh mesh = test::octahedron();
  EXPECT_TRUE(fold_over_triangles(mesh).empty());
  test::flip_triangle(mesh, 3);
  EXPECT_EQ(fold_over_triangles(mesh), (std::vector<FaceId>{3}));
  EXPECT_TRUE(faces_against({0, 0, 1}, {0, 0, -2}));
  EXPECT_FALSE(faces_against({0, 0, 1}, {0, 0, 0})) << "no neighbours: nothing to face against";
}

}  // namespace
}  // namespace crust
