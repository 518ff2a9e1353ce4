// The streamed replay (issue 16) against the in-memory one, on regions small enough that
// every surface is replayed in many of them: the same vertex set (every original point
// exactly once), the same topology, few vertices in memory at once; and the staged mesh
// written as PLY and put back on the exact input points.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <tuple>
#include <vector>

#include "crust/decimate/decimation.hpp"
#include "crust/decimate/merge_graph.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/io/mesh_io.hpp"
#include "crust/io/point_io.hpp"
#include "crust/io/point_stream.hpp"
#include "crust/io/staged_mesh.hpp"
#include "crust/io/tileset.hpp"
#include "crust/mesh/inspect.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/replay/replay.hpp"
#include "crust/replay/streamed_replay.hpp"
#include "support/cli.hpp"
#include "support/open_surfaces.hpp"
#include "support/reconstruction_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

struct Both {
  Mesh in_memory, streamed;
  ReplayStats memory_stats, streamed_stats;
  StreamedReplayStats streaming;
  StagedMesh staged;
  std::size_t reduced_folds = 0;
};

/// Decimates `points` to `target`, reconstructs, and replays both ways (the streamed one in
/// regions of `region_points` original points).
Both replay_both(const std::vector<Vec3>& points, std::size_t target, std::uint64_t region_points,
                 const test::TempDir& dir, const std::function<Mesh(const Mesh&)>& edit = {}) {
  Both out;
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(points), dir.path());
  const Config config;
  const DecimationResult d = decimate(grid, dir.path(), target, config.decimate, config.grid, 2);
  Report report;
  Mesh reduced = reconstruct_points(d.reduced, config, report, "reduced");
  if (edit) reduced = edit(reduced);
  out.reduced_folds = test::count_fold_overs(reduced);
  out.in_memory = replay_merges(reduced, d, grid, {}, &out.memory_stats);
  StreamedReplayParams params;
  params.region_points = region_points;
  out.staged = replay_streamed(reduced, d, grid, dir / "v.bin", dir / "f.bin", params, &out.streamed_stats,
                               &out.streaming);
  out.streamed = read_staged_mesh(out.staged);
  return out;
}

std::vector<std::uint64_t> sorted_indices(const Mesh& m) {
  std::vector<std::uint64_t> v = m.vertex_input_index;
  std::sort(v.begin(), v.end());
  return v;
}

/// Every input point exactly one vertex of both, at its position (float32 of the grid).
void expect_same_vertex_set(const Both& b, const std::vector<Vec3>& points, double extent) {
  std::vector<std::uint64_t> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  EXPECT_EQ(sorted_indices(b.in_memory), all);
  EXPECT_EQ(sorted_indices(b.streamed), all);
  double worst = 0;
  for (std::size_t v = 0; v < b.streamed.vertices.size(); ++v)
    worst = std::max(worst, norm(b.streamed.vertices[v] - points[b.streamed.vertex_input_index[v]]));
  EXPECT_LT(worst, 1e-6 * extent);
  EXPECT_EQ(b.streamed_stats.missing_leaves, 0u);
  EXPECT_EQ(b.streaming.walled_splits, 0u);
}

/// Many regions, and far fewer vertices in memory at once than in the mesh.
void expect_streamed(const Both& b) {
  EXPECT_GE(b.streaming.regions, 8u);
  EXPECT_LT(b.streaming.peak_vertices_in_memory, b.streamed.vertices.size() / 2);
}

TEST(StreamedReplay, SphereHasTheVertexSetAndTopologyOfTheInMemoryReplay) {
  test::TempDir dir("streamed_sphere");
  const std::vector<Vec3> points = test::sphere_uniform(150000, 1.0, {}, 31);
  const Both b = replay_both(points, 8000, 12000, dir);
  expect_streamed(b);
  expect_same_vertex_set(b, points, 2.0);
  const Topology memory = analyze_topology(b.in_memory), streamed = analyze_topology(b.streamed);
  test::expect_closed_oriented_manifold(streamed, 2);
  EXPECT_EQ(streamed.genus(), memory.genus());
  EXPECT_EQ(b.streamed.triangles.size(), b.in_memory.triangles.size());
  EXPECT_EQ(test::count_fold_overs(b.streamed), 0u);
  EXPECT_LT(test::worst_centroid_distance(b.streamed, [](const Vec3& p) { return test::distance_to_sphere(p, {}, 1.0); }),
            2e-3);
  // The triangles differ only near region borders: most are the in-memory replay's.
  std::vector<std::array<std::uint64_t, 3>> a, c;
  const auto key = [](const Mesh& m, const Triangle& t) {
    std::array<std::uint64_t, 3> k{m.vertex_input_index[t[0]], m.vertex_input_index[t[1]], m.vertex_input_index[t[2]]};
    std::rotate(k.begin(), std::min_element(k.begin(), k.end()), k.end());
    return k;
  };
  for (const Triangle& t : b.in_memory.triangles) a.push_back(key(b.in_memory, t));
  for (const Triangle& t : b.streamed.triangles) c.push_back(key(b.streamed, t));
  std::sort(a.begin(), a.end());
  std::sort(c.begin(), c.end());
  std::vector<std::array<std::uint64_t, 3>> common;
  std::set_intersection(a.begin(), a.end(), c.begin(), c.end(), std::back_inserter(common));
  EXPECT_GT(static_cast<double>(common.size()), 0.8 * static_cast<double>(a.size()));
}

