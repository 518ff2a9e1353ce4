// The streamed replay in parts (issue 19: what K MPI ranks do at once, here one part after
// another in one process) against the streamed replay in one run: the same vertex set (every
// original point exactly once), the same topology, the triangles the same away from the
// parts' borders; the border replay splits what the parts left.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <iterator>
#include <vector>

#include "crust/decimate/decimation.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/io/staged_mesh.hpp"
#include "crust/mesh/inspect.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/replay/streamed_replay.hpp"
#include "replay/border_replay.hpp"
#include "support/open_surfaces.hpp"
#include "support/reconstruction_checks.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

struct Replays {
  Mesh whole;                 // replay_streamed
  std::vector<Mesh> parts;    // replay_streamed_in_parts, per part count
  std::vector<StreamedReplayStats> streaming;
  std::vector<ReplayStats> stats;
  std::size_t reduced_folds = 0;
};

/// Decimates `points` to `target`, reconstructs, and replays streamed in regions of
/// `region_points` points, once whole and once in each of `part_counts` parts.
Replays replay(const std::vector<Vec3>& points, std::size_t target, std::uint64_t region_points,
               const std::vector<std::uint32_t>& part_counts, const test::TempDir& dir) {
  Replays out;
  const DiskGrid grid = DiskGrid::build(test::to_point_cloud(points), dir.path());
  const Config config;
  const DecimationResult d = decimate(grid, dir.path(), target, config.decimate, config.grid, 2);
  Report report;
  const Mesh reduced = reconstruct_points(d.reduced, config, report, "reduced");
  out.reduced_folds = test::count_fold_overs(reduced);
  StreamedReplayParams params;
  params.region_points = region_points;
  params.cell_splits = 512;  // an iteration's splits in parallel cells, as at millions of points
  params.parallel_min_splits = 1024;
  out.whole = read_staged_mesh(replay_streamed(reduced, d, grid, dir / "v.bin", dir / "f.bin", params));
  for (const std::uint32_t k : part_counts) {
    out.stats.emplace_back();
    out.streaming.emplace_back();
    out.parts.push_back(read_staged_mesh(replay_streamed_in_parts(reduced, d, grid, dir / "pv.bin", dir / "pf.bin", k,
                                                                  params, &out.stats.back(), &out.streaming.back())));
  }
  return out;
}

/// Every input point exactly one vertex, at its position (float32 of the grid).
void expect_every_point_once(const Mesh& m, const std::vector<Vec3>& points, double extent) {
  std::vector<std::uint64_t> got = m.vertex_input_index, all(points.size());
  std::sort(got.begin(), got.end());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  EXPECT_EQ(got, all);
  double worst = 0;
  for (std::size_t v = 0; v < m.vertices.size(); ++v)
    worst = std::max(worst, norm(m.vertices[v] - points[m.vertex_input_index[v]]));
  EXPECT_LT(worst, 1e-6 * extent);
}

/// The share of a's triangles (by input indices) that b has too.
double shared_triangles(const Mesh& a, const Mesh& b) {
  const auto keys = [](const Mesh& m) {
    std::vector<std::array<std::uint64_t, 3>> k;
    for (const Triangle& t : m.triangles) {
      std::array<std::uint64_t, 3> x{m.vertex_input_index[t[0]], m.vertex_input_index[t[1]], m.vertex_input_index[t[2]]};
      std::rotate(x.begin(), std::min_element(x.begin(), x.end()), x.end());
      k.push_back(x);
    }
    std::sort(k.begin(), k.end());
    return k;
  };
  const auto ka = keys(a), kb = keys(b);
  std::vector<std::array<std::uint64_t, 3>> common;
  std::set_intersection(ka.begin(), ka.end(), kb.begin(), kb.end(), std::back_inserter(common));
  return static_cast<double>(common.size()) / static_cast<double>(std::max<std::size_t>(1, ka.size()));
}

