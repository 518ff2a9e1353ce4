// Decimate, reconstruct the reduced set, replay the merge graph: every original point is a
// vertex again, the topology of the true surface holds, no fold-overs, and the quality
// matches a direct reconstruction of all points.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <map>
#include <tuple>
#include <cmath>
#include <vector>

#include <tbb/global_control.h>

#include "crust/decimate/decimation.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/mesh/inspect.hpp"
#include "crust/io/mesh_io.hpp"
#include "crust/decimate/merge_graph.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/replay/replay.hpp"
#include "support/open_surfaces.hpp"
#include "support/reconstruction_checks.hpp"
#include "support/surfaces.hpp"
#include "support/cli.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

using test::count_fold_overs;

struct Replayed {
  Mesh mesh;
  Report report;
  ReplayStats replay;
  std::size_t reduced = 0;
  std::size_t reduced_folds = 0;  // fold-overs of the reduced reconstruction
};

Replayed decimate_and_replay(const std::vector<Vec3>& points, std::size_t target, const test::TempDir& dir,
                             const ReplayParams& params = {}) {
  Replayed out;
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(points), dir.path());
  const Config config;
  const DecimationResult d = decimate(grid, dir.path(), target, config.decimate, config.grid, 2);
  const MergeGraphCheck check = check_merge_graph(d.merges, d.nodes);
  EXPECT_TRUE(check.ok) << check.problem;
  out.reduced = d.reduced.positions.size();
  const Mesh reduced = reconstruct_points(d.reduced, config, out.report, "reduced");
  out.reduced_folds = count_fold_overs(reduced);
  out.mesh = replay_merges(reduced, d, grid, params, &out.replay);
  return out;
}

/// Every input point is exactly one vertex, within float32 precision of it.
void expect_every_point_a_vertex(const Mesh& mesh, const std::vector<Vec3>& points, double extent) {
  ASSERT_EQ(mesh.vertices.size(), points.size());
  std::vector<int> seen(points.size(), 0);
  double worst = 0;
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    const std::uint64_t i = mesh.vertex_input_index[v];
    ASSERT_LT(i, points.size());
    ++seen[i];
    worst = std::max(worst, norm(mesh.origin + mesh.vertices[v] - points[i]));
  }
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
  EXPECT_LT(worst, 1e-6 * extent) << "float32 precision of the grid";
}

TEST(Replay, SphereOf200kFrom10kIsAClosedGenus0SurfaceThroughEveryPoint) {
  test::TempDir dir("replay_sphere");
  const std::vector<Vec3> points = test::sphere_uniform(200000, 1.0, {}, 11);
  const Replayed r = decimate_and_replay(points, 10000, dir);
  EXPECT_LE(r.reduced, 10000u);
  expect_every_point_a_vertex(r.mesh, points, 2.0);
  const Topology t = analyze_topology(r.mesh);
  test::expect_closed_oriented_manifold(t, 2);
  EXPECT_EQ(t.genus(), 0);
  EXPECT_EQ(count_fold_overs(r.mesh), 0u);
  EXPECT_EQ(r.replay.fold_overs, 0u);
  EXPECT_LE(r.replay.bytes_per_vertex, 64.0);
  // Every triangle stays close to the sphere (spacing ~0.005 here).
  EXPECT_LT(test::worst_centroid_distance(r.mesh, [](const Vec3& p) { return test::distance_to_sphere(p, {}, 1.0); }),
            2e-3);

  // Quality: F-score at 0.5% of the diagonal against the true sphere, within 1% of a direct
  // reconstruction of all 200k points.
  const std::vector<Vec3> truth = test::sphere_uniform(200000, 1.0, {}, 12);
  InspectOptions options;
  options.reference_points = &truth;
  options.samples = 100000;
  const Inspection replayed = inspect_mesh(r.mesh, options);
  const Inspection direct = inspect_mesh(test::reconstruct(points), options);
  ASSERT_TRUE(replayed.distances && direct.distances);
  EXPECT_NEAR(replayed.distances->f_score_05, direct.distances->f_score_05, 0.01);
  EXPECT_GT(replayed.distances->f_score_05, 0.9);
}

TEST(Replay, TorusKeepsGenusOne) {
  test::TempDir dir("replay_torus");
  const std::vector<Vec3> points = test::torus(120000, 2.0, 0.7, 5);
  const Replayed r = decimate_and_replay(points, 8000, dir);
  expect_every_point_a_vertex(r.mesh, points, 5.4);
  const Topology t = analyze_topology(r.mesh);
  test::expect_closed_oriented_manifold(t, 0);
  EXPECT_EQ(t.genus(), 1);
  EXPECT_EQ(count_fold_overs(r.mesh), 0u);
}