TEST(StreamedReplay, TorusAndTerrainKeepTheirTopology) {
  {
    test::TempDir dir("streamed_torus");
    const std::vector<Vec3> points = test::torus(100000, 2.0, 0.7, 8);
    const Both b = replay_both(points, 6000, 9000, dir);
    expect_streamed(b);
    expect_same_vertex_set(b, points, 5.4);
    const Topology t = analyze_topology(b.streamed);
    test::expect_closed_oriented_manifold(t, 0);
    EXPECT_EQ(t.genus(), 1);
    EXPECT_EQ(test::count_fold_overs(b.streamed), 0u);
  }
  {
    test::TempDir dir("streamed_terrain");
    const std::vector<Vec3> points = test::terrain(80000, 4);
    const Both b = replay_both(points, 5000, 6000, dir);
    expect_streamed(b);
    expect_same_vertex_set(b, points, 2.5);
    test::expect_open_oriented_manifold(analyze_topology(b.streamed), analyze_topology(b.in_memory).boundary_loops);
    EXPECT_LE(test::count_fold_overs(b.streamed), b.reduced_folds + b.streamed.triangles.size() / 10000);
  }
}

TEST(StreamedReplay, OpenSheetsKeepTheirBoundaries) {
  test::TempDir dir("streamed_sheets");
  const std::vector<Vec3> points = test::open_cylinder(80000, 5);
  const Both b = replay_both(points, 5000, 6000, dir);
  expect_streamed(b);
  expect_same_vertex_set(b, points, 3.0);
  const Topology memory = analyze_topology(b.in_memory), streamed = analyze_topology(b.streamed);
  test::expect_open_oriented_manifold(streamed, memory.boundary_loops);
  EXPECT_EQ(streamed.genus(), memory.genus());
  EXPECT_EQ(streamed.components, memory.components);
}

TEST(StreamedReplay, InParallelCellsTheResultIsTheSameOnOneOrTwoThreads) {
  test::TempDir dir("streamed_parallel");
  const std::vector<Vec3> points = test::sphere_uniform(100000, 1.0, {}, 41);
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(points), dir.path());
  const Config config;
  const DecimationResult d = decimate(grid, dir.path(), 5000, config.decimate, config.grid, 2);
  Report report;
  const Mesh reduced = reconstruct_points(d.reduced, config, report, "reduced");
  StreamedReplayParams params;
  params.region_points = 40000;
  params.cell_splits = 256;
  params.parallel_min_splits = 0;
  std::vector<Mesh> meshes;
  for (const int threads : {1, 2}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    ReplayStats stats;
    StreamedReplayStats streamed;
    const std::string name = std::to_string(threads);
    meshes.push_back(read_staged_mesh(replay_streamed(reduced, d, grid, dir / (name + "v.bin"), dir / (name + "f.bin"),
                                                      params, &stats, &streamed)));
    EXPECT_GE(streamed.regions, 2u);
    EXPECT_GT(stats.splits_retried, 0u) << "small cells: some splits reach outside theirs";
    EXPECT_LT(stats.splits_retried, stats.splits / 2);
    EXPECT_EQ(streamed.walled_splits, 0u);
  }
  EXPECT_EQ(meshes[0].vertex_input_index, meshes[1].vertex_input_index);
  EXPECT_TRUE(meshes[0].triangles == meshes[1].triangles);
  const Topology t = analyze_topology(meshes[0]);
  test::expect_closed_oriented_manifold(t, 2);
  EXPECT_EQ(meshes[0].vertices.size(), points.size());
  EXPECT_EQ(test::count_fold_overs(meshes[0]), 0u);
}

