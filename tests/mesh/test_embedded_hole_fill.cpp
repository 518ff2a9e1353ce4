// Filling holes in a plane embedding of the patch around them: a hole across a thin fold (no
// plane projects its surroundings onto a simple polygon) is closed with a valid disc, and
// patches that are not discs, or holes that touch themselves, are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <vector>

#include "crust/mesh/mesh_topology.hpp"
#include "mesh/embedded_hole_fill.hpp"
#include "mesh/patch_retriangulation.hpp"
#include "support/meshes.hpp"

namespace crust {
namespace {

constexpr std::size_t kN = 10;
PointId at(std::size_t i, std::size_t j) { return static_cast<PointId>(j * (kN + 1) + i); }

/// A 10 x 10 grid (unit square) without the quads in `removed` ({i, j} of their lower left
/// corner).
Mesh grid_without(const std::set<std::pair<std::size_t, std::size_t>>& removed) {
  Mesh grid = test::square_grid(kN, kN);
  std::vector<Triangle> kept;
  for (std::size_t f = 0; f < grid.triangles.size(); ++f)
    if (!removed.contains({(f / 2) % kN, (f / 2) / kN})) kept.push_back(grid.triangles[f]);
  grid.triangles = std::move(kept);
  return grid;
}

std::vector<FaceId> patch_around(const Mesh& m, const VertexTriangles& vt, const std::vector<PointId>& hole, int rings) {
  std::vector<FaceId> patch = triangles_at(vt, hole);
  for (int r = 1; r < rings; ++r) patch = grow_patch(m.triangles, vt, patch);
  return patch;
}

Vec3 patch_normal(const Mesh& m, const std::vector<FaceId>& patch) {
  Vec3 n{};
  for (const FaceId f : patch) {
    const Triangle& t = m.triangles[f];
    n += cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]);
  }
  return n;
}

/// A thin part folded back: the grid's u columns run along a hairpin in the xz plane (leg A
/// at z = -r from x = -1 to 0, a half circle of radius r, leg B at z = +r back to x = -1),
/// its v rows along y. Normals point outwards; seen along the bend's mean normal (+x) the two
/// legs lie on top of each other. Without the quads of row v = 3 from column 5 to 10: a hole
/// of 14 edges across the whole bend.
constexpr int kLeg = 6, kBend = 4, kColumns = 2 * kLeg + kBend, kRows = 8;
constexpr double kRadius = 0.08;
PointId hairpin_at(int u, int v) { return static_cast<PointId>(v * (kColumns + 1) + u); }

Mesh hairpin_with_hole() {
  Mesh m;
  for (int v = 0; v <= kRows; ++v)
    for (int u = 0; u <= kColumns; ++u) {
      const double y = 0.1 * v;
      if (u <= kLeg) {
        m.vertices.push_back({-1.0 + double(u) / kLeg, y, -kRadius});
      } else if (u < kLeg + kBend) {
        const double angle = -std::numbers::pi / 2 + std::numbers::pi * (u - kLeg) / kBend;
        m.vertices.push_back({kRadius * std::cos(angle), y, kRadius * std::sin(angle)});
      } else {
        m.vertices.push_back({-double(u - kLeg - kBend) / kLeg, y, kRadius});
      }
    }
  for (int v = 0; v < kRows; ++v)
    for (int u = 0; u < kColumns; ++u) {
      if (v == 3 && u >= 5 && u < 11) continue;
      const PointId a = hairpin_at(u, v), b = hairpin_at(u + 1, v), c = hairpin_at(u + 1, v + 1), d = hairpin_at(u, v + 1);
      m.triangles.push_back({a, c, b});  // outwards: leg A faces -z
      m.triangles.push_back({a, d, c});
    }
  return m;
}