TEST(Replay, OpenTerrainKeepsItsSingleBoundaryLoop) {
  test::TempDir dir("replay_terrain");
  const std::vector<Vec3> points = test::terrain(60000, 3);
  const Replayed r = decimate_and_replay(points, 4000, dir);
  expect_every_point_a_vertex(r.mesh, points, 2.5);
  const Topology t = analyze_topology(r.mesh);
  test::expect_open_oriented_manifold(t, 1);
  // The reduced terrain's ragged boundary (after boundary filtering) keeps a few inverted
  // triangles through the replay: at most 1 in 10,000.
  EXPECT_LE(count_fold_overs(r.mesh), r.reduced_folds + r.mesh.triangles.size() / 10000);
}

/// The reduced mesh without the triangles at the vertices `drop` (as if the extraction or the
/// filters had left them out), and without every vertex that then has no triangle.
Mesh without_vertices(const Mesh& mesh, const std::function<bool(PointId)>& drop) {
  Mesh out;
  out.origin = mesh.origin;
  std::vector<PointId> renumbered(mesh.vertices.size(), kNone);
  for (const Triangle& t : mesh.triangles) {
    if (drop(t[0]) || drop(t[1]) || drop(t[2])) continue;
    Triangle kept{};
    for (int k = 0; k < 3; ++k) {
      if (renumbered[t[k]] == kNone) {
        renumbered[t[k]] = static_cast<PointId>(out.vertices.size());
        out.vertices.push_back(mesh.vertices[t[k]]);
        out.vertex_input_index.push_back(mesh.vertex_input_index[t[k]]);
      }
      kept[k] = renumbered[t[k]];
    }
    out.triangles.push_back(kept);
  }
  return out;
}

TEST(Replay, ReducedPointsLeftOutOfTheMeshAreJoinedBackWithEveryPointUnderThem) {
  test::TempDir dir("replay_rejoin");
  const std::vector<Vec3> points = test::sphere_uniform(60000, 1.0, {}, 21);
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(points), dir.path());
  const Config config;
  const DecimationResult d = decimate(grid, dir.path(), 6000, config.decimate, config.grid, 2);
  Report report;
  const Mesh full = reconstruct_points(d.reduced, config, report, "reduced");
  ASSERT_EQ(full.vertices.size(), d.reduced.positions.size()) << "every reduced point a vertex to start with";
  // Scattered single vertices (every 97th) and a whole cap (z > 0.9) left out.
  const Mesh reduced = without_vertices(full, [&](PointId v) {
    return v % 97 == 0 || (full.origin + full.vertices[v]).z > 0.9;
  });
  const std::size_t left_out = full.vertices.size() - reduced.vertices.size();
  ASSERT_GT(left_out, 100u);
  ASSERT_GT(analyze_topology(reduced).boundary_loops, 10u) << "holes where they were";
  // The holes stay (a joined point hangs on the rim it is nearest to; hole filling is the
  // repair's, before the replay), but no point is missing any more.
  ReplayStats stats;
  const Mesh mesh = replay_merges(reduced, d, grid, {}, &stats);
  EXPECT_EQ(stats.rejoined, left_out);
  EXPECT_EQ(stats.not_placed, 0u);
  EXPECT_EQ(stats.missing_leaves, 0u);
  expect_every_point_a_vertex(mesh, points, 2.0);
  const Topology t = analyze_topology(mesh);
  EXPECT_EQ(t.nonmanifold_edges, 0u);
  EXPECT_EQ(t.inconsistent_edges + t.duplicate_triangles, 0u);
  EXPECT_EQ(t.components, 1u) << "every joined point hangs on the mesh";
  EXPECT_LE(t.boundary_loops, analyze_topology(reduced).boundary_loops) << "joining opens no hole";
  EXPECT_LE(count_fold_overs(mesh), mesh.triangles.size() / 10000) << "at most 1 in 10,000 inverted";

  // Points removed as stray components stay out, with every original point under them.
  std::vector<bool> in_mesh(d.reduced.positions.size(), false);
  for (const std::uint64_t p : reduced.vertex_input_index) in_mesh[p] = true;
  const std::vector<std::uint64_t> stray{static_cast<std::uint64_t>(std::find(in_mesh.begin(), in_mesh.end(), false) - in_mesh.begin())};
  ReplayStats without;
  const Mesh kept_out = replay_merges(reduced, d, grid, {}, &without, &stray);
  EXPECT_EQ(without.rejoined, left_out - 1);
  EXPECT_GE(without.missing_leaves, 1u);
  EXPECT_EQ(kept_out.vertices.size() + without.missing_leaves, points.size());
}

