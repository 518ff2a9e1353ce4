// The merge graph file: round trip, invariants, errors; one decimation iteration against
// brute-force mutually nearest pairs.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "crust/decimate/decimation.hpp"
#include "crust/grid/brick_iteration.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/util/error.hpp"
#include "crust/decimate/merge_graph.hpp"
#include "io/positioned_file.hpp"
#include "io/mapped_file.hpp"
#include "support/cli.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

namespace fs = std::filesystem;

void write_nodes(const fs::path& path, const std::vector<std::uint32_t>& weights) {
  io::PositionedFile f(path);
  std::vector<GraphNode> nodes;
  for (const std::uint32_t w : weights) nodes.push_back({0, 0, 0, w});
  f.write_at(nodes.data(), nodes.size() * sizeof(GraphNode), 0);
  f.close();
}

TEST(MergeGraph, RoundTripInPiecesAndTheInvariants) {
  test::TempDir dir("merge_graph");
  {
    MergeGraphWriter w(dir / "merges.bin", 5);
    w.begin_iteration(0);
    w.append(std::vector<Merge>{{5, 0, 1}});
    w.append(std::vector<Merge>{{6, 3, 2}});
    w.end_iteration();
    w.begin_iteration(1);
    w.append(std::vector<Merge>{{7, 6, 4}});
    w.end_iteration();
    w.close();
  }
  const MergeGraphReader r(dir / "merges.bin");
  EXPECT_EQ(r.leaves(), 5u);
  ASSERT_EQ(r.iterations(), 2u);
  EXPECT_EQ(r.merges(0), 2u);
  const auto it0 = r.read(0);
  EXPECT_EQ(it0[1].parent, 6u);
  EXPECT_EQ(it0[1].a, 3u);
  EXPECT_EQ(it0[1].b, 2u);
  EXPECT_EQ(r.read(1)[0].b, 4u);
  write_nodes(dir / "nodes.bin", {1, 1, 1, 1, 1, 2, 2, 3});
  const MergeGraphCheck ok = check_merge_graph(dir / "merges.bin", dir / "nodes.bin");
  EXPECT_TRUE(ok.ok) << ok.problem;
  EXPECT_EQ(ok.merges, 3u);
  EXPECT_EQ(ok.roots, 2u);  // nodes 5 and 7

  write_nodes(dir / "bad_nodes.bin", {1, 1, 1, 1, 1, 2, 2, 4});
  const MergeGraphCheck weights = check_merge_graph(dir / "merges.bin", dir / "bad_nodes.bin");
  EXPECT_FALSE(weights.ok);
  EXPECT_NE(weights.problem.find("weight of node 7"), std::string::npos) << weights.problem;
}

