#include "crust/repair/hole_filling.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include "crust/util/error.hpp"
#include "crust/mesh/mesh_topology.hpp"
#include "crust/mesh/vertex_triangles.hpp"
#include "repair/ear_cutting.hpp"
#include "support/meshes.hpp"

namespace crust {
namespace {

using test::annulus;
using test::octahedron;
using test::square_grid;
using test::tetrahedron;
using test::torus_grid;

constexpr double kPi = std::numbers::pi;

Vec3 normal_of(const Mesh& mesh, const Triangle& t) {
  return cross(mesh.vertices[t[1]] - mesh.vertices[t[0]], mesh.vertices[t[2]] - mesh.vertices[t[0]]);
}
Vec3 centroid_of(const Mesh& mesh, const Triangle& t) {
  return (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]) / 3.0;
}

/// Area-weighted vertex normals with every other sign flipped: point normals of arbitrary
/// sign, as the Voronoi poles give them.
std::vector<Vec3> arbitrary_sign_normals(const Mesh& mesh) {
  std::vector<Vec3> n(mesh.vertices.size());
  for (const Triangle& t : mesh.triangles)
    for (const PointId v : t) n[v] += normal_of(mesh, t);
  for (std::size_t v = 0; v < n.size(); ++v) n[v] = normalized(n[v]) * (v % 2 ? -1.0 : 1.0);
  return n;
}

void erase_triangles(Mesh& mesh, const std::function<bool(std::size_t)>& drop) {
  std::vector<Triangle> kept;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    if (!drop(f)) kept.push_back(mesh.triangles[f]);
  mesh.triangles = std::move(kept);
}

void erase_fan(Mesh& mesh, PointId v) {
  std::erase_if(mesh.triangles, [v](const Triangle& t) { return t[0] == v || t[1] == v || t[2] == v; });
}

std::vector<std::size_t> loop_sizes(const Mesh& mesh) {
  std::vector<std::size_t> sizes;
  for (const BoundaryLoop& l : trace_boundary_loops(mesh.vertices, arbitrary_sign_normals(mesh), mesh.triangles))
    sizes.push_back(l.vertices.size());
  std::sort(sizes.begin(), sizes.end());
  return sizes;
}

HoleFillingStats fill(Mesh& mesh, RepairParams params = {}) {
  return fill_holes(mesh.vertices, arbitrary_sign_normals(mesh), mesh.triangles, params);
}

RepairParams with_evaluation(EarEvaluation e) {
  RepairParams p;
  p.ear_evaluation = e;
  return p;
}

double total_area(const Mesh& mesh) {
  double a = 0;
  for (const Triangle& t : mesh.triangles) a += 0.5 * norm(normal_of(mesh, t));
  return a;
}

void expect_manifold_and_oriented(const Topology& t) {
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.inconsistent_edges, 0u);
  EXPECT_EQ(t.duplicate_triangles, 0u);
  EXPECT_EQ(t.degenerate_triangles, 0u);
}

void expect_closed(const Mesh& mesh, int genus) {
  const Topology t = analyze_topology(mesh);
  expect_manifold_and_oriented(t);
  EXPECT_TRUE(t.is_closed_manifold());
  EXPECT_EQ(t.genus(), genus);
}

/// Latitude-longitude sphere of radius 1, oriented outward: poles plus nlat - 1 rings.
Mesh uv_sphere(std::size_t nlat, std::size_t nlon) {
  Mesh m;
  m.vertices.push_back({0, 0, 1});
  for (std::size_t k = 1; k < nlat; ++k)
    for (std::size_t i = 0; i < nlon; ++i) {
      const double th = kPi * double(k) / double(nlat), ph = 2 * kPi * double(i) / double(nlon);
      m.vertices.push_back({std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)});
    }
  const auto south = PointId(m.vertices.size());
  m.vertices.push_back({0, 0, -1});
  const auto at = [nlon](std::size_t k, std::size_t i) { return PointId(1 + (k - 1) * nlon + i % nlon); };
  for (std::size_t i = 0; i < nlon; ++i) m.triangles.push_back({0, at(1, i), at(1, i + 1)});
  for (std::size_t k = 1; k + 1 < nlat; ++k)
    for (std::size_t i = 0; i < nlon; ++i) {
      m.triangles.push_back({at(k, i), at(k + 1, i), at(k + 1, i + 1)});
      m.triangles.push_back({at(k, i), at(k + 1, i + 1), at(k, i + 1)});
    }
  for (std::size_t i = 0; i < nlon; ++i) m.triangles.push_back({at(nlat - 1, i), south, at(nlat - 1, i + 1)});
  return m;
}