// Small regions, so that every level runs in parallel and many splits reach outside their
// region (retried in bigger ones, then sequentially).
constexpr ReplayParams kSmallRegions{.cell_vertices = 256, .parallel_min_vertices = 0};

TEST(Replay, InParallelRegionsTheSphereIsClosedAndTheSameOnOneOrTwoThreads) {
  test::TempDir dir("replay_parallel");
  const std::vector<Vec3> points = test::sphere_uniform(100000, 1.0, {}, 17);
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(points), dir.path());
  const Config config;
  Report report;
  const DecimationResult d = decimate(grid, dir.path(), 5000, config.decimate, config.grid, 2);
  const Mesh reduced = reconstruct_points(d.reduced, config, report, "reduced");
  std::vector<Mesh> meshes;
  for (const int threads : {1, 2}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    ReplayStats r;
    meshes.push_back(replay_merges(reduced, d, grid, kSmallRegions, &r));
    EXPECT_GT(r.splits_retried, 0u) << "the regions are small: some splits reach outside";
    EXPECT_LT(r.splits_sequential, r.splits_retried);
    EXPECT_LE(r.bytes_per_vertex, 64.0);
  }
  expect_every_point_a_vertex(meshes[0], points, 2.0);
  const Topology t = analyze_topology(meshes[0]);
  test::expect_closed_oriented_manifold(t, 2);
  EXPECT_EQ(t.genus(), 0);
  EXPECT_EQ(count_fold_overs(meshes[0]), 0u);
  // The result depends on the regions only: the same mesh, vertex for vertex.
  EXPECT_EQ(meshes[0].vertex_input_index, meshes[1].vertex_input_index);
  EXPECT_TRUE(meshes[0].triangles == meshes[1].triangles);
}

TEST(Replay, InParallelRegionsTheTorusAndTheTerrainKeepTheirTopology) {
  {
    test::TempDir dir("replay_parallel_torus");
    const std::vector<Vec3> points = test::torus(60000, 2.0, 0.7, 6);
    const Replayed r = decimate_and_replay(points, 5000, dir, kSmallRegions);
    expect_every_point_a_vertex(r.mesh, points, 5.4);
    const Topology t = analyze_topology(r.mesh);
    test::expect_closed_oriented_manifold(t, 0);
    EXPECT_EQ(t.genus(), 1);
    EXPECT_EQ(count_fold_overs(r.mesh), 0u);
  }
  {
    test::TempDir dir("replay_parallel_terrain");
    const std::vector<Vec3> points = test::terrain(60000, 3);
    const Replayed r = decimate_and_replay(points, 4000, dir, kSmallRegions);
    expect_every_point_a_vertex(r.mesh, points, 2.5);
    test::expect_open_oriented_manifold(analyze_topology(r.mesh), 1);
    EXPECT_LE(count_fold_overs(r.mesh), r.reduced_folds + r.mesh.triangles.size() / 10000);
  }
}

TEST(Replay, TheFileJobInterpolatesEveryInputPointExactly) {
  test::TempDir dir("replay_file");
  const std::vector<Vec3> points = test::sphere_uniform(30000, 50.0, {6.4e6, -2e5, 300}, 13);
  test::write_xyz(dir / "s.xyz", points);
  Config config;
  config.decimate.target_points = 3000;
  Report report;
  reconstruct_file(dir / "s.xyz", dir / "s.ply", config, report);
  EXPECT_GT(report.count("decimate", "iterations"), 2.0);
  const Mesh mesh = read_mesh(dir / "s.ply");
  ASSERT_EQ(mesh.vertices.size(), points.size());
  test::expect_file_vertices_are(dir / "s.ply", points);  // the exact stage, bit for bit
  test::expect_closed_oriented_manifold(analyze_topology(mesh), 2);
  EXPECT_EQ(test::dir_entries(dir.path()), (std::vector<std::string>{"s.ply", "s.xyz"}));

  // A preview stops at the reduced reconstruction.
  config.decimate.replay = false;
  Report preview;
  reconstruct_file(dir / "s.xyz", dir / "p.ply", config, preview);
  const Mesh reduced = read_mesh(dir / "p.ply");
  EXPECT_LE(reduced.vertices.size(), 3000u);
  EXPECT_EQ(preview.stage("replay"), nullptr);
  // decimate.enabled = false reconstructs all points directly.
  config.decimate.enabled = false;
  Report direct;
  reconstruct_file(dir / "s.xyz", dir / "d.ply", config, direct);
  EXPECT_EQ(direct.stage("decimate"), nullptr);
  EXPECT_EQ(read_mesh(dir / "d.ply").vertices.size(), points.size());
}

}  // namespace
}  // namespace crust