TEST(ReplayParts, SphereInTwoToFourPartsHasTheVertexSetAndTopologyOfOneRun) {
  test::TempDir dir("parts_sphere");
  const std::vector<Vec3> points = test::sphere_uniform(150000, 1.0, {}, 31);
  const Replays r = replay(points, 8000, 12000, {2, 3, 4}, dir);
  const Topology whole = analyze_topology(r.whole);
  for (std::size_t i = 0; i < r.parts.size(); ++i) {
    SCOPED_TRACE(testing::Message() << r.streaming[i].parts << " parts");
    const Mesh& m = r.parts[i];
    EXPECT_EQ(r.streaming[i].parts, i + 2);
    expect_every_point_once(m, points, 2.0);
    EXPECT_EQ(r.stats[i].missing_leaves, 0u);
    EXPECT_EQ(r.streaming[i].walled_splits, 0u);
    EXPECT_GT(r.streaming[i].deferred_splits, 0u);  // the border replay had work
    const Topology t = analyze_topology(m);
    test::expect_closed_oriented_manifold(t, 2);
    EXPECT_EQ(t.genus(), whole.genus());
    EXPECT_EQ(m.triangles.size(), r.whole.triangles.size());
    EXPECT_EQ(test::count_fold_overs(m), 0u);
    EXPECT_LT(test::worst_centroid_distance(m, [](const Vec3& p) { return test::distance_to_sphere(p, {}, 1.0); }), 2e-3);
    EXPECT_GT(shared_triangles(r.whole, m), 0.95);  // 0.99 measured
  }
}

TEST(ReplayParts, TorusAndTerrainKeepTheirTopologyInParts) {
  {
    test::TempDir dir("parts_torus");
    const std::vector<Vec3> points = test::torus(100000, 2.0, 0.7, 8);
    const Replays r = replay(points, 6000, 9000, {3}, dir);
    expect_every_point_once(r.parts[0], points, 5.4);
    const Topology t = analyze_topology(r.parts[0]);
    test::expect_closed_oriented_manifold(t, 0);
    EXPECT_EQ(t.genus(), 1);
    EXPECT_EQ(test::count_fold_overs(r.parts[0]), 0u);
  }
  {
    test::TempDir dir("parts_terrain");
    const std::vector<Vec3> points = test::terrain(80000, 4);
    const Replays r = replay(points, 5000, 6000, {4}, dir);
    expect_every_point_once(r.parts[0], points, 2.5);
    test::expect_open_oriented_manifold(analyze_topology(r.parts[0]), analyze_topology(r.whole).boundary_loops);
    EXPECT_LE(test::count_fold_overs(r.parts[0]), r.reduced_folds + r.parts[0].triangles.size() / 10000);
  }
}

TEST(ReplayParts, OnePartIsTheWholeRunAndPartsAreDeterministic) {
  test::TempDir dir("parts_same");
  const std::vector<Vec3> points = test::sphere_uniform(40000, 1.0, {}, 5);
  const Replays r = replay(points, 3000, 5000, {1, 3, 3}, dir);
  EXPECT_EQ(r.parts[0].triangles, r.whole.triangles);
  EXPECT_EQ(r.parts[0].vertex_input_index, r.whole.vertex_input_index);
  EXPECT_EQ(r.parts[1].triangles, r.parts[2].triangles);
  EXPECT_EQ(r.parts[1].vertex_input_index, r.parts[2].vertex_input_index);
  EXPECT_NE(r.parts[1].triangles, r.whole.triangles);  // three parts: the borders differ
}

TEST(ReplayParts, PartsAreRunsOfRegionsOfAboutEqualWeight) {
  // 10 regions of one vertex each, weights 1..10 (55 in all).
  std::vector<GraphNode> nodes;
  replay::CornerMesh m;
  std::vector<std::uint32_t> starts;
  for (std::uint32_t u = 0; u < 10; ++u) {
    nodes.push_back({0, 0, 0, u + 1});
    m.node.push_back(replay::CompactNodeId{u});
    starts.push_back(u);
  }
  starts.push_back(10);
  m.nodes = nodes.data();
  const std::vector<std::uint32_t> two = replay::part_cuts(m, starts, 2);
  EXPECT_EQ(two, (std::vector<std::uint32_t>{0, 7, 10}));  // 1+..+7 = 28 and 8+9+10 = 27
  const std::vector<std::uint32_t> three = replay::part_cuts(m, starts, 3);
  EXPECT_EQ(three, (std::vector<std::uint32_t>{0, 6, 8, 10}));  // 21, 15 and 19: by the middles of the regions
  // More parts than regions: some parts are empty, every region in one part.
  const std::vector<std::uint32_t> many = replay::part_cuts(m, starts, 16);
  ASSERT_EQ(many.size(), 17u);
  EXPECT_EQ(many.front(), 0u);
  EXPECT_EQ(many.back(), 10u);
  EXPECT_TRUE(std::is_sorted(many.begin(), many.end()));
}

}  // namespace
}  // namespace crust