// ---------------------------------------------------------------- tracing

TEST(HoleTracing, ClosedMeshesHaveNoLoops) {
  const Mesh torus = torus_grid(8, 6);
  EXPECT_TRUE(trace_boundary_loops(torus.vertices, {}, torus.triangles).empty());
  const Mesh oct = octahedron();
  EXPECT_TRUE(trace_boundary_loops(oct.vertices, {}, oct.triangles).empty());
}

TEST(HoleTracing, OctahedronWithoutAFaceHasOneLoopRunningLikeTheMissingFace) {
  Mesh mesh = octahedron();
  const Triangle missing = mesh.triangles[3];
  erase_triangles(mesh, [](std::size_t f) { return f == 3; });
  const auto loops = trace_boundary_loops(mesh.vertices, arbitrary_sign_normals(mesh), mesh.triangles);
  ASSERT_EQ(loops.size(), 1u);
  ASSERT_EQ(loops[0].vertices.size(), 3u);
  // Opposite to the remaining triangles = the missing face's own direction.
  const auto& v = loops[0].vertices;
  const auto start = std::find(missing.begin(), missing.end(), v[0]) - missing.begin();
  ASSERT_LT(start, 3);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(v[k], missing[(start + k) % 3]);
}

TEST(HoleTracing, AnnulusHasTwoLoops) {
  const Mesh mesh = annulus(12, 2);
  EXPECT_EQ(loop_sizes(mesh), (std::vector<std::size_t>{12, 12}));
}

/// Two quad cells of a square grid that touch at one corner: that vertex has four boundary
/// edges and the half-space rule must keep the two holes apart.
class HoleTracingTouching : public ::testing::TestWithParam<std::pair<int, int>> {};

