// Boundary filtering (9.2) on hand-built patches.
#include <gtest/gtest.h>

#include "crust/repair/boundary_filter.hpp"
#include "crust/mesh/vertex_triangles.hpp"

namespace crust {
namespace {

// A regular grid patch of n x n points in the plane z = 0 (spacing h), triangulated.
struct Patch {
  std::vector<Vec3> points, normals;
  std::vector<Triangle> triangles;
  int n;
  explicit Patch(int size, double h = 1.0, double stretch = 0.0) : n(size) {
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double x = i * h * (1 + stretch * i / n);  // optional smooth density change
        points.push_back({x, j * h, 0});
        normals.push_back({0, 0, 1});
      }
    for (int j = 0; j + 1 < n; ++j)
      for (int i = 0; i + 1 < n; ++i) {
        const PointId a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
        triangles.push_back({a, b, c});
        triangles.push_back({a, c, d});
      }
  }
  PointId id(int i, int j) const { return static_cast<PointId>(j * n + i); }
};

TEST(BoundaryFilter, ReferentialEdgeIsTheMedianOverThePointAndItsNeighbours) {
  const Patch p(6);
  const VertexTriangles vt = vertex_triangles(p.triangles, p.points.size());
  const std::vector<std::uint8_t> removed(p.triangles.size(), 0);
  // Inside a unit grid the edges are 1 (axis) and sqrt 2 (diagonal); axis edges are the majority.
  EXPECT_DOUBLE_EQ(referential_edge(p.points, p.triangles, vt, removed, p.id(2, 2)), 1.0);
}

TEST(BoundaryFilter, RegularAndSmoothlyVaryingPatchesKeepEveryTriangle) {
  for (double stretch : {0.0, 2.0}) {
    Patch p(12, 1.0, stretch);
    const std::size_t before = p.triangles.size();
    const BoundaryFilterStats s = boundary_filter(p.points, p.normals, p.triangles, RepairParams{});
    EXPECT_EQ(s.triangles_removed, 0u) << "stretch " << stretch;
    EXPECT_EQ(p.triangles.size(), before);
  }
}

TEST(BoundaryFilter, RemovesLongTrianglesAlongAndAcrossTheBoundary) {
  Patch p(12);
  const std::size_t surface = p.triangles.size();
  // Parallel to the surface (Fig. 9.8b): a big flat triangle hanging off the edge.
  p.points.push_back({5.5, -9.0, 0});
  p.normals.push_back({0, 0, 1});
  const PointId far = static_cast<PointId>(p.points.size() - 1);
  p.triangles.push_back({p.id(11, 0), p.id(0, 0), far});
  // Perpendicular to the surface (Fig. 9.8a): a tall triangle over the far edge.
  p.points.push_back({11, 5.5, 8});
  p.normals.push_back({0, 0, 1});
  p.triangles.push_back({p.id(11, 0), p.id(11, 11), static_cast<PointId>(p.points.size() - 1)});
  const BoundaryFilterStats s = boundary_filter(p.points, p.normals, p.triangles, RepairParams{});
  EXPECT_EQ(s.triangles_removed, 2u);
  EXPECT_EQ(p.triangles.size(), surface);
}

TEST(BoundaryFilter, TheFactorDependsOnTheAngleBetweenNormals) {
  // A triangle 4 grid edges long: kept along the surface (m = 7), removed across it (m = 2).
  for (const bool across : {false, true}) {
    Patch p(12);
    const PointId a = p.id(11, 4), b = p.id(11, 8);
    p.points.push_back(across ? Vec3{11, 6, 4.5} : Vec3{15.5, 6, 0});
    p.normals.push_back({0, 0, 1});
    p.triangles.push_back({b, a, static_cast<PointId>(p.points.size() - 1)});
    const BoundaryFilterStats s = boundary_filter(p.points, p.normals, p.triangles, RepairParams{});
    EXPECT_EQ(s.triangles_removed, across ? 1u : 0u) << (across ? "across" : "along");
  }
}

}  // namespace
}  // namespace crust
