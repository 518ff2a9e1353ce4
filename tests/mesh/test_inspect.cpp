#include "crust/mesh/inspect.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "crust/util/error.hpp"
#include "support/meshes.hpp"
#include "support/surfaces.hpp"

namespace crust {
namespace {

using test::annulus;
using test::concatenate;
using test::octahedron;
using test::square_grid;
using test::tetrahedron;
using test::torus_grid;

/// A strip of n quads around a circle with a half twist: one boundary loop of 2n edges,
/// Euler characteristic 0, not orientable.
Mesh moebius_strip(std::size_t n) {
  Mesh mesh;
  for (std::size_t i = 0; i < n; ++i) {
    const double u = 2 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
    for (const double w : {-0.3, 0.3}) {
      const double ring = 1 + w * std::cos(u / 2);
      mesh.vertices.push_back({ring * std::cos(u), ring * std::sin(u), w * std::sin(u / 2)});
    }
  }
  const auto at = [n](std::size_t i, std::size_t side) {
    return static_cast<PointId>(i < n ? 2 * i + side : 1 - side);  // the twist swaps the sides
  };
  for (std::size_t i = 0; i < n; ++i) {
    mesh.triangles.push_back({at(i, 0), at(i + 1, 0), at(i + 1, 1)});
    mesh.triangles.push_back({at(i, 0), at(i + 1, 1), at(i, 1)});
  }
  return mesh;
}

/// The octahedron with each triangle split into 4^levels, vertices pushed onto the sphere.
Mesh sphere_mesh(int levels, double radius = 1.0) {
  Mesh mesh = octahedron();
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<PointId, PointId>, PointId> midpoint;
    const auto mid = [&](PointId a, PointId b) {
      const auto key = std::minmax(a, b);
      const auto [it, added] = midpoint.try_emplace(key, static_cast<PointId>(mesh.vertices.size()));
      if (added) mesh.vertices.push_back((mesh.vertices[a] + mesh.vertices[b]) * 0.5);
      return it->second;
    };
    std::vector<Triangle> finer;
    for (const Triangle& t : mesh.triangles) {
      const PointId ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      finer.insert(finer.end(), {{t[0], ab, ca}, {ab, t[1], bc}, {ca, bc, t[2]}, {ab, bc, ca}});
    }
    mesh.triangles = std::move(finer);
  }
  for (Vec3& v : mesh.vertices) v = normalized(v) * radius;
  return mesh;
}

std::vector<Vec3> absolute_vertices(const Mesh& mesh) {
  std::vector<Vec3> out;
  for (const Vec3& v : mesh.vertices) out.push_back(mesh.origin + v);
  return out;
}

void expect_closed_genus(const ComponentSummary& c, int genus) {
  EXPECT_TRUE(c.closed);
  EXPECT_TRUE(c.orientable);
  EXPECT_EQ(c.euler, 2 - 2 * genus);
  EXPECT_EQ(c.genus, genus);
}

// ---- topology ----------------------------------------------------------------------------

TEST(Inspect, TetrahedronIsOneClosedOrientedSphere) {
  const Inspection in = inspect_mesh(tetrahedron());
  EXPECT_EQ(in.topology.vertices, 4u);
  EXPECT_EQ(in.topology.triangles, 4u);
  EXPECT_EQ(in.topology.euler_characteristic, 2);
  EXPECT_TRUE(in.topology.is_consistently_oriented());
  EXPECT_TRUE(in.largest_loops.empty());
  ASSERT_EQ(in.components.size(), 1u);
  EXPECT_EQ(in.components[0].triangles, 4u);
  expect_closed_genus(in.components[0], 0);
  EXPECT_FALSE(in.used_input_fraction);
  EXPECT_FALSE(in.distances);
}

TEST(Inspect, TorusHasGenusOne) {
  const Inspection in = inspect_mesh(torus_grid(8, 6));
  ASSERT_EQ(in.components.size(), 1u);
  EXPECT_EQ(in.components[0].triangles, 96u);
  expect_closed_genus(in.components[0], 1);
}

TEST(Inspect, MoebiusStripIsNotOrientable) {
  const Inspection in = inspect_mesh(moebius_strip(10));
  EXPECT_EQ(in.topology.boundary_loops, 1u);
  EXPECT_EQ(in.largest_loops, std::vector<std::size_t>{20});
  EXPECT_FALSE(in.topology.is_consistently_oriented());
  ASSERT_EQ(in.components.size(), 1u);
  EXPECT_FALSE(in.components[0].closed);
  EXPECT_FALSE(in.components[0].orientable);
  EXPECT_EQ(in.components[0].euler, 0);
  EXPECT_EQ(in.components[0].genus, -1);
}

TEST(Inspect, FlippedFaceIsInconsistentButOrientable) {
  Mesh mesh = torus_grid(6, 5);
  test::flip_triangle(mesh, 7);
  const Inspection in = inspect_mesh(mesh);
  EXPECT_FALSE(in.topology.is_consistently_oriented());
  ASSERT_EQ(in.components.size(), 1u);
  expect_closed_genus(in.components[0], 1);
}

TEST(Inspect, TwoDisjointSpheresAreTwoGenusZeroComponents) {
  const Mesh mesh = concatenate(sphere_mesh(1), octahedron(), {5, 0, 0});
  const Inspection in = inspect_mesh(mesh);
  EXPECT_EQ(in.topology.components, 2u);
  ASSERT_EQ(in.components.size(), 2u);
  EXPECT_EQ(in.components[0].triangles, 32u);  // largest first
  EXPECT_EQ(in.components[1].triangles, 8u);
  for (const ComponentSummary& c : in.components) expect_closed_genus(c, 0);
}

TEST(Inspect, SpheresTouchingAtAVertexStayTwoComponents) {
  const Mesh mesh = concatenate(octahedron(), octahedron(), {2, 0, 0});  // (1,0,0) twice: separate ids
  Mesh glued = mesh;
  for (Triangle& t : glued.triangles)
    for (PointId& v : t)
      if (v == 6 + 1) v = 0;  // the second octahedron's (-1,0,0) + (2,0,0) is the first's (1,0,0)
  const Inspection in = inspect_mesh(glued);
  EXPECT_EQ(in.topology.nonmanifold_vertices, 1u);
  ASSERT_EQ(in.components.size(), 2u);
  for (const ComponentSummary& c : in.components) expect_closed_genus(c, 0);
}

TEST(Inspect, NonManifoldEdgeHasNoGenus) {
  Mesh mesh = tetrahedron();  // a fin on edge 0-1: three triangles on that edge
  mesh.vertices.push_back({0.5, -1, 0});
  mesh.triangles.push_back({0, 4, 1});
  const Inspection in = inspect_mesh(mesh);
  EXPECT_EQ(in.topology.nonmanifold_edges, 1u);
  EXPECT_EQ(in.topology.boundary_edges, 2u);
  EXPECT_EQ(in.largest_loops, std::vector<std::size_t>{2});
  ASSERT_EQ(in.components.size(), 1u);
  EXPECT_EQ(in.components[0].triangles, 5u);
  EXPECT_FALSE(in.components[0].closed);
  EXPECT_EQ(in.components[0].euler, 5 - 8 + 5);
  EXPECT_EQ(in.components[0].genus, -1);
}

TEST(Inspect, ClosedButPinchedComponentHasNoGenus) {
  Mesh mesh = sphere_mesh(1);  // identify two far-apart vertices: still closed, not manifold
  const PointId north = 4, south = 5;
  for (Triangle& t : mesh.triangles)
    for (PointId& v : t)
      if (v == south) v = north;
  const Inspection in = inspect_mesh(mesh);
  ASSERT_EQ(in.components.size(), 1u);
  EXPECT_TRUE(in.components[0].closed);
  EXPECT_EQ(in.components[0].genus, -1);
}

TEST(Inspect, LargestLoopsAreSortedEdgeCounts) {
  const Mesh mesh = concatenate(annulus(8, 2), square_grid(4, 3), {10, 0, 0});
  const Inspection in = inspect_mesh(mesh);
  EXPECT_EQ(in.topology.boundary_loops, 3u);
  EXPECT_EQ(in.largest_loops, (std::vector<std::size_t>{14, 8, 8}));
  ASSERT_EQ(in.components.size(), 2u);
  EXPECT_EQ(in.components[0].euler, 0);  // the annulus (32 triangles) before the grid (24)
  EXPECT_EQ(in.components[1].euler, 1);
  EXPECT_FALSE(in.components[1].closed);
}

TEST(Inspect, AtMostTenLoopsAreListed) {
  Mesh mesh;
  for (int i = 0; i < 12; ++i) mesh = concatenate(mesh, square_grid(1 + i % 3, 1), {2.0 * i, 0, 0});
  const Inspection in = inspect_mesh(mesh);
  EXPECT_EQ(in.topology.boundary_loops, 12u);
  EXPECT_EQ(in.largest_loops, (std::vector<std::size_t>{8, 8, 8, 8, 6, 6, 6, 6, 4, 4}));
}

TEST(Inspect, DegenerateTrianglesJoinNoComponent) {
  Mesh mesh = tetrahedron();
  mesh.triangles.push_back({0, 0, 1});
  const Inspection in = inspect_mesh(mesh);
  EXPECT_EQ(in.topology.degenerate_triangles, 1u);
  ASSERT_EQ(in.components.size(), 1u);
  expect_closed_genus(in.components[0], 0);
}

TEST(Inspect, BadVertexIndexThrows) {
  Mesh mesh = tetrahedron();
  mesh.triangles.push_back({0, 1, 9});
  EXPECT_THROW(inspect_mesh(mesh), Error);
}

// ---- used input fraction -----------------------------------------------------------------

TEST(Inspect, EveryVertexIsAnInputPoint) {
  Mesh mesh = torus_grid(20, 10);
  mesh.origin = {6'000'000, -3'000'000, 500};
  const std::vector<Vec3> points = absolute_vertices(mesh);
  InspectOptions options;
  options.input_points = &points;
  EXPECT_EQ(inspect_mesh(mesh, options).used_input_fraction, 1.0);
}

TEST(Inspect, HalfThePointsMovedAwayGiveOneHalf) {
  const Mesh mesh = torus_grid(20, 10);
  std::vector<Vec3> points = absolute_vertices(mesh);
  for (std::size_t i = 0; i < points.size(); i += 2) points[i] += {0, 0, 1e-3};
  InspectOptions options;
  options.input_points = &points;
  EXPECT_EQ(inspect_mesh(mesh, options).used_input_fraction, 0.5);
}

TEST(Inspect, PointsWithinTheToleranceCount) {
  const Mesh mesh = torus_grid(20, 10);  // diagonal about 7.1: tolerance about 7e-9
  std::vector<Vec3> points = absolute_vertices(mesh);
  for (std::size_t i = 0; i < points.size(); ++i) points[i] += Vec3{1, -1, 1} * (i % 2 ? 1e-9 : 1e-7);
  InspectOptions options;
  options.input_points = &points;
  EXPECT_EQ(inspect_mesh(mesh, options).used_input_fraction, 0.5);
}

TEST(Inspect, UnusedVerticesDoNotCount) {
  Mesh mesh = tetrahedron();
  mesh.vertices.push_back({5, 5, 5});
  const std::vector<Vec3> points = absolute_vertices(mesh);
  InspectOptions options;
  options.input_points = &points;
  EXPECT_EQ(inspect_mesh(mesh, options).used_input_fraction, 0.8);
}

// ---- distances ---------------------------------------------------------------------------

TEST(Inspect, MeshAgainstItselfIsAtDistanceZero) {
  const Mesh mesh = sphere_mesh(3);
  InspectOptions options;
  options.reference_mesh = &mesh;
  options.samples = 20000;
  const Inspection in = inspect_mesh(mesh, options);
  ASSERT_TRUE(in.distances);
  const DistanceSummary& d = *in.distances;
  EXPECT_NEAR(d.diagonal, 2 * std::sqrt(3.0), 1e-12);
  EXPECT_LT(d.chamfer_l1, 1e-12);
  EXPECT_LT(d.hausdorff, 1e-12);
  EXPECT_EQ(d.f_score_05, 1.0);
  EXPECT_EQ(d.f_score_1, 1.0);
  EXPECT_EQ(d.samples, 20000u);
}

TEST(Inspect, SphereAgainstALargerSphere) {
  Mesh mesh = sphere_mesh(4), larger = sphere_mesh(4, 1.01);
  larger.origin = mesh.origin = {1000, 2000, -3000};  // offsets cancel
  InspectOptions options;
  options.reference_mesh = &larger;
  options.samples = 50000;
  const DistanceSummary d = *inspect_mesh(mesh, options).distances;
  const double diagonal = 2 * 1.01 * std::sqrt(3.0);
  EXPECT_NEAR(d.diagonal, diagonal, 1e-9);
  EXPECT_NEAR(d.chamfer_l1, 0.01 / diagonal, 0.001 / diagonal);
  EXPECT_NEAR(d.rms, 0.01 / diagonal, 0.001 / diagonal);
  EXPECT_NEAR(d.hausdorff, 0.01 / diagonal, 0.001 / diagonal);
  EXPECT_EQ(d.f_score_05, 1.0);  // 0.0029 < 0.005
}

TEST(Inspect, PointReferenceAndSubsampling) {
  const Mesh mesh = sphere_mesh(5);
  const std::vector<Vec3> points = test::sphere_fibonacci(20000);
  InspectOptions options;
  options.reference_points = &points;
  options.samples = 5000;
  const DistanceSummary d = *inspect_mesh(mesh, options).distances;
  EXPECT_NEAR(d.diagonal, norm(Vec3{2, 2, 2}), 0.01);
  EXPECT_GT(d.chamfer_l1, 0);
  EXPECT_LT(d.chamfer_l1, 0.002);
  EXPECT_GT(d.f_score_1, 0.99);
  EXPECT_EQ(d.samples, 5000u);
}

TEST(Inspect, SamplingIsDeterministicPerSeed) {
  const Mesh mesh = sphere_mesh(3), larger = sphere_mesh(2, 1.05);
  InspectOptions options;
  options.reference_mesh = &larger;
  options.samples = 3000;
  const DistanceSummary a = *inspect_mesh(mesh, options).distances, b = *inspect_mesh(mesh, options).distances;
  EXPECT_EQ(a.chamfer_l1, b.chamfer_l1);
  EXPECT_EQ(a.hausdorff, b.hausdorff);
  options.seed = 7;
  EXPECT_NE(inspect_mesh(mesh, options).distances->chamfer_l1, a.chamfer_l1);
}

TEST(Inspect, ReferenceWithoutAreaThrows) {
  Mesh flat = tetrahedron();
  for (Vec3& v : flat.vertices) v.z = v.y = 0;  // every triangle collinear
  const Mesh mesh = tetrahedron();
  InspectOptions options;
  options.reference_mesh = &flat;
  EXPECT_THROW(inspect_mesh(mesh, options), Error);
  options.reference_mesh = &mesh;
  EXPECT_THROW(inspect_mesh(flat, options), Error);
}

// ---- renderings --------------------------------------------------------------------------

TEST(Inspect, TextAndJsonNameEveryFigure) {
  const Mesh mesh = concatenate(torus_grid(8, 6), square_grid(2, 2), {10, 0, 0});
  const std::vector<Vec3> points = absolute_vertices(mesh);
  InspectOptions options;
  options.input_points = &points;
  options.reference_mesh = &mesh;
  options.samples = 2000;
  const Inspection in = inspect_mesh(mesh, options);
  const std::string text = inspection_text(in);
  for (const char* s : {"vertices", "faces", "degenerate faces", "non-manifold edges", "non-manifold vertices",
                        "boundary edges", "boundary loops         1 (largest: 8 edges)", "components             2",
                        "genus 1", "genus n/a", "euler characteristic", "orientation            consistent",
                        "used input fraction    1.000000", "chamfer-L1", "hausdorff", "F-score at 1%"})
    EXPECT_NE(text.find(s), std::string::npos) << s << "\n" << text;
  const std::string json = inspection_json(in);
  for (const char* s : {"\"faces\": 104", "\"boundary_loops\": 1", "\"largest_boundary_loops\": [8]",
                        "\"components\": 2", "\"genus\": 1", "\"genus\": null", "\"orientation_consistent\": true",
                        "\"used_input_fraction\": 1", "\"chamfer_l1\": ", "\"f_score@1%\": 1"})
    EXPECT_NE(json.find(s), std::string::npos) << s << "\n" << json;
  EXPECT_EQ(json.front(), '{');
  EXPECT_EQ(json.substr(json.size() - 2), "}\n");
}

}  // namespace
}  // namespace crust