TEST_P(HoleTracingTouching, TwoHolesTouchingAtAVertexAreTwoLoopsAndBothFill) {
  const std::size_t n = 8;
  Mesh mesh = square_grid(n, n);
  const auto [di, dj] = GetParam();
  const std::size_t q1 = 3 * n + 3, q2 = (3 + dj) * n + (3 + di);
  erase_triangles(mesh, [&](std::size_t f) { return f / 2 == q1 || f / 2 == q2; });
  EXPECT_EQ(analyze_topology(mesh).nonmanifold_vertices, 1u);
  EXPECT_EQ(loop_sizes(mesh), (std::vector<std::size_t>{4, 4, 4 * n}));
  Mesh reversed = mesh;  // another start edge for every loop
  std::reverse(reversed.triangles.begin(), reversed.triangles.end());
  EXPECT_EQ(loop_sizes(reversed), (std::vector<std::size_t>{4, 4, 4 * n}));

  const HoleFillingStats stats = fill(mesh);
  EXPECT_EQ(stats.holes, 3u);
  EXPECT_EQ(stats.filled, 2u);
  EXPECT_EQ(stats.partly_filled, 1u);  // the outer boundary (32 edges): no valid ear
  EXPECT_EQ(stats.triangles_added, 4u);
  const Topology t = analyze_topology(mesh);
  expect_manifold_and_oriented(t);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_EQ(t.boundary_loops, 1u);
  EXPECT_EQ(t.boundary_edges, 4 * n);
  EXPECT_NEAR(total_area(mesh), 1.0, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(HoleTracingDiagonals, HoleTracingTouching,
                         ::testing::Values(std::pair{1, 1}, std::pair{1, -1}, std::pair{-1, 1}, std::pair{-1, -1}));

TEST(HoleTracing, TouchingHolesOnACurvedSurfaceAreTwoLoops) {
  const std::size_t nu = 16, nv = 8;
  Mesh mesh = torus_grid(nu, nv);
  erase_triangles(mesh, [](std::size_t f) { return f / 2 == 3 * nv + 3 || f / 2 == 4 * nv + 4; });
  EXPECT_EQ(loop_sizes(mesh), (std::vector<std::size_t>{4, 4}));
  EXPECT_EQ(fill(mesh).filled, 2u);
  expect_closed(mesh, 1);
}

TEST(HoleTracing, ThreeTriangleHolesAroundOneVertexAreThreeLoops) {
  Mesh mesh = square_grid(6, 6);
  const PointId v = 3 * 7 + 3;
  std::vector<std::size_t> fan;
  for (std::size_t f = 0; f < mesh.triangles.size(); ++f)
    if (std::ranges::find(mesh.triangles[f], v) != mesh.triangles[f].end()) fan.push_back(f);
  ASSERT_EQ(fan.size(), 6u);
  const auto angle = [&](std::size_t f) {
    const Vec3 d = centroid_of(mesh, mesh.triangles[f]) - mesh.vertices[v];
    return std::atan2(d.y, d.x);
  };
  std::sort(fan.begin(), fan.end(), [&](std::size_t a, std::size_t b) { return angle(a) < angle(b); });
  erase_triangles(mesh, [&](std::size_t f) { return f == fan[0] || f == fan[2] || f == fan[4]; });
  EXPECT_EQ(loop_sizes(mesh), (std::vector<std::size_t>{3, 3, 3, 24}));

  EXPECT_EQ(fill(mesh).filled, 3u);
  const Topology t = analyze_topology(mesh);
  expect_manifold_and_oriented(t);
  EXPECT_EQ(t.nonmanifold_vertices, 0u);
  EXPECT_EQ(t.boundary_edges, 24u);
  EXPECT_NEAR(total_area(mesh), 1.0, 1e-12);
}

// ---------------------------------------------------------------- filling

TEST(HoleFilling, EmptyInputAndBadIndices) {
  std::vector<Triangle> none;
  const HoleFillingStats s = fill_holes({}, {}, none, RepairParams{});
  EXPECT_EQ(s.holes, 0u);
  EXPECT_EQ(s.triangles_added, 0u);
  std::vector<Triangle> bad{{0, 1, 7}};
  EXPECT_THROW(fill_holes({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {}, bad, RepairParams{}), Error);
}

TEST(HoleFilling, OctahedronMissingFaceIsClosed) {
  Mesh mesh = octahedron();
  erase_triangles(mesh, [](std::size_t f) { return f == 5; });
  const HoleFillingStats s = fill(mesh);
  EXPECT_EQ(s.holes, 1u);
  EXPECT_EQ(s.filled, 1u);
  EXPECT_EQ(s.triangles_added, 1u);
  expect_closed(mesh, 0);
  EXPECT_NEAR(signed_volume(mesh), 4.0 / 3.0, 1e-12);
}

TEST(HoleFilling, TetrahedronMissingFaceIsClosedWithinTheFoldLimit) {
  Mesh mesh = tetrahedron();  // the new face is turned by 125 degrees against the slanted one
  erase_triangles(mesh, [](std::size_t f) { return f == 0; });
  EXPECT_EQ(fill(mesh).filled, 1u);
  expect_closed(mesh, 0);
  EXPECT_NEAR(signed_volume(mesh), 1.0 / 6.0, 1e-12);
}

TEST(HoleFilling, LoneTriangleIsNotDoubled) {
  Mesh mesh = tetrahedron();
  mesh.triangles.resize(1);
  const HoleFillingStats s = fill(mesh);
  EXPECT_EQ(s.partly_filled, 1u);
  EXPECT_EQ(s.triangles_added, 0u);
  EXPECT_EQ(mesh.triangles.size(), 1u);
}

TEST(HoleFilling, TorusVertexFanIsClosedToGenusOne) {
  Mesh mesh = torus_grid(12, 8);
  erase_fan(mesh, 0);
  EXPECT_EQ(loop_sizes(mesh), (std::vector<std::size_t>{6}));
  const HoleFillingStats s = fill(mesh);
  EXPECT_EQ(s.filled, 1u);
  EXPECT_EQ(s.triangles_added, 4u);
  expect_closed(mesh, 1);
}

TEST(HoleFilling, PlanarHoleOfTwentyEdgesIsTiledWithoutOverlap) {
  Mesh mesh = square_grid(12, 12);
  erase_triangles(mesh, [](std::size_t f) {
    const std::size_t i = f / 2 % 12, j = f / 2 / 12;
    return i >= 3 && i < 8 && j >= 3 && j < 8;
  });
  EXPECT_EQ(loop_sizes(mesh), (std::vector<std::size_t>{20, 48}));
  const std::size_t before = mesh.triangles.size();
  for (const EarEvaluation e : {EarEvaluation::neighbour_angle, EarEvaluation::angle, EarEvaluation::edge_length}) {
    Mesh m = mesh;
    const HoleFillingStats s = fill(m, with_evaluation(e));
    EXPECT_EQ(s.filled, 1u);
    EXPECT_EQ(s.triangles_added, 18u);
    for (std::size_t f = before; f < m.triangles.size(); ++f)
      EXPECT_GT(normalized(normal_of(m, m.triangles[f])).z, 1 - 1e-12);
    EXPECT_NEAR(total_area(m), 1.0, 1e-12);
    EXPECT_EQ(analyze_topology(m).boundary_loops, 1u);
  }
}

TEST(HoleFilling, CurvedHoleOfTwentyEdgesOnATorusClosesWithoutFoldOver) {
  const std::size_t nu = 32, nv = 16;
  const double R = 2.0;
  Mesh mesh = torus_grid(nu, nv, R, 0.5);
  erase_triangles(mesh, [](std::size_t f) { return f / 2 / nv < 5 && f / 2 % nv < 5; });
  EXPECT_EQ(loop_sizes(mesh), (std::vector<std::size_t>{20}));
  const std::size_t before = mesh.triangles.size();
  EXPECT_EQ(fill(mesh).filled, 1u);
  expect_closed(mesh, 1);
  for (std::size_t f = before; f < mesh.triangles.size(); ++f) {
    const Triangle& t = mesh.triangles[f];
    const Vec3 c = centroid_of(mesh, t);
    const double u = std::atan2(c.y, c.x);
    const Vec3 surface_normal = c - Vec3{R * std::cos(u), R * std::sin(u), 0};
    EXPECT_LT(angle_between(normal_of(mesh, t), surface_normal), kPi / 2) << "triangle " << f;
  }
}

TEST(HoleFilling, EveryEarEvaluationFillsATwelveEdgeHoleOnASphere) {
  const std::size_t nlat = 12, nlon = 16;
  Mesh sphere = uv_sphere(nlat, nlon);
  ASSERT_GT(signed_volume(sphere), 0);
  const double volume = signed_volume(sphere);
  erase_triangles(sphere, [&](std::size_t f) {
    if (f < nlon) return false;
    const std::size_t q = (f - nlon) / 2, k = 1 + q / nlon, i = q % nlon;
    return (k == 5 || k == 6) && i < 4;
  });
  EXPECT_EQ(loop_sizes(sphere).front(), 12u);
  for (const EarEvaluation e : {EarEvaluation::neighbour_angle, EarEvaluation::angle, EarEvaluation::edge_length}) {
    Mesh m = sphere;
    const std::size_t before = m.triangles.size();
    const HoleFillingStats s = fill(m, with_evaluation(e));
    EXPECT_EQ(s.filled, 1u);
    EXPECT_EQ(s.triangles_added, 10u);
    expect_closed(m, 0);
    SCOPED_TRACE(static_cast<int>(e));
    for (std::size_t f = before; f < m.triangles.size(); ++f)
      EXPECT_GT(dot(normal_of(m, m.triangles[f]), centroid_of(m, m.triangles[f])), 0) << "triangle " << f;
    EXPECT_NEAR(signed_volume(m), volume, 0.02 * volume);
  }
}

TEST(HoleFilling, LargeHoleStaysOpen) {
  Mesh mesh = annulus(60, 2);
  const std::size_t before = mesh.triangles.size();
  const HoleFillingStats s = fill(mesh);
  EXPECT_EQ(s.holes, 2u);
  EXPECT_EQ(s.left_open, 2u);
  EXPECT_EQ(s.triangles_added, 0u);
  EXPECT_EQ(mesh.triangles.size(), before);
  EXPECT_EQ(analyze_topology(mesh).boundary_loops, 2u);
}

/// The inner rim of annulus(60, 2) with three notches: one triangle missing at each.
Mesh notched_annulus() {
  Mesh mesh = annulus(60, 2);
  erase_triangles(mesh, [](std::size_t f) { return f == 1 || f == 41 || f == 81; });
  return mesh;
}

TEST(HoleFilling, ShapeImprovementFillsTheNotchesOfABoundary) {
  Mesh mesh = notched_annulus();
  EXPECT_EQ(loop_sizes(mesh), (std::vector<std::size_t>{60, 63}));
  const std::size_t before = mesh.triangles.size();
  const HoleFillingStats s = fill(mesh);
  EXPECT_EQ(s.left_open, 2u);
  EXPECT_EQ(s.triangles_added, 3u);
  EXPECT_EQ(loop_sizes(mesh), (std::vector<std::size_t>{60, 60}));
  for (std::size_t f = before; f < mesh.triangles.size(); ++f)
    EXPECT_GT(normalized(normal_of(mesh, mesh.triangles[f])).z, 1 - 1e-12);
  const Topology t = analyze_topology(mesh);
  expect_manifold_and_oriented(t);
  EXPECT_EQ(t.boundary_loops, 2u);
  EXPECT_EQ(fill(mesh).triangles_added, 0u);  // nothing left to improve
}

TEST(HoleFilling, ShapeImprovementNeverTurnsABoundaryIntoAHole) {
  Mesh mesh = notched_annulus();
  RepairParams params;
  params.max_hole_edges = 61;  // the 63-edge rim is a boundary; it may lose one edge only
  const HoleFillingStats s = fill(mesh, params);
  EXPECT_EQ(s.left_open, 1u);
  EXPECT_EQ(s.partly_filled, 1u);  // the 60-edge outer rim is a "hole" without valid ears
  EXPECT_EQ(s.triangles_added, 1u);
  EXPECT_EQ(loop_sizes(mesh), (std::vector<std::size_t>{60, 62}));
}

/// square_grid(10, 10) without the 4 x 4 cells from (3, 3), the middle vertex of the hole's
/// top side pulled down into the hole: a spike of 53 degrees, the sharpest corner.
Mesh spiked_hole() {
  Mesh mesh = square_grid(10, 10);
  erase_triangles(mesh, [](std::size_t f) {
    const std::size_t i = f / 2 % 10, j = f / 2 / 10;
    return i >= 3 && i < 7 && j >= 3 && j < 7;
  });
  mesh.vertices[7 * 11 + 5] = {0.5, 0.5, 0};
  return mesh;
}

TEST(HoleFilling, EarOverlappingExistingTrianglesIsRejected) {
  Mesh mesh = spiked_hole();
  const PointId tip = 7 * 11 + 5;
  const VertexTriangles vt = vertex_triangles(mesh.triangles, mesh.vertices.size());
  const auto loops = detail::trace_loops(mesh.vertices, {}, mesh.triangles, vt);
  const auto hole = std::find_if(loops.begin(), loops.end(), [](const auto& l) { return l.vertices.size() == 16; });
  ASSERT_NE(hole, loops.end());
  const auto& v = hole->vertices;
  const std::size_t i = std::find(v.begin(), v.end(), tip) - v.begin();
  ASSERT_LT(i, v.size());
  // The spike is the smallest angle of the hole, so the angle evaluation would cut it first.
  const auto angle_at = [&](std::size_t k) {
    const Vec3& p = mesh.vertices[v[k]];
    return angle_between(mesh.vertices[v[(k + 15) % 16]] - p, mesh.vertices[v[(k + 1) % 16]] - p);
  };
  for (std::size_t k = 0; k < 16; ++k) {
    if (k == i) continue;
    EXPECT_LT(angle_at(i), angle_at(k));
  }

  detail::EdgeIndex edges(mesh.triangles, vt);
  std::vector<Triangle> triangles = mesh.triangles;
  detail::EarCutter cutter(mesh.vertices, triangles, edges, *hole, detail::hole_rules(EarEvaluation::angle));
  EXPECT_EQ(cutter.rejection(i), detail::EarRejection::overlap);

  for (const EarEvaluation e : {EarEvaluation::angle, EarEvaluation::edge_length, EarEvaluation::neighbour_angle}) {
    Mesh m = mesh;
    const std::size_t before = m.triangles.size();
    EXPECT_EQ(fill(m, with_evaluation(e)).filled, 1u);
    for (std::size_t f = before; f < m.triangles.size(); ++f)
      EXPECT_GT(normalized(normal_of(m, m.triangles[f])).z, 1 - 1e-12);
    EXPECT_NEAR(total_area(m), 1.0, 1e-12);  // all +z and the unit square once: no overlap
    expect_manifold_and_oriented(analyze_topology(m));
  }
}

/// A strip of triangles (facing +z) between the polygon `hole` and its copy scaled by 2
/// about `centre` (valid when the polygon is star-shaped about it).
Mesh planar_ring(const std::vector<Vec3>& hole, const Vec3& centre) {
  Mesh mesh;
  const auto n = static_cast<PointId>(hole.size());
  mesh.vertices = hole;
  for (const Vec3& h : hole) mesh.vertices.push_back(centre + (h - centre) * 2.0);
  for (PointId i = 0; i < n; ++i) {
    const PointId j = (i + 1) % n;
    mesh.triangles.push_back({i, n + i, n + j});
    mesh.triangles.push_back({i, n + j, j});
  }
  for (Triangle& t : mesh.triangles)
    if (normal_of(mesh, t).z < 0) std::swap(t[1], t[2]);
  return mesh;
}

TEST(HoleFilling, EarEnclosingAnotherLoopVertexIsRejected) {
  // A V-shaped hole: the ear at the bottom vertex 1 would cover the notch vertex 4.
  const std::vector<Vec3> hole{{-2, 0.5, 0}, {0, -1, 0}, {2, 0.5, 0}, {2, 2, 0}, {0, -0.2, 0}, {-2, 2, 0}};
  const Mesh mesh = planar_ring(hole, {0, -0.6, 0});
  const VertexTriangles vt = vertex_triangles(mesh.triangles, mesh.vertices.size());
  const auto loops = detail::trace_loops(mesh.vertices, {}, mesh.triangles, vt);
  const auto inner = std::find_if(loops.begin(), loops.end(), [](const auto& l) { return l.vertices[0] < 6; });
  ASSERT_NE(inner, loops.end());
  ASSERT_EQ(inner->vertices.size(), 6u);
  const std::size_t bottom = std::find(inner->vertices.begin(), inner->vertices.end(), 1u) - inner->vertices.begin();

  std::vector<Triangle> triangles = mesh.triangles;
  detail::EdgeIndex edges(triangles, vt);
  detail::EarCutter cutter(mesh.vertices, triangles, edges, *inner, detail::hole_rules(EarEvaluation::angle));
  EXPECT_EQ(cutter.rejection(bottom), detail::EarRejection::encloses_vertex);
  const detail::CutResult cut = cutter.run();
  EXPECT_TRUE(cut.closed);
  ASSERT_EQ(cut.triangles_added, 4u);
  double area = 0, hole_area = 0;
  for (std::size_t f = mesh.triangles.size(); f < triangles.size(); ++f) {
    const Vec3 n = cross(mesh.vertices[triangles[f][1]] - mesh.vertices[triangles[f][0]],
                         mesh.vertices[triangles[f][2]] - mesh.vertices[triangles[f][0]]);
    EXPECT_GT(n.z, 0);
    area += 0.5 * n.z;
  }
  for (std::size_t i = 0; i < 6; ++i) hole_area += 0.5 * cross(hole[i], hole[(i + 1) % 6]).z;
  EXPECT_NEAR(area, std::abs(hole_area), 1e-12);
}

TEST(HoleFilling, HoleWhoseOnlyDiagonalExistsStaysPartlyFilled) {
  Mesh mesh = square_grid(1, 1);  // two triangles; the loop's diagonal (0, 3) is their edge
  const VertexTriangles vt = vertex_triangles(mesh.triangles, mesh.vertices.size());
  const auto loops = detail::trace_loops(mesh.vertices, {}, mesh.triangles, vt);
  ASSERT_EQ(loops.size(), 1u);
  detail::EdgeIndex edges(mesh.triangles, vt);
  std::vector<Triangle> triangles = mesh.triangles;
  const detail::EarCutter cutter(mesh.vertices, triangles, edges, loops[0], detail::hole_rules(EarEvaluation::angle));
  std::size_t existing = 0, overlap = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    const detail::EarRejection r = cutter.rejection(i);
    existing += r == detail::EarRejection::existing_edge;
    overlap += r == detail::EarRejection::overlap;
  }
  EXPECT_EQ(existing, 2u);  // the ears at 1 and 2 would need the diagonal
  EXPECT_EQ(overlap, 2u);   // the ears at 0 and 3 lie on the two triangles

  const HoleFillingStats s = fill(mesh);
  EXPECT_EQ(s.partly_filled, 1u);
  EXPECT_EQ(s.triangles_added, 0u);
  const Topology t = analyze_topology(mesh);
  expect_manifold_and_oriented(t);
  EXPECT_EQ(t.boundary_edges, 4u);
}

TEST(HoleFilling, ExistingChordAcrossTheHoleIsNotUsedAgain) {
  // A tube of three vertices around: the fan of vertex 0 leaves a hole of six edges whose
  // opposite vertices 1 and 2 are already joined by an edge (with two triangles).
  Mesh mesh = torus_grid(8, 3);
  erase_fan(mesh, 0);
  EXPECT_EQ(loop_sizes(mesh), (std::vector<std::size_t>{6}));
  EXPECT_EQ(fill(mesh).filled, 1u);
  expect_closed(mesh, 1);
}

}  // namespace
}  // namespace crust

