// Patches around a hole grown so that they stay discs: on a thin tube a whole vertex ring
// wraps around and is no disc any more; the disc patch stops short of that and stays one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "mesh/disc_patch.hpp"
#include "mesh/patch_retriangulation.hpp"
#include "support/meshes.hpp"

namespace crust {
namespace {

constexpr std::size_t kAround = 6, kAlong = 14;
PointId tube_at(std::size_t i, std::size_t j) { return static_cast<PointId>(j * kAround + i % kAround); }

/// A thin open tube (6 quads around, 14 along, outwards), without the quad at (0, 7).
Mesh tube_with_hole() {
  Mesh m;
  for (std::size_t j = 0; j <= kAlong; ++j)
    for (std::size_t i = 0; i < kAround; ++i) {
      const double u = 2 * std::numbers::pi * double(i) / kAround;
      m.vertices.push_back({0.1 * std::cos(u), 0.1 * std::sin(u), 0.1 * double(j)});
    }
  for (std::size_t j = 0; j < kAlong; ++j)
    for (std::size_t i = 0; i < kAround; ++i) {
      if (i == 0 && j == 7) continue;
      const PointId a = tube_at(i, j), b = tube_at(i + 1, j), c = tube_at(i + 1, j + 1), d = tube_at(i, j + 1);
      m.triangles.push_back({a, b, c});
      m.triangles.push_back({a, c, d});
    }
  return m;
}

/// The hole as trace_loops gives it: the reverse of its triangles' edges.
std::vector<PointId> tube_hole() { return {tube_at(0, 7), tube_at(1, 7), tube_at(1, 8), tube_at(0, 8)}; }

bool has_edge(const Triangle& t, PointId a, PointId b) {
  for (int k = 0; k < 3; ++k)
    if (t[k] == a && t[(k + 1) % 3] == b) return true;
  return false;
}

TEST(DiscPatch, TheHoleAsTracedRunsAgainstItsTriangles) {
  const Mesh m = tube_with_hole();
  const std::vector<PointId> hole = tube_hole();
  for (std::size_t i = 0; i < hole.size(); ++i) {
    const PointId a = hole[i], b = hole[(i + 1) % hole.size()];
    EXPECT_TRUE(std::any_of(m.triangles.begin(), m.triangles.end(), [&](const Triangle& t) { return has_edge(t, b, a); }));
  }
}

TEST(DiscPatch, OnAThinTubeEveryPatchStaysADiscWhereWholeRingsWrapAround) {
  const Mesh m = tube_with_hole();
  const VertexTriangles vt = vertex_triangles(m.triangles, m.vertices.size());
  const std::vector<PointId> hole = tube_hole();
  {  // whole rings: the third closes around the tube
    std::vector<FaceId> ring = triangles_at(vt, hole);
    ring = grow_patch(m.triangles, vt, grow_patch(m.triangles, vt, ring));
    ASSERT_FALSE(patch_outline(m.triangles, vt, ring)) << "whole rings must fail here for the test to mean anything";
  }
  const std::vector<std::vector<FaceId>> patches = disc_patches(m.triangles, vt, hole, 3);
  ASSERT_GE(patches.size(), 2u);
  for (std::size_t r = 0; r < patches.size(); ++r) {
    const std::vector<FaceId>& patch = patches[r];
    EXPECT_TRUE(std::is_sorted(patch.begin(), patch.end()));
    if (r > 0) {
      EXPECT_GT(patch.size(), patches[r - 1].size()) << "each ring adds triangles";
    }
    const std::optional<PatchOutline> outline = patch_outline(m.triangles, vt, patch);
    ASSERT_TRUE(outline) << "ring " << r + 1 << " is a disc around the hole";
    // A disc with the hole inside is an annulus: V - E + F = 0.
    std::vector<std::pair<PointId, PointId>> edges;
    std::vector<PointId> vertices;
    for (const FaceId f : patch)
      for (int k = 0; k < 3; ++k) {
        const PointId a = m.triangles[f][k], b = m.triangles[f][(k + 1) % 3];
        edges.emplace_back(std::min(a, b), std::max(a, b));
        vertices.push_back(a);
      }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    std::sort(vertices.begin(), vertices.end());
    vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
    EXPECT_EQ(static_cast<long>(vertices.size()) - static_cast<long>(edges.size()) + static_cast<long>(patch.size()), 0);
  }
  // The first ring holds every triangle at the hole's vertices (nothing stops them joining).
  for (const PointId v : hole)
    for (const FaceId f : vt.of(v)) EXPECT_TRUE(std::binary_search(patches[0].begin(), patches[0].end(), f));
}

TEST(DiscPatch, ALoopThroughAVertexTwiceHasNoPatch) {
  const Mesh m = tube_with_hole();
  const VertexTriangles vt = vertex_triangles(m.triangles, m.vertices.size());
  EXPECT_TRUE(disc_patches(m.triangles, vt, {tube_at(0, 7), tube_at(1, 7), tube_at(0, 7), tube_at(0, 8)}, 3).empty());
}

}  // namespace
}  // namespace crust
