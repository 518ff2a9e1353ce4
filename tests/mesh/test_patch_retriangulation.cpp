// Re-triangulating a patch in a plane: folds from a vertex moved beyond its neighbours are
// mended with every vertex kept, holes inside a patch are closed, and a patch that does not
// project onto a simple polygon is refused.
#include <gtest/gtest.h>

#include <vector>

#include "crust/mesh/inspect.hpp"
#include "mesh/patch_retriangulation.hpp"
#include "support/reconstruction_checks.hpp"

namespace crust {
namespace {

/// An n x n grid of unit squares in the plane z = 0, two triangles each, counter-clockwise
/// seen from +z.
Mesh grid_mesh(int n) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.push_back({double(i), double(j), 0});
  const auto at = [&](int i, int j) { return static_cast<PointId>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

TEST(PatchRetriangulation, AVertexMovedBeyondItsNeighboursIsUnfoldedWithEveryVertexKept) {
  Mesh m = grid_mesh(8);
  const Topology before = analyze_topology(m);
  m.vertices[4 * 9 + 4] = {5.6, 4.5, 0.05};  // across its neighbour (5, 4): its star folds
  ASSERT_GT(test::count_fold_overs(m), 0u);
  const std::vector<Vec3> up(m.vertices.size(), Vec3{0, 0, 1});
  EXPECT_EQ(unfold_by_patches(m.vertices, m.triangles, &up), 0u);
  EXPECT_EQ(test::count_fold_overs(m), 0u);
  const Topology after = analyze_topology(m);
  EXPECT_EQ(after.nonmanifold_edges + after.inconsistent_edges + after.duplicate_triangles, 0u);
  EXPECT_EQ(after.boundary_loops, before.boundary_loops);
  EXPECT_EQ(m.triangles.size(), 128u);
  for (const Triangle& t : m.triangles) {  // every triangle faces +z
    EXPECT_GT(cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]).z, 0);
  }
}

TEST(PatchRetriangulation, AHoleInsideThePatchIsClosedAndAnEdgeOnPatchIsRefused) {
  Mesh m = grid_mesh(6);
  const PointId centre = 3 * 7 + 3;
  std::vector<Triangle> kept;  // the centre's six triangles removed: a hole of 6 edges
  for (const Triangle& t : m.triangles)
    if (t[0] != centre && t[1] != centre && t[2] != centre) kept.push_back(t);
  m.triangles = kept;
  ASSERT_EQ(analyze_topology(m).boundary_loops, 2u);
  const VertexTriangles vt = vertex_triangles(m.triangles, m.vertices.size());
  std::vector<FaceId> patch;  // the ring around the hole
  for (FaceId t = 0; t < m.triangles.size(); ++t)
    for (const PointId v : m.triangles[t])
      if (norm(m.vertices[v] - m.vertices[centre]) < 1.5) patch.push_back(t);
  std::sort(patch.begin(), patch.end());
  patch.erase(std::unique(patch.begin(), patch.end()), patch.end());
  const auto r = retriangulate_patch(m.vertices, m.triangles, vt, patch, {0, 0, 1});
  ASSERT_TRUE(r.has_value());
  // Same vertices, one loop fewer: filling the 6-gon takes 4 triangles more (Euler).
  EXPECT_EQ(r->size(), patch.size() + 6 - 2);
  Mesh filled = m;
  std::vector<Triangle> out;
  for (FaceId t = 0; t < m.triangles.size(); ++t)
    if (!std::binary_search(patch.begin(), patch.end(), t)) out.push_back(m.triangles[t]);
  out.insert(out.end(), r->begin(), r->end());
  filled.triangles = out;
  const Topology t = analyze_topology(filled);
  EXPECT_EQ(t.boundary_loops, 1u);
  EXPECT_EQ(t.nonmanifold_edges + t.inconsistent_edges + t.duplicate_triangles, 0u);
  // Seen edge on (a plane normal in the mesh's plane) the patch is no polygon: refused.
  EXPECT_FALSE(retriangulate_patch(m.vertices, m.triangles, vt, patch, {1, 0, 0}).has_value());
  // Seen from below, the loop turns the wrong way: refused.
  EXPECT_FALSE(retriangulate_patch(m.vertices, m.triangles, vt, patch, {0, 0, -1}).has_value());
}

}  // namespace
}  // namespace crust