namespace crust {
namespace {

/// The inner loop of a planar ring around the regular `n`-gon of radius 1, cut with rules
/// under which no ear is ever valid (every one blunt): only the closing fan can close it.
struct StuckHole {
  Mesh mesh;
  std::vector<Triangle> triangles;
  detail::CutResult cut;
  explicit StuckHole(std::size_t n) {
    std::vector<Vec3> hole;
    for (std::size_t k = 0; k < n; ++k) {
      const double a = 2 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
      hole.push_back({std::cos(a), std::sin(a), 0});
    }
    mesh = planar_ring(hole, {0, 0, 0});
    const VertexTriangles vt = vertex_triangles(mesh.triangles, mesh.vertices.size());
    const auto loops = detail::trace_loops(mesh.vertices, {}, mesh.triangles, vt);
    const auto inner = std::find_if(loops.begin(), loops.end(), [&](const auto& l) { return l.vertices[0] < n; });
    EXPECT_NE(inner, loops.end());
    triangles = mesh.triangles;
    detail::EdgeIndex edges(triangles, vt);
    detail::EarRules rules = detail::hole_rules(EarEvaluation::angle);
    rules.max_inner_angle = 0.01;  // every ear is blunt
    rules.fan_close = true;
    detail::EarCutter cutter(mesh.vertices, triangles, edges, *inner, rules);
    EXPECT_EQ(cutter.rejection(0), detail::EarRejection::blunt);
    cut = cutter.run();
  }
};

TEST(HoleFilling, ALoopOfAFewVerticesWithoutAValidEarClosesByAFan) {
  for (const std::size_t n : {4u, 6u, 8u}) {
    StuckHole h(n);
    ASSERT_TRUE(h.cut.closed) << n;
    EXPECT_EQ(h.cut.triangles_added, n - 2);
    Mesh m = h.mesh;
    m.triangles = h.triangles;
    for (std::size_t f = h.mesh.triangles.size(); f < m.triangles.size(); ++f)
      EXPECT_GT(normalized(normal_of(m, m.triangles[f])).z, 1 - 1e-12) << "the fan faces like the ring";
    const double polygon = 0.5 * static_cast<double>(n) * std::sin(2 * std::numbers::pi / static_cast<double>(n));
    EXPECT_NEAR(total_area(m), 3 * polygon + polygon, 1e-9);  // ring (4 - 1 polygons) + the hole, once
    const Topology t = analyze_topology(m);
    EXPECT_EQ(t.boundary_loops, 1u) << "only the outer rim is left";
    expect_manifold_and_oriented(t);
  }
}

TEST(HoleFilling, ALargerLoopWithoutAValidEarStaysOpen) {
  StuckHole h(detail::EarCutter::kFanCloseVertices + 2);
  EXPECT_FALSE(h.cut.closed);
  EXPECT_EQ(h.triangles.size(), h.mesh.triangles.size()) << "nothing added";
}

}  // namespace
}  // namespace crust
