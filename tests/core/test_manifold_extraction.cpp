// Manifold extraction (8.6) on hand-built primary surfaces, and every rule end to end.
#include <gtest/gtest.h>

#include "crust/core/manifold_extraction.hpp"
#include "crust/mesh/mesh_topology.hpp"
#include "support/reconstruction_checks.hpp"
#include "support/surfaces.hpp"

namespace crust {
namespace {

// The octahedron's 8 faces (unoriented order) plus `extra` candidates; point 6 lies outside.
struct Soup {
  std::vector<Vec3> points{{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}, {2.5, 2.5, 0.1}};
  std::vector<Vec3> normals;
  PrimarySurface surface;
  Soup() {
    for (const Vec3& p : points) normals.push_back(normalized(p));
    for (const Triangle& t : std::vector<Triangle>{{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                                                   {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}})
      add(t);
  }
  void add(const Triangle& t) {
    surface.triangles.push_back(t);
    surface.cell.push_back(kNone);
    surface.opposite.push_back(0);
  }
  Mesh extract(ExtractionStats* stats = nullptr, CrustParams params = {}) const {
    Mesh m;
    m.vertices = points;
    m.triangles = extract_manifold(points, normals, surface, Tetrahedra{}, params, stats);
    return m;
  }
};

TEST(ManifoldExtraction, ClosedOctahedronFacesOutwards) {
  Soup soup;
  ExtractionStats stats;
  const Mesh m = soup.extract(&stats);
  const Topology t = analyze_topology(m);
  EXPECT_EQ(t.triangles, 8u);
  EXPECT_TRUE(t.is_closed_manifold());
  EXPECT_TRUE(t.is_consistently_oriented());
  EXPECT_NEAR(signed_volume(m), 4.0 / 3.0, 1e-12);
  EXPECT_EQ(stats.start_triangles, 1u);
  EXPECT_EQ(stats.unused_points, 1u) << "point 6 is on no candidate";
}

TEST(ManifoldExtraction, ShortestEdgeRuleRejectsTheLongCandidate) {
  Soup soup;
  soup.add({0, 2, 6});  // a second, much larger triangle on edge (0, 2)
  const Mesh m = soup.extract();
  const Topology t = analyze_topology(m);
  EXPECT_EQ(t.triangles, 8u);
  EXPECT_TRUE(t.is_closed_manifold());
  for (const Triangle& tr : m.triangles)
    for (PointId p : tr) EXPECT_NE(p, 6u);
}

TEST(ManifoldExtraction, NeverPutsAThirdTriangleOnAnEdge) {
  Soup soup;
  soup.add({0, 2, 1});  // a triangle through the inside, on two used edges
  soup.add({4, 5, 0});  // through the inside, crossing
  const Topology t = analyze_topology(soup.extract());
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.triangles, 8u);
}

TEST(ManifoldExtraction, OpenSurfaceKeepsItsBoundary) {
  Soup soup;
  soup.surface.triangles.resize(4);  // the upper half only
  soup.surface.cell.resize(4);
  soup.surface.opposite.resize(4);
  ExtractionStats stats;
  const Topology t = analyze_topology(soup.extract(&stats));
  EXPECT_EQ(t.triangles, 4u);
  EXPECT_EQ(t.boundary_loops, 1u);
  EXPECT_EQ(t.boundary_edges, 4u);
  EXPECT_TRUE(t.is_consistently_oriented());
  EXPECT_EQ(stats.flipped_components, 0u) << "open components are not reoriented";
}

struct RuleCase {
  ExtractionRule rule;
  NormalMethod normals;
  const char* name;
};

class EveryRule : public ::testing::TestWithParam<RuleCase> {};

TEST_P(EveryRule, ReconstructsAClosedSphereAndTorus) {
  Config config;
  config.crust.extraction_rule = GetParam().rule;
  config.crust.normals = GetParam().normals;
  const auto sphere = test::sphere_uniform(8000, 1.0, {}, 21);
  const Mesh s = test::reconstruct(sphere, nullptr, config);
  test::expect_interpolates_every_point(s, sphere);
  test::expect_closed_oriented_manifold(analyze_topology(s), 2);
  const auto torus = test::torus(20000, 2.0, 0.7, 4);
  const Mesh t = test::reconstruct(torus, nullptr, config);
  test::expect_interpolates_every_point(t, torus);
  test::expect_closed_oriented_manifold(analyze_topology(t), 0);
}

INSTANTIATE_TEST_SUITE_P(Rules, EveryRule,
                         ::testing::Values(RuleCase{ExtractionRule::shortest_edge, NormalMethod::average, "shortest_edge"},
                                           RuleCase{ExtractionRule::smallest_angle, NormalMethod::average, "smallest_angle"},
                                           RuleCase{ExtractionRule::first_tetrahedron, NormalMethod::average, "first_tetrahedron"},
                                           RuleCase{ExtractionRule::shortest_edge, NormalMethod::pole, "pole_normals"}),
                         [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace crust
