// Reconstruction and repair of open surfaces with known boundaries, and of closed surfaces
// with holes punched in the sampling.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "crust/mesh/mesh_topology.hpp"
#include "support/open_surfaces.hpp"
#include "support/reconstruction_checks.hpp"
#include "support/surfaces.hpp"

namespace crust::test {
namespace {

struct OpenCase {
  const char* name;
  std::function<std::vector<Vec3>()> points;
  std::size_t boundary_loops;
  std::function<double(const Vec3&)> distance;  // to the true surface
  double area;
  std::function<bool(const Vec3&)> inside = [](const Vec3&) { return true; };  // over the true domain
};

class OpenSurface : public ::testing::TestWithParam<OpenCase> {};

TEST_P(OpenSurface, BoundaryLoopsMatchTheTruthAndNothingBridgesThem) {
  const OpenCase& c = GetParam();
  const std::vector<Vec3> points = c.points();
  Report report;
  const Mesh mesh = reconstruct(points, &report);
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.inconsistent_edges, 0u);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.boundary_loops, c.boundary_loops);
  // A triangle bridging a boundary (across the hemisphere's equator, a cylinder's end, the
  // annulus's hole, between the terrain's arms) lies off the surface or off its domain.
  const double spacing = std::sqrt(c.area / static_cast<double>(points.size()));
  EXPECT_LT(worst_centroid_distance(mesh, c.distance), 2 * spacing);
  EXPECT_LT(longest_edge(mesh), 20 * spacing);
  std::size_t outside = 0;
  for (const Triangle& tr : mesh.triangles)
    outside += !c.inside((mesh.vertices[tr[0]] + mesh.vertices[tr[1]] + mesh.vertices[tr[2]]) / 3.0 + mesh.origin);
  // (Slivers along a concave outline survive the thesis's criterion, whose factor m is 7
  // along the surface; they stay within ~3 spacings of the outline.)
  EXPECT_EQ(outside, 0u) << "triangles more than ~3 spacings off the true domain";
  EXPECT_GE(static_cast<double>(mesh.vertices.size()), 0.995 * static_cast<double>(points.size()));
  std::cout << c.name << ": " << t.boundary_loops << " loops, " << t.boundary_edges << " boundary edges, "
            << points.size() - mesh.vertices.size() << " points unused; boundary filter removed "
            << report.count("boundary_filter", "triangles_removed") << "\n";
}

INSTANTIATE_TEST_SUITE_P(
    Synthetic, OpenSurface,
    ::testing::Values(
        OpenCase{"hemisphere", [] { return hemisphere(12000, 3); }, 1,
                 [](const Vec3& p) { return std::abs(norm(p) - 1.0); }, 2 * 3.14159265},
        OpenCase{"terrain", [] { return terrain(12000, 5); }, 1,
                 [](const Vec3& p) { return std::abs(p.z - 0.15 * std::sin(2 * p.x) * std::cos(3 * p.y)); }, 3.4,
                 [](const Vec3& p) { return std::hypot(p.x, p.y) < 1 + 0.25 * std::sin(5 * std::atan2(p.y, p.x)) + 0.05; }},
        OpenCase{"cylinder", [] { return open_cylinder(15000, 7); }, 2,
                 [](const Vec3& p) { return std::abs(std::hypot(p.x, p.y) - 1.0); }, 2 * 3.14159265 * 3},
        OpenCase{"annulus", [] { return wavy_annulus(12000, 9); }, 2,
                 [](const Vec3& p) { return std::abs(p.z - 0.1 * std::sin(3 * std::atan2(p.y, p.x)) * std::hypot(p.x, p.y)); },
                 3.14159265 * (1.44 - 0.25),
                 [](const Vec3& p) { return std::hypot(p.x, p.y) > 0.47 && std::hypot(p.x, p.y) < 1.23; }}),
    [](const auto& info) { return std::string(info.param.name); });

// Reconstructs `full` minus the discs; the last disc is the large one. Only it stays open:
// the small ones are closed (by CRUST's own faces or by the hole filling).
void check_punched(const std::vector<Vec3>& full, const std::vector<std::pair<Vec3, double>>& discs,
                   std::int64_t euler, const char* name) {
  Report report;
  const Mesh mesh = reconstruct(punch_holes(full, discs), &report);
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_EQ(t.inconsistent_edges, 0u);
  EXPECT_EQ(t.components, 1u);
  EXPECT_EQ(t.boundary_loops, 1u) << "only the large hole stays open";
  EXPECT_EQ(t.euler_characteristic, euler);
  expect_boundary_within(mesh, discs.back().first, discs.back().second + 0.1);
  std::cout << name << ": " << t.boundary_edges << " boundary edges; holes filled "
            << report.count("hole_filling", "filled") << ", left open " << report.count("hole_filling", "left_open")
            << "\n";
}

TEST(PunchedSphere, SmallHolesAreFilledTheLargeOneStaysOpen) {
  check_punched(sphere_uniform(20000, 1.0, {}, 13),
                {{normalized(Vec3{1, 0.2, 0.1}), 0.07}, {normalized(Vec3{-0.3, 1, 0.2}), 0.07},
                 {normalized(Vec3{0.1, -0.4, -1}), 0.07}, {normalized(Vec3{-1, -1, 1}), 0.45}},
                1, "punched sphere");  // a disc
}

TEST(PunchedTorus, SmallHolesAreFilledTheLargeOneStaysOpen) {
  // All on the inner equator, which is not on the convex hull (CRUST covers holes in the
  // hull with hull faces, as on the sphere): three small discs and a large one.
  check_punched(torus(40000, 2.0, 0.6, 17), {{{1.4, 0, 0}, 0.1}, {{0, 1.4, 0}, 0.1}, {{-1.4, 0, 0}, 0.1}, {{0, -1.4, 0}, 0.45}},
                -1, "punched torus");  // a torus with one hole
}

TEST(PunchedTorus, ASamplingGapBeyond50EdgesClosesOnAClosedSurface) {
  // A gap of about 65 edges on the inner equator of a 160k-point torus: more than
  // repair.max_hole_edges, small against the whole (0.15 sqrt(T) is about 85): filled with
  // repair.max_hole_fraction = 0.15 (off by default).
  const std::vector<Vec3> points = punch_holes(torus(160000, 2.0, 0.6, 19), {{{1.4, 0, 0}, 0.18}});
  Config config;
  config.repair.max_hole_fraction = 0.15;
  Report report;
  const Topology closed = analyze_topology(reconstruct(points, &report, config));
  EXPECT_EQ(closed.boundary_loops, 0u) << "the gap is closed";
  EXPECT_EQ(closed.nonmanifold_edges, 0u);
  EXPECT_EQ(closed.euler_characteristic, 0) << "a torus again";
  config.repair.max_hole_fraction = 0;  // the thesis's 50-edge limit alone
  const Topology open = analyze_topology(reconstruct(points, nullptr, config));
  EXPECT_EQ(open.boundary_loops, 1u) << "the gap is larger than 50 edges";
}

}  // namespace
}  // namespace crust::test
