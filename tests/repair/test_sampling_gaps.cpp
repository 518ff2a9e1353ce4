// Sampling gaps beyond the 50-edge limit: closed where points lie under the patch, left open
// where nobody scanned (repair.max_gap_fraction, repair.gap_support).
#include <gtest/gtest.h>

#include "crust/repair/hole_filling.hpp"
#include "crust/mesh/mesh_topology.hpp"
#include "mesh/disc_patch.hpp"
#include "mesh/embedded_hole_fill.hpp"
#include "repair/boundary_loops.hpp"
#include "support/meshes.hpp"

namespace crust {
namespace {

constexpr std::size_t kGrid = 60;
constexpr std::size_t kHoleLow = 20, kHoleHigh = 34;  // a 14 x 14 quad hole: 56 edges

bool in_hole(std::size_t i, std::size_t j) { return i >= kHoleLow && i < kHoleHigh && j >= kHoleLow && j < kHoleHigh; }

/// A flat 60 x 60 grid without the triangles of a 14 x 14 quad square: 56 boundary edges,
/// more than the thesis's 50, less than sqrt(T) (about 82); its outer rim (240 edges) is
/// more than sqrt(T). The hole's 13 x 13 inner vertices stay in the point list, unused.
Mesh grid_with_square_gap() {
  Mesh mesh = test::square_grid(kGrid, kGrid);
  std::vector<Triangle> kept;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    if (!in_hole((f / 2) % kGrid, (f / 2) / kGrid)) kept.push_back(mesh.triangles[f]);
  mesh.triangles = std::move(kept);
  return mesh;
}

HoleFillingStats fill(Mesh& mesh, const RepairParams& params = {}) {
  const std::vector<Vec3> normals(mesh.vertices.size(), Vec3{0, 0, 1});
  return fill_holes(mesh.vertices, normals, mesh.triangles, params);
}

TEST(SamplingGaps, AGapOverUnusedPointsIsClosed) {
  Mesh mesh = grid_with_square_gap();
  ASSERT_EQ(analyze_topology(mesh).boundary_loops, 2u);
  const HoleFillingStats s = fill(mesh);
  EXPECT_EQ(s.gaps_filled + s.polyline_filled, 1u);
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.boundary_loops, 1u) << "the gap is closed, the outer rim stays open";
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_EQ(t.euler_characteristic, 1) << "a disc again";
}

TEST(SamplingGaps, ARegionWithoutPointsStaysOpen) {
  Mesh mesh = grid_with_square_gap();
  // Nobody scanned the square: its inner points are gone (moved far away, still unused).
  for (std::size_t j = kHoleLow + 1; j < kHoleHigh; ++j)
    for (std::size_t i = kHoleLow + 1; i < kHoleHigh; ++i) mesh.vertices[j * (kGrid + 1) + i].z = 100;
  const HoleFillingStats s = fill(mesh);
  EXPECT_GE(s.gaps_unsupported, 1u);
  EXPECT_EQ(s.gaps_filled + s.polyline_filled, 0u);
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.boundary_loops, 2u);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
}

TEST(SamplingGaps, OffLeavesTheGapOpen) {
  Mesh mesh = grid_with_square_gap();
  RepairParams params;
  params.max_gap_fraction = 0;
  const HoleFillingStats s = fill(mesh, params);
  EXPECT_EQ(s.gaps_filled + s.polyline_filled + s.gaps_unsupported, 0u);
  EXPECT_EQ(analyze_topology(mesh).boundary_loops, 2u);
}

TEST(SamplingGaps, ALargerSupportRadiusClosesTheUnscannedSquareToo) {
  // The rule is the distance: 7 edges from the hole's middle to its rim.
  Mesh mesh = grid_with_square_gap();
  for (std::size_t j = kHoleLow + 1; j < kHoleHigh; ++j)
    for (std::size_t i = kHoleLow + 1; i < kHoleHigh; ++i) mesh.vertices[j * (kGrid + 1) + i].z = 100;
  RepairParams params;
  params.gap_support = 10;
  fill(mesh, params);
  EXPECT_EQ(analyze_topology(mesh).boundary_loops, 1u);
}

TEST(SamplingGaps, TheRimOfAnOpenSheetStaysOpenWhateverTheSupport) {
  // A sheet with one side bent up steeply (and a rim that zigzags a little in height, so that
  // a fill has no flat triangle): coned and filled in an embedding, its rim would double the
  // sheet back onto itself, over points everywhere and, along the bent side, not even folded
  // by more than the limit. The fill faces against the sheet: refused.
  constexpr std::size_t n = 30;
  Mesh mesh = test::square_grid(n, n);
  for (std::size_t j = 0; j <= n; ++j) mesh.vertices[j * (n + 1)].z = 2.0 / n;
  for (std::size_t k = 0; k <= n; k += 2) {  // no three rim vertices on a line
    mesh.vertices[k].z += 0.1 / n;
    mesh.vertices[n * (n + 1) + k].z += 0.1 / n;
    mesh.vertices[k * (n + 1) + n].z += 0.1 / n;
  }
  const VertexTriangles vt = vertex_triangles(mesh.triangles, mesh.vertices.size());
  const std::vector<detail::TracedLoop> loops = detail::trace_loops(mesh.vertices, {}, mesh.triangles, vt);
  ASSERT_EQ(loops.size(), 1u);
  const std::vector<std::vector<FaceId>> discs = disc_patches(mesh.triangles, vt, loops[0].vertices, 3);
  ASSERT_FALSE(discs.empty());
  ASSERT_TRUE(fill_holes_in_embedding(mesh.vertices, mesh.triangles, vt, discs[0]))
      << "the embedding does close the rim: the test is about refusing that";
  RepairParams params;
  params.max_gap_fraction = 4;  // the rim (120 edges) is a gap candidate
  params.gap_support = 100;     // and supported
  const HoleFillingStats s = fill(mesh, params);
  EXPECT_EQ(s.gaps_unsupported, 1u) << "a candidate, refused";
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.boundary_loops, 1u);
  EXPECT_EQ(t.euler_characteristic, 1);
  EXPECT_EQ(mesh.triangles.size(), 2 * n * n);
}

}  // namespace
}  // namespace crust
