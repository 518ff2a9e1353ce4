// The grid built from a stream, reopened from its work directory, split into bricks with
// halos, iterated within a memory budget; far-apart clusters.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "crust/grid/brick_iteration.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/util/error.hpp"
#include "crust/io/point_stream.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

/// Points on a sphere and a smaller blob, some far from the origin.
PointCloud clustered_cloud(std::size_t n, unsigned seed, const Vec3& offset = {1e5, -2e4, 30}) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g(0, 1);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    Vec3 d{g(rng), g(rng), g(rng)};
    d = d / norm(d);
    const Vec3 p = i % 4 == 0 ? Vec3{40, 0, 0} + d * 2.0 : d * 20.0;
    c.positions.push_back(offset + p);
  }
  return c;
}

void write_xyz(const std::filesystem::path& path, const std::vector<Vec3>& pts) {
  std::ofstream out(path);
  out.precision(17);
  for (const Vec3& p : pts) out << p.x << ' ' << p.y << ' ' << p.z << '\n';
}

TEST(GridStream, BuildFromAStreamEqualsBuildFromMemory) {
  test::TempDir dir("grid_stream");
  PointCloud cloud = clustered_cloud(30000, 1);
  cloud.positions[5] = {NAN, 0, 0};  // dropped: later records keep their file index
  write_xyz(dir / "c.xyz", cloud.positions);
  std::filesystem::create_directories(dir / "a");
  std::filesystem::create_directories(dir / "b");
  PointStream stream(dir / "c.xyz");
  const DiskGrid a = DiskGrid::build(stream, dir / "a");
  PointCloud finite;
  for (std::size_t i = 0; i < cloud.positions.size(); ++i) {
    if (i == 5) continue;
    finite.positions.push_back(cloud.positions[i]);
    finite.input_index.push_back(i);
  }
  const DiskGrid b = DiskGrid::build(finite, dir / "b");
  ASSERT_EQ(a.size(), cloud.positions.size() - 1);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.cell_size(), b.cell_size());
  EXPECT_EQ(a.dims(), b.dims());
  std::vector<int> seen(cloud.positions.size(), 0);
  for (std::size_t i = 0; i < a.size(); ++i) {
    const GridRecord& ra = a.record(i);
    const GridRecord& rb = b.record(i);
    ASSERT_EQ(ra.index, rb.index);
    ASSERT_EQ(ra.x, rb.x);
    ASSERT_EQ(ra.y, rb.y);
    ASSERT_EQ(ra.z, rb.z);
    ++seen[ra.index];
    EXPECT_EQ(a.position(ra), cloud.positions[ra.index]);
  }
  EXPECT_EQ(seen[5], 0);
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 1), static_cast<long>(a.size()));
}

TEST(GridStream, OpenRestoresASavedGrid) {
  test::TempDir dir("grid_open");
  const PointCloud cloud = clustered_cloud(20000, 2);
  std::vector<std::vector<std::size_t>> before;
  std::size_t size = 0;
  double cell = 0;
  {
    const DiskGrid g = DiskGrid::build(cloud, dir.path());
    size = g.size();
    cell = g.cell_size();
    for (std::size_t q = 0; q < 50; ++q) before.push_back(g.knn(cloud.positions[q * 97], 12));
  }
  const DiskGrid g = DiskGrid::open(dir.path());
  ASSERT_EQ(g.size(), size);
  EXPECT_EQ(g.cell_size(), cell);
  for (std::size_t q = 0; q < 50; ++q) EXPECT_EQ(g.knn(cloud.positions[q * 97], 12), before[q]);
  std::size_t total = 0;
  const auto d = g.dims();
  for (const GridBrick& b : g.bricks(g.size())) total += b.size();
  EXPECT_EQ(total, size);
  EXPECT_GT(g.cell_count(), 0u);
  EXPECT_EQ(g.cell(d[0], 0, 0).size(), 0u);
}

TEST(GridStream, OpenNamesMissingAndMismatchedFiles) {
  test::TempDir dir("grid_open_bad");
  try {
    (void)DiskGrid::open(dir.path());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::input);
    EXPECT_NE(std::string(e.what()).find("cells.vdb"), std::string::npos) << e.what();
  }
  { (void)DiskGrid::build(clustered_cloud(1000, 3), dir.path()); }
  std::filesystem::resize_file(dir / "points.bin", 24 * 999);
  try {
    (void)DiskGrid::open(dir.path());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("points.bin"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("1000 records"), std::string::npos) << e.what();
  }
}