TEST(StreamedReplay, ReducedPointsLeftOutOfTheMeshAreReplayedIntoIt) {
  test::TempDir dir("streamed_rejoin");
  const std::vector<Vec3> points = test::sphere_uniform(60000, 1.0, {}, 23);
  std::size_t left_out = 0;
  const Both b = replay_both(points, 6000, 5000, dir, [&](const Mesh& full) {
    // Every 89th reduced vertex with its triangles left out, as the filters might.
    Mesh out;
    out.origin = full.origin;
    std::vector<PointId> renumbered(full.vertices.size(), kNone);
    for (const Triangle& t : full.triangles) {
      if (t[0] % 89 == 0 || t[1] % 89 == 0 || t[2] % 89 == 0) continue;
      Triangle kept{};
      for (int k = 0; k < 3; ++k) {
        if (renumbered[t[k]] == kNone) {
          renumbered[t[k]] = static_cast<PointId>(out.vertices.size());
          out.vertices.push_back(full.vertices[t[k]]);
          out.vertex_input_index.push_back(full.vertex_input_index[t[k]]);
        }
        kept[k] = renumbered[t[k]];
      }
      out.triangles.push_back(kept);
    }
    left_out = full.vertices.size() - out.vertices.size();
    return out;
  });
  ASSERT_GT(left_out, 50u);
  EXPECT_EQ(b.streamed_stats.rejoined, left_out);
  expect_same_vertex_set(b, points, 2.0);
  const Topology t = analyze_topology(b.streamed);
  EXPECT_EQ(t.nonmanifold_edges + t.inconsistent_edges + t.duplicate_triangles, 0u);
  EXPECT_EQ(t.components, 1u);
}

TEST(StreamedReplay, StagedMeshBecomesAPlyOnTheExactInputPoints) {
  test::TempDir dir("streamed_ply");
  const std::vector<Vec3> points = test::sphere_uniform(40000, 50.0, {6.4e6, -2e5, 300}, 29);
  test::write_xyz(dir / "s.xyz", points);
  PointStream stream(dir / "s.xyz");
  const PointCloud cloud = read_points(dir / "s.xyz");
  const DiskGrid grid = DiskGrid::build(cloud, dir.path());
  const Config config;
  const DecimationResult d = decimate(grid, dir.path(), 4000, config.decimate, config.grid, 2);
  Report report;
  const Mesh reduced = reconstruct_points(d.reduced, config, report, "reduced");
  StreamedReplayParams params;
  params.region_points = 4000;
  StagedMesh staged = replay_streamed(reduced, d, grid, dir / "v.bin", dir / "f.bin", params);
  EXPECT_EQ(restore_staged_positions(staged, stream, dir.path()), points.size());
  write_staged_ply(dir / "out.ply", staged, {});
  test::expect_file_vertices_are(dir / "out.ply", points);  // bit for bit
  const Mesh written = read_mesh(dir / "out.ply");
  const Mesh in_memory = read_staged_mesh(staged);
  EXPECT_EQ(written.triangles, in_memory.triangles);
  test::expect_closed_oriented_manifold(analyze_topology(written), 2);
}

TEST(StreamedReplay, TheFileJobStreamsAPlyAndATilesetThroughEveryInputPoint) {
  test::TempDir dir("streamed_job");
  const std::vector<Vec3> points = test::sphere_uniform(60000, 50.0, {6.4e6, -2e5, 300}, 37);
  test::write_xyz(dir / "s.xyz", points);
  Config config;
  config.grid.memory_budget = std::uint64_t{16} << 20;  // decimated to about 16k, regions of 32k points
  config.decimate.stream_replay = DecimateParams::Streaming::always;
  Report report;
  reconstruct_file(dir / "s.xyz", dir / "s.ply", config, report);
  EXPECT_GE(report.count("replay", "regions", 0), 2.0);
  EXPECT_EQ(report.count("replay", "missing_leaves", -1), 0.0);
  test::expect_file_vertices_are(dir / "s.ply", points);  // the exact stage, bit for bit
  test::expect_closed_oriented_manifold(analyze_topology(read_mesh(dir / "s.ply")), 2);
  EXPECT_EQ(test::dir_entries(dir.path()), (std::vector<std::string>{"s.ply", "s.xyz"})) << "no staged file left";

  // A .drc as a tileset, streamed from the staged mesh: the tiles join into the same surface.
  config.output.tiles = true;
  config.output.tile_max_faces = 20000;
  Report tiled;
  reconstruct_file(dir / "s.xyz", dir / "s.drc", config, tiled);
  EXPECT_GE(tiled.count("write", "tiles", 0), 6.0);
  const Mesh tiles = read_mesh(dir / "s");
  EXPECT_EQ(tiles.vertices.size(), points.size());
  test::expect_closed_oriented_manifold(analyze_topology(tiles), 2);
}