TEST(EmbeddedHoleFill, AHoleAcrossAThinFoldIsClosedAsADisc) {
  Mesh m = hairpin_with_hole();
  ASSERT_LT(m.vertices[hairpin_at(2, 0)].z, 0);
  {  // outwards: leg A's triangles face -z
    const Triangle& t = m.triangles[0];
    ASSERT_LT(cross(m.vertices[t[1]] - m.vertices[t[0]], m.vertices[t[2]] - m.vertices[t[0]]).z, 0);
  }
  std::vector<PointId> hole;
  for (int u = 5; u <= 11; ++u) hole.push_back(hairpin_at(u, 3));
  for (int u = 11; u >= 5; --u) hole.push_back(hairpin_at(u, 4));
  ASSERT_EQ(analyze_topology(m).boundary_loops, 2u);
  const VertexTriangles vt = vertex_triangles(m.triangles, m.vertices.size());
  for (int rings = 1; rings <= 3; ++rings) {
    const std::vector<FaceId> patch = patch_around(m, vt, hole, rings);
    ASSERT_FALSE(retriangulate_patch(m.vertices, m.triangles, vt, patch, patch_normal(m, patch)))
        << "the planar re-triangulation must fail here for the test to mean anything (" << rings << " rings)";
  }
  const std::optional<std::vector<Triangle>> fill =
      fill_holes_in_embedding(m.vertices, m.triangles, vt, patch_around(m, vt, hole, 1));
  ASSERT_TRUE(fill);
  EXPECT_EQ(fill->size(), hole.size() - 2);
  for (const Triangle& t : *fill) {
    for (const PointId v : t) EXPECT_NE(std::find(hole.begin(), hole.end(), v), hole.end()) << "only hole vertices";
    // Along the surface, never across the gap between the legs: every edge joins neighbouring columns.
    for (int k = 0; k < 3; ++k) {
      const int ua = static_cast<int>(t[k] % (kColumns + 1)), ub = static_cast<int>(t[(k + 1) % 3] % (kColumns + 1));
      EXPECT_LE(std::abs(ua - ub), 1) << "an edge from column " << ua << " to " << ub;
    }
  }
  m.triangles.insert(m.triangles.end(), fill->begin(), fill->end());
  const Topology t = analyze_topology(m);
  EXPECT_EQ(t.boundary_loops, 1u) << "the hole is closed, the outer rim stays";
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_EQ(t.inconsistent_edges, 0u) << "new triangles turn the patch's way";
  EXPECT_EQ(t.duplicate_triangles, 0u);
  EXPECT_EQ(t.euler_characteristic, 1) << "a disc again";
}

TEST(EmbeddedHoleFill, EveryHoleInsideThePatchIsClosed) {
  Mesh m = grid_without({{3, 4}, {6, 4}});  // two one-quad holes, two vertices apart
  const VertexTriangles vt = vertex_triangles(m.triangles, m.vertices.size());
  const std::vector<PointId> both{at(3, 4), at(4, 4), at(4, 5), at(3, 5), at(6, 4), at(7, 4), at(7, 5), at(6, 5)};
  const std::optional<std::vector<Triangle>> fill = fill_holes_in_embedding(m.vertices, m.triangles, vt, patch_around(m, vt, both, 2));
  ASSERT_TRUE(fill);
  EXPECT_EQ(fill->size(), 4u);
  m.triangles.insert(m.triangles.end(), fill->begin(), fill->end());
  const Topology t = analyze_topology(m);
  EXPECT_EQ(t.boundary_loops, 1u);
  EXPECT_EQ(t.nonmanifold_edges + t.inconsistent_edges, 0u);
  EXPECT_EQ(t.euler_characteristic, 1);
}

TEST(EmbeddedHoleFill, APatchThatIsNotADiscOrAHoleThatTouchesItselfIsRefused) {
  {  // the whole annulus: no loop shared with the rest of the mesh, two free ones
    const Mesh ring = test::annulus(24, 3);
    const VertexTriangles vt = vertex_triangles(ring.triangles, ring.vertices.size());
    std::vector<FaceId> all(ring.triangles.size());
    for (FaceId f = 0; f < all.size(); ++f) all[f] = f;
    EXPECT_FALSE(fill_holes_in_embedding(ring.vertices, ring.triangles, vt, all));
  }
  {  // two quads missing corner to corner: the hole passes their shared vertex twice
    const Mesh m = grid_without({{4, 4}, {5, 5}});
    const VertexTriangles vt = vertex_triangles(m.triangles, m.vertices.size());
    const std::vector<PointId> hole{at(4, 4), at(5, 4), at(5, 5), at(4, 5), at(6, 5), at(6, 6), at(5, 6)};
    EXPECT_FALSE(fill_holes_in_embedding(m.vertices, m.triangles, vt, patch_around(m, vt, hole, 2)));
  }
  {  // no hole in the patch: nothing to fill
    const Mesh m = grid_without({});
    const VertexTriangles vt = vertex_triangles(m.triangles, m.vertices.size());
    EXPECT_FALSE(fill_holes_in_embedding(m.vertices, m.triangles, vt, patch_around(m, vt, {at(5, 5)}, 2)));
  }
}

}  // namespace
}  // namespace crust