TEST(GridBricks, BricksPartitionTheRecordsAndContainTheirCells) {
  test::TempDir dir("grid_bricks");
  const DiskGrid g = DiskGrid::build(clustered_cloud(40000, 4), dir.path());
  const Vec3 lo = g.min_corner() - g.origin();
  for (const std::size_t max : {std::size_t{200}, std::size_t{3000}, g.size()}) {
    const std::vector<GridBrick> bricks = g.bricks(max);
    std::size_t next = 0;
    for (const GridBrick& b : bricks) {
      ASSERT_EQ(b.first, next) << "bricks are consecutive, in file order";
      ASSERT_GT(b.size(), 0u);
      next = b.last;
      const bool single_cell = b.hi[0] - b.lo[0] == 1 && b.hi[1] - b.lo[1] == 1 && b.hi[2] - b.lo[2] == 1;
      EXPECT_TRUE(b.size() <= max || single_cell);
      for (std::size_t r = b.first; r < b.last; ++r) {
        const Vec3 p = g.record(r).position() - g.origin();
        for (int a = 0; a < 3; ++a) {
          const int c = std::clamp(static_cast<int>(std::floor((p[a] - lo[a]) / g.cell_size())), 0, g.dims()[a] - 1);
          ASSERT_GE(c, b.lo[a]);
          ASSERT_LT(c, b.hi[a]);
        }
      }
    }
    EXPECT_EQ(next, g.size());
    if (max == 200) {
      EXPECT_GT(bricks.size(), 40000u / 200 / 2);
    }
    if (max == g.size()) {
      EXPECT_EQ(bricks.size(), 1u);
    }
  }
}

TEST(GridBricks, HaloHoldsExactlyTheRecordsOfTheSurroundingCells) {
  test::TempDir dir("grid_halo");
  const DiskGrid g = DiskGrid::build(clustered_cloud(20000, 5), dir.path());
  const Vec3 lo = g.min_corner() - g.origin();
  const std::vector<GridBrick> bricks = g.bricks(500);
  ASSERT_GT(bricks.size(), 10u);
  for (const std::size_t bi : {std::size_t{0}, bricks.size() / 3, bricks.size() / 2, bricks.size() - 1}) {
    const GridBrick& b = bricks[bi];
    for (const int width : {1, 2}) {
      std::vector<std::size_t> expected;
      for (std::size_t r = 0; r < g.size(); ++r) {
        const Vec3 p = g.record(r).position() - g.origin();
        bool near = true, inside = true;
        for (int a = 0; a < 3; ++a) {
          const int c = std::clamp(static_cast<int>(std::floor((p[a] - lo[a]) / g.cell_size())), 0, g.dims()[a] - 1);
          near = near && c >= b.lo[a] - width && c < b.hi[a] + width;
          inside = inside && c >= b.lo[a] && c < b.hi[a];
        }
        if (near && !inside) expected.push_back(r);
      }
      EXPECT_EQ(g.halo(b, width), expected) << "brick " << bi << " width " << width;
    }
  }
}

/// Per record: the index of its 10th nearest neighbour and the distance, computed brick by brick.
std::vector<std::pair<std::size_t, double>> knn_by_bricks(const DiskGrid& g, const BrickPlan& plan,
                                                          std::size_t& bricks, std::vector<int>& visits) {
  std::vector<std::pair<std::size_t, double>> out(g.size());
  visits.assign(g.size(), 0);
  std::mutex m;
  bricks = for_each_brick(g, plan, 1, [&](const BrickView& v) {
    for (std::size_t r = v.brick.first; r < v.brick.last; ++r) {
      const Vec3 q = g.position(g.record(r));
      const auto nn = g.knn(q, 10);
      out[r] = {nn.back(), norm(g.position(g.record(nn.back())) - q)};
      ++visits[r];  // each record belongs to one brick only: no race
    }
    const std::lock_guard lock(m);
    for (const std::size_t h : v.halo) EXPECT_TRUE(h < v.brick.first || h >= v.brick.last);
  });
  return out;
}