TEST(StreamedReplay, AStagedTilesetGivesEveryVertexAGridPointOfItsOwn) {
  test::TempDir dir("streamed_bits");
  StagedMeshWriter writer(dir / "v.bin", dir / "f.bin");
  // A unit square, a fifth vertex 1e-6 from a corner (14 bits, a step of 2^-14, would join
  // them; 22 bits do not) and a sixth 1e-9 from the second corner (no grid of 22 bits, a
  // step of 2^-22 = 2.4e-7, separates them: it moves to a free neighbouring grid point).
  const std::vector<Vec3> points{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1e-6, 0, 1e-6}, {1 + 1e-9, 1e-9, 0}};
  for (const Vec3& p : points) writer.vertex({p.x, p.y, p.z, kNoInputIndex});
  for (const StagedFace& f : std::vector<StagedFace>{{{0, 1, 2}}, {{0, 2, 3}}, {{4, 1, 0}}, {{5, 2, 1}}}) writer.face(f);
  const StagedMesh staged = writer.finish();
  OutputParams params;
  params.draco_position_bits = 14;
  const TilesetStats stats = write_staged_tileset(dir / "tiles", staged, params);
  EXPECT_EQ(stats.position_step, std::ldexp(1.0, -22)) << "raised from the 2^-14 of 14 bits to 22";
  EXPECT_EQ(stats.moved_vertices, 1u);
  const Mesh read = read_tileset(dir / "tiles");
  ASSERT_EQ(read.vertices.size(), points.size()) << "no two vertices joined";
  ASSERT_EQ(read.triangles.size(), 4u);
  for (const Vec3& p : points) {
    double nearest = 1e9;
    for (const Vec3& v : read.vertices) nearest = std::min(nearest, norm(read.origin + v - p));
    EXPECT_LE(nearest, (std::sqrt(3.0) + 0.5 * std::sqrt(3.0)) * stats.position_step) << "moved by at most a step";
  }
  EXPECT_EQ(test::dir_entries(dir / "tiles"), (std::vector<std::string>{"tiles", "tileset.json"})) << "no sort run left";
}

TEST(StreamedReplay, ATileSpanningTheWholeMeshOnTheFinestGridDecodesEveryVertexWithinAStep) {
  // A jittered 300 x 300 height field as one tile on the finest grid (two vertices 1e-9
  // apart force it): Draco's float quantization must stay exact over the tile's whole span
  // (at 23 bits, 8.6% of such a tile's vertices came back a step off).
  test::TempDir dir("finest_grid");
  StagedMeshWriter writer(dir / "v.bin", dir / "f.bin");
  constexpr std::uint32_t n = 300;
  std::vector<Vec3> points;
  for (std::uint32_t i = 0; i < n; ++i)
    for (std::uint32_t j = 0; j < n; ++j)
      points.push_back({i + 0.37 * std::sin(7.0 * j + i), j + 0.41 * std::cos(3.0 * i + j), std::sin(0.1 * i) * 5});
  points[1] = points[0] + Vec3{1e-9, 0, 0};
  for (const Vec3& p : points) writer.vertex({p.x, p.y, p.z, kNoInputIndex});
  for (std::uint32_t i = 0; i + 1 < n; ++i)
    for (std::uint32_t j = 0; j + 1 < n; ++j) {
      const std::uint32_t a = i * n + j, b = a + n;
      writer.face({{a, b, a + 1}});
      writer.face({{a + 1, b, b + 1}});
    }
  const StagedMesh staged = writer.finish();
  OutputParams params;
  params.tile_max_faces = 1u << 20;  // one tile
  const TilesetStats stats = write_staged_tileset(dir / "tiles", staged, params);
  ASSERT_EQ(stats.tiles, 1u);
  const Mesh read = read_tileset(dir / "tiles");
  ASSERT_EQ(read.vertices.size(), points.size());
  std::vector<Vec3> decoded;
  for (const Vec3& v : read.vertices) decoded.push_back(read.origin + v);
  const auto less = [](const Vec3& a, const Vec3& b) { return std::tie(a.x, a.y, a.z) < std::tie(b.x, b.y, b.z); };
  std::sort(decoded.begin(), decoded.end(), less);
  std::size_t off = 0;
  for (const Vec3& p : points) {  // its decoded vertex: the nearest in x order within a step
    const auto from = std::lower_bound(decoded.begin(), decoded.end(), p - Vec3{stats.position_step, 0, 0}, less);
    double best = 1e9;
    for (auto it = from; it != decoded.end() && it->x <= p.x + stats.position_step; ++it) best = std::min(best, norm(*it - p));
    off += best > 0.87 * stats.position_step;  // sqrt(3) / 2 steps: quantization rounds each axis
  }
  EXPECT_EQ(off, 0u) << "every point has a decoded vertex within the quantization (the moved one: its twin)";
}

}  // namespace
}  // namespace crust