TEST(MergeGraph, ASparseCopyHoldsTheMergesSetInItAtTheWholeGraphsPlaces) {
  // A rank's share of a graph of 3 iterations (one empty): the copy has the whole file's
  // size and iteration table, and the merges set read back as in the whole graph.
  test::TempDir dir("sparse_graph");
  const std::vector<std::vector<Merge>> iterations = {{{6, 0, 1}, {7, 2, 3}, {8, 4, 5}}, {}, {{9, 6, 7}, {10, 8, 9}}};
  {
    MergeGraphWriter w(dir / "whole.bin", 6);
    for (std::size_t i = 0; i < iterations.size(); ++i) {
      w.begin_iteration(static_cast<std::uint32_t>(i));
      w.append(iterations[i]);
      w.end_iteration();
    }
    w.close();
  }
  {
    SparseMergeGraph copy(dir / "copy.bin", 6, {3, 0, 2});
    copy.set({7, 2, 3});
    copy.set({10, 8, 9});
    EXPECT_THROW(copy.set({11, 0, 1}), Error);  // beyond the graph
    EXPECT_THROW(copy.set({5, 0, 1}), Error);   // a leaf
  }
  EXPECT_EQ(fs::file_size(dir / "copy.bin"), fs::file_size(dir / "whole.bin"));
  const MergeGraphReader whole(dir / "whole.bin"), copy(dir / "copy.bin");
  ASSERT_EQ(copy.iterations(), 3u);
  EXPECT_EQ(copy.leaves(), 6u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(copy.merges(i), whole.merges(i));
  for (const std::uint64_t node : {7u, 10u}) {
    ASSERT_TRUE(copy.merge_of(node).has_value()) << node;
    EXPECT_EQ(copy.merge_of(node)->a, whole.merge_of(node)->a) << node;
    EXPECT_EQ(copy.merge_of(node)->b, whole.merge_of(node)->b) << node;
    EXPECT_EQ(copy.iteration_of(node), whole.iteration_of(node)) << node;
  }
  EXPECT_EQ(*copy.iteration_of(10), 2u);
  EXPECT_FALSE(copy.merge_of(3).has_value());  // a leaf
}

TEST(MergeGraph, TheCheckerFindsBrokenForests) {
  test::TempDir dir("merge_graph_bad");
  const auto check = [&](std::vector<Merge> merges) {
    MergeGraphWriter w(dir / "m.bin", 4);
    w.begin_iteration(0);
    w.append(merges);
    w.end_iteration();
    w.close();
    return check_merge_graph(dir / "m.bin");
  };
  EXPECT_TRUE(check({{4, 0, 1}, {5, 2, 3}}).ok);
  EXPECT_NE(check({{4, 0, 1}, {5, 1, 3}}).problem.find("merged twice"), std::string::npos);
  EXPECT_NE(check({{4, 0, 1}, {6, 2, 3}}).problem.find("expected 5"), std::string::npos);
  EXPECT_NE(check({{4, 0, 5}}).problem.find("later child"), std::string::npos);
}

TEST(MergeGraph, ReadingNamesTheFileAndWhatIsWrong) {
  test::TempDir dir("merge_graph_errors");
  {
    MergeGraphWriter w(dir / "m.bin", 4);
    w.begin_iteration(0);
    w.append(std::vector<Merge>{{4, 0, 1}, {5, 2, 3}});
    w.end_iteration();
    w.close();
  }
  fs::copy_file(dir / "m.bin", dir / "cut.bin");
  fs::resize_file(dir / "cut.bin", fs::file_size(dir / "m.bin") - 10);
  try {
    MergeGraphReader r(dir / "cut.bin");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.bin"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("truncated"), std::string::npos) << e.what();
  }
  test::write_text(dir / "junk.bin", "not a merge graph at all, not at all");
  EXPECT_THROW(MergeGraphReader r(dir / "junk.bin"), Error);
}

/// The grid's own arithmetic: squared distances between records as knn computes them.
std::vector<std::size_t> brute_nearest(const DiskGrid& g) {
  std::vector<std::size_t> nn(g.size());
  for (std::size_t r = 0; r < g.size(); ++r) {
    const Vec3 p = g.position(g.record(r));
    std::pair<double, std::size_t> best{1e300, 0};
    for (std::size_t s = 0; s < g.size(); ++s) {
      if (s == r) continue;
      best = std::min(best, {squared_norm(g.record(s).position() - p), s});
    }
    nn[r] = best.second;
  }
  return nn;
}

TEST(Decimation, OneIterationMergesExactlyTheMutuallyNearestPairs) {
  test::TempDir dir("decimation_pairs");
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  PointCloud cloud;
  for (std::size_t i = 0; i < 3000; ++i) {
    const Vec3 c = i % 3 == 0 ? Vec3{5, 0, 0} : Vec3{0, 0, 0};
    cloud.positions.push_back(c + Vec3{g(rng), g(rng), g(rng) * 0.2});
  }
  for (std::size_t i = 0; i < 40; ++i) cloud.positions.push_back(cloud.positions[i * 7]);  // exact duplicates
  const DiskGrid grid = DiskGrid::build(cloud, dir.path());
  DecimateParams params;
  params.max_iterations = 1;
  const DecimationResult d = decimate(grid, dir.path(), grid.size() - 1, params, {}, 2);
  ASSERT_EQ(d.iterations, 1u);

  const std::vector<std::size_t> nn = brute_nearest(grid);
  std::set<std::pair<std::uint64_t, std::uint64_t>> expected, got;
  for (std::size_t r = 0; r < nn.size(); ++r)
    if (nn[nn[r]] == r && r < nn[r]) expected.insert({r, nn[r]});
  const MergeGraphReader graph(d.merges);
  for (const Merge& m : graph.read(0)) got.insert(std::minmax(m.a, m.b));
  EXPECT_EQ(got, expected);
  EXPECT_GE(expected.size(), 40u) << "the duplicates at least are mutual pairs";
  EXPECT_EQ(d.reduced.positions.size(), grid.size() - expected.size());

  // Parents sit at the centroid of their children (weights 1 here).
  const io::MappedFile nodes(d.nodes);
  const auto* node = static_cast<const GraphNode*>(nodes.data());
  for (const Merge& m : graph.read(0)) {
    const Vec3 a = grid.position(grid.record(m.a)), b = grid.position(grid.record(m.b));
    const Vec3 p = grid.origin() + Vec3{node[m.parent].x, node[m.parent].y, node[m.parent].z};
    EXPECT_LT(norm(p - (a + b) / 2), 1e-5);
    EXPECT_EQ(node[m.parent].weight, 2u);
  }
  const MergeGraphCheck check = check_merge_graph(d.merges, d.nodes);
  EXPECT_TRUE(check.ok) << check.problem;
  EXPECT_EQ(check.roots, d.reduced.positions.size());
  EXPECT_EQ(d.stats.points_after, d.reduced.positions.size());
}

TEST(Decimation, IteratesToTheTargetAndKeepsEveryPointInOneTree) {
  test::TempDir dir("decimation_target");
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  PointCloud cloud;
  for (std::size_t i = 0; i < 20000; ++i) cloud.positions.push_back({u(rng), u(rng), 0.1 * u(rng)});
  const DiskGrid grid = DiskGrid::build(cloud, dir.path());
  const DecimationResult d = decimate(grid, dir.path(), 1500, {}, {}, 2);
  EXPECT_LE(d.reduced.positions.size(), 1500u);
  EXPECT_GT(d.reduced.positions.size(), 1500u / 3) << "one iteration removes at most half";
  EXPECT_GT(d.iterations, 3u);
  const MergeGraphCheck check = check_merge_graph(d.merges, d.nodes);
  EXPECT_TRUE(check.ok) << check.problem;
  EXPECT_EQ(check.leaves, 20000u);
  EXPECT_EQ(check.roots, d.reduced.positions.size());
  // Each reduced point's node is its own, apart from its input index (its place in the list),
  // and the nodes' weights account for every original point once.
  ASSERT_EQ(d.reduced_nodes.size(), d.reduced.positions.size());
  const io::MappedFile node_map(d.nodes);
  const auto* node = static_cast<const GraphNode*>(node_map.data());
  const std::size_t node_count = node_map.size() / sizeof(GraphNode);
  std::set<NodeId> distinct;
  std::uint64_t weight = 0;
  for (std::size_t i = 0; i < d.reduced_nodes.size(); ++i) {
    EXPECT_EQ(d.reduced.input_index[i], i);
    ASSERT_LT(d.reduced_nodes[i].value, node_count);
    distinct.insert(d.reduced_nodes[i]);
    weight += node[d.reduced_nodes[i].value].weight;
  }
  EXPECT_EQ(distinct.size(), d.reduced_nodes.size());
  EXPECT_EQ(weight, 20000u);
  // The level grids are gone; the graph stays for the replay.
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir.path())) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"cells.vdb", "merges.bin", "nodes.bin", "points.bin"}));
}