TEST(GridBricks, ATinyBudgetMakesManyBricksAndChangesNoResult) {
  test::TempDir dir("grid_budget");
  const DiskGrid g = DiskGrid::build(clustered_cloud(30000, 6), dir.path());
  const BrickPlan roomy = plan_bricks(std::uint64_t{1} << 30, 240, 2);
  const BrickPlan tiny = plan_bricks(64 << 10, 240, 2);
  EXPECT_GE(roomy.max_points, g.size());
  EXPECT_LT(tiny.max_points, 100u);
  std::size_t roomy_bricks = 0, tiny_bricks = 0;
  std::vector<int> roomy_visits, tiny_visits;
  const auto a = knn_by_bricks(g, roomy, roomy_bricks, roomy_visits);
  const auto b = knn_by_bricks(g, tiny, tiny_bricks, tiny_visits);
  EXPECT_EQ(roomy_bricks, 1u);
  EXPECT_GT(tiny_bricks, 100u);
  EXPECT_EQ(a, b);
  EXPECT_TRUE(std::all_of(tiny_visits.begin(), tiny_visits.end(), [](int v) { return v == 1; }));
  EXPECT_TRUE(std::all_of(roomy_visits.begin(), roomy_visits.end(), [](int v) { return v == 1; }));
}

TEST(GridBricks, ExceptionsInABrickPropagate) {
  test::TempDir dir("grid_throw");
  const DiskGrid g = DiskGrid::build(clustered_cloud(5000, 7), dir.path());
  EXPECT_THROW(for_each_brick(g, plan_bricks(64 << 10, 240, 2), 0,
                              [&](const BrickView& v) {
                                if (v.index == 3) throw geometry_error("brick 3");
                              }),
               Error);
}

TEST(GridBudget, TooSmallABudgetForTheDirectoryIsAClearError) {
  test::TempDir dir("grid_small_budget");
  GridParams p;
  p.points_per_cell = 0;  // the thesis's rule with many cells (an occupancy target would grow to fit)
  p.density = 0.05;
  p.memory_budget = 4096;
  try {
    (void)DiskGrid::build(clustered_cloud(20000, 8), dir.path(), p);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::resource);
    const std::string msg = e.what();
    EXPECT_NE(msg.find(dir.path().string()), std::string::npos) << msg;
    EXPECT_NE(msg.find("grid.memory_budget"), std::string::npos) << msg;
  }
}

TEST(GridClusters, TwoClustersAMillionUnitsApart) {
  test::TempDir dir("grid_far");
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-50, 50);
  PointCloud c;
  for (std::size_t i = 0; i < 20000; ++i) {
    const Vec3 base = i % 2 ? Vec3{1e6, 1e6, -1e6} : Vec3{0, 0, 0};
    c.positions.push_back(base + Vec3{u(rng), u(rng), u(rng) * 0.1});
  }
  for (const std::size_t per_cell : {std::size_t{0}, std::size_t{16}}) {
    GridParams p;
    p.points_per_cell = per_cell;
    const DiskGrid g = DiskGrid::build(c, dir.path(), p);
    EXPECT_LT(g.directory_bytes(), std::uint64_t{64} << 20) << "empty space costs nothing";
    for (std::size_t q = 0; q < 40; ++q) {
      const Vec3 query = c.positions[q * 401];
      const auto nn = g.knn(query, 8);
      std::vector<std::pair<double, std::size_t>> brute;  // the same arithmetic as the grid's
      for (std::size_t r = 0; r < g.size(); ++r) brute.emplace_back(squared_norm(g.record(r).position() - query), r);
      std::partial_sort(brute.begin(), brute.begin() + 8, brute.end());
      for (std::size_t k = 0; k < 8; ++k) EXPECT_EQ(nn[k], brute[k].second) << "query " << q << " k " << k;
      // the neighbours come from the query's own cluster
      for (const std::size_t r : nn) EXPECT_LT(norm(g.position(g.record(r)) - query), 20.0);
    }
    if (per_cell > 0) {
      EXPECT_GT(g.cell_count(), 20000u / 16 / 4);
    }
  }
}

}  // namespace
}  // namespace crust
