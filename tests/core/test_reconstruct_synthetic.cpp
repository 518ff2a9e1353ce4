// End-to-end CRUST on synthetic surfaces with exact ground truth.
#include <gtest/gtest.h>

#include "crust/mesh/mesh_topology.hpp"
#include "support/reconstruction_checks.hpp"
#include "support/surfaces.hpp"

namespace crust::test {
namespace {

// Mean spacing of n samples on a surface of the given area.
double spacing(double area, std::size_t n) { return std::sqrt(area / static_cast<double>(n)); }

void check_sphere(const std::vector<Vec3>& points, double radius, const Vec3& centre, double max_rel_distance,
                  double max_edge_in_spacings) {
  Report report;
  const Mesh mesh = reconstruct(points, &report);
  expect_interpolates_every_point(mesh, points);
  const Topology t = analyze_topology(mesh);
  expect_closed_oriented_manifold(t, 2);
  EXPECT_EQ(t.genus(), 0);
  EXPECT_GT(signed_volume(mesh), 0.0) << "closed surfaces face outwards";
  EXPECT_LT(worst_centroid_distance(mesh, [&](const Vec3& p) { return distance_to_sphere(p, centre, radius); }),
            max_rel_distance * radius);
  EXPECT_LT(longest_edge(mesh), max_edge_in_spacings * spacing(4 * 3.14159265 * radius * radius, points.size()))
      << "no chords across the sphere";
}

TEST(ReconstructSynthetic, UniformSphere10k) {
  check_sphere(sphere_uniform(10000, 1.0, {}, 7), 1.0, {}, 0.005, 6);
}

TEST(ReconstructSynthetic, UniformSphere100k) {
  check_sphere(sphere_uniform(100000, 2.5, {0.3, -1, 4}, 11), 2.5, {0.3, -1, 4}, 0.001, 6);
}

TEST(ReconstructSynthetic, NonuniformSphere) {
  // Eight times denser at one pole than at the other: the sparse end has longer edges.
  check_sphere(sphere_nonuniform(20000, 1.0, 5, 8.0), 1.0, {}, 0.01, 8);
}

TEST(ReconstructSynthetic, Ellipsoid) {
  const auto points = ellipsoid(30000, 3.0, 2.0, 1.0, 3);
  const Mesh mesh = reconstruct(points);
  expect_interpolates_every_point(mesh, points);
  const Topology t = analyze_topology(mesh);
  expect_closed_oriented_manifold(t, 2);
  EXPECT_GT(signed_volume(mesh), 0.0);
  const double exact = 4.0 / 3.0 * 3.14159265358979 * 3 * 2 * 1;
  EXPECT_NEAR(signed_volume(mesh), exact, 0.01 * exact);
}

TEST(ReconstructSynthetic, TorusHasGenusOne) {
  const double R = 2.0, r = 0.6;
  const auto points = torus(40000, R, r, 9);
  const Mesh mesh = reconstruct(points);
  expect_interpolates_every_point(mesh, points);
  const Topology t = analyze_topology(mesh);
  expect_closed_oriented_manifold(t, 0);
  EXPECT_EQ(t.genus(), 1);
  const double exact = 2 * 3.14159265358979 * 3.14159265358979 * R * r * r;
  EXPECT_NEAR(signed_volume(mesh), exact, 0.01 * exact);
  EXPECT_LT(worst_centroid_distance(mesh, [&](const Vec3& p) { return distance_to_torus(p, R, r); }), 0.01 * r);
}

TEST(ReconstructSynthetic, ReportHasTheThesisTable) {
  Report report;
  reconstruct(sphere_uniform(5000, 1.0, {}, 2), &report);
  for (const char* stage : {"prepare", "delaunay", "circumcentres", "normals", "voronoi_filter", "prefilter",
                            "manifold_extraction"})
    EXPECT_NE(report.stage(stage), nullptr) << stage;
  EXPECT_EQ(report.count("delaunay", "points"), 5000);
  EXPECT_GT(report.count("delaunay", "tetrahedra"), 5000);
  EXPECT_GE(report.count("prefilter", "marked_before"), report.count("prefilter", "marked_after"));
  EXPECT_EQ(report.count("manifold_extraction", "triangles"), 2 * 5000 - 4);
}

}  // namespace
}  // namespace crust::test