/// A jittered surface beside an exact lattice (every distance tied): the decimation's cases.
PointCloud surface_and_lattice(std::size_t n) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  PointCloud cloud;
  for (std::size_t i = 0; i < n; ++i) cloud.positions.push_back({u(rng), u(rng), 0.05 * u(rng)});
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) cloud.positions.push_back({1.5 + 0.02 * i, -0.6 + 0.02 * j, 0.0});
  return cloud;
}

TEST(Decimation, TheSameForestWithAnyBricksAndThreads) {
  // A level's points come in record order whatever the bricks (decimation.cpp), and the
  // next level's cell size from an order-free sum: bricks of a few hundred points on one or
  // two threads give the graph, the nodes and the reduced points of a single brick, byte for
  // byte (the ranks of an MPI job rely on it: distributed_decimation.cpp).
  const PointCloud cloud = surface_and_lattice(16000);
  struct Run {
    std::uint64_t budget;
    int threads;
  };
  std::vector<std::string> merges, nodes, reduced;
  std::vector<std::size_t> iterations;
  for (const Run run : {Run{std::uint64_t{8} << 30, 1}, Run{std::uint64_t{1} << 20, 1}, Run{std::uint64_t{3} << 19, 2}}) {
    test::TempDir dir("decimation_bricks");
    GridParams params;
    params.memory_budget = run.budget;
    const DiskGrid grid = DiskGrid::build(cloud, dir.path(), params);
    ASSERT_GT(grid.bricks(plan_bricks(run.budget / 4, 80, run.threads).max_points).size(),
              run.budget < (std::uint64_t{1} << 30) ? 8u : 0u);
    const DecimationResult d = decimate(grid, dir.path(), 900, {}, params, run.threads);
    merges.push_back(test::read_text(d.merges));
    nodes.push_back(test::read_text(d.nodes));
    std::string points;
    for (std::size_t i = 0; i < d.reduced.positions.size(); ++i)
      points += std::to_string(d.reduced_nodes[i].value) + " " + std::to_string(d.reduced.positions[i].x) + " ";
    reduced.push_back(points);
    iterations.push_back(d.iterations);
  }
  EXPECT_GT(iterations[0], 3u);
  for (std::size_t i = 1; i < merges.size(); ++i) {
    EXPECT_EQ(iterations[i], iterations[0]) << "run " << i;
    EXPECT_TRUE(merges[i] == merges[0]) << "run " << i << ": merges.bin differs";
    EXPECT_TRUE(nodes[i] == nodes[0]) << "run " << i << ": nodes.bin differs";
    EXPECT_TRUE(reduced[i] == reduced[0]) << "run " << i << ": the reduced points differ";
  }
}

}  // namespace
}  // namespace crust
