#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <utility>
#include <vector>

#include "crust/grid/disk_grid.hpp"
#include "crust/util/error.hpp"
#include "crust/util/morton.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

const Vec3 kOffset{6e6, -3e5, 100};

PointCloud random_cloud(std::size_t n, unsigned seed, double flat_z = -1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-50, 50);
  PointCloud c;
  for (std::size_t i = 0; i < n; ++i) {
    const double z = flat_z >= 0 ? flat_z : u(rng) * 0.5;
    c.positions.push_back(kOffset + Vec3{u(rng), u(rng) * 0.7, z});
    c.input_index.push_back(i);
  }
  return c;
}

std::vector<std::size_t> brute_knn(const DiskGrid& g, const Vec3& q, std::size_t k) {
  std::vector<std::pair<double, std::size_t>> d;
  for (std::size_t i = 0; i < g.size(); ++i) {
    d.emplace_back(squared_norm(g.record(i).position() - q), i);
  }
  std::sort(d.begin(), d.end());
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < std::min(k, d.size()); ++i) out.push_back(d[i].second);
  return out;
}

TEST(DiskGrid, RecordsMatchInputAndCells) {
  test::TempDir dir("disk_grid");
  const PointCloud cloud = random_cloud(20000, 1);
  GridParams thesis;
  thesis.points_per_cell = 0;  // the thesis's rule
  const DiskGrid g = DiskGrid::build(cloud, dir.path(), thesis);
  ASSERT_EQ(g.size(), cloud.positions.size());
  EXPECT_TRUE(std::filesystem::exists(dir / "points.bin"));
  EXPECT_TRUE(std::filesystem::exists(dir / "cells.vdb"));
  EXPECT_EQ(std::filesystem::file_size(dir / "points.bin"), g.size() * sizeof(GridRecord));
  // thesis 7.1: longest side / (cbrt(N) / 2)
  EXPECT_NEAR(g.cell_size(), 100.0 / (std::cbrt(20000.0) / 2), 0.5);
  std::vector<int> seen(g.size(), 0);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const GridRecord& r = g.record(i);
    ASSERT_LT(r.index, g.size());
    ++seen[r.index];
    EXPECT_EQ(g.position(r), cloud.positions[r.index]);  // exactly as given
  }
  EXPECT_TRUE(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
  // Cells: bounds, file order along the Morton curve, and they cover all records.
  const auto d = g.dims();
  std::vector<std::pair<std::uint64_t, std::size_t>> order;  // code, first record
  std::size_t total = 0, cells = 0;
  const Vec3 lo = g.min_corner() - g.origin();
  const double tol = 1e-9 * 100;  // the rounding of the cell corners
  for (int i = 0; i < d[0]; ++i)
    for (int j = 0; j < d[1]; ++j)
      for (int k = 0; k < d[2]; ++k) {
        const auto cell = g.cell(i, j, k);
        if (cell.empty()) continue;
        ++cells;
        total += cell.size();
        order.emplace_back(morton_code(i, j, k),
                           static_cast<std::size_t>(cell.data() - g.records().data()));
        for (const GridRecord& r : cell) {
          const Vec3 p = r.position() - g.origin();
          const int c[3] = {i, j, k};
          for (int a = 0; a < 3; ++a) {
            EXPECT_GE(p[a], lo[a] + c[a] * g.cell_size() - tol);
            EXPECT_LE(p[a], lo[a] + (c[a] + 1) * g.cell_size() + tol);
          }
        }
      }
  EXPECT_EQ(total, g.size());
  EXPECT_EQ(cells, g.cell_count());
  std::sort(order.begin(), order.end());
  for (std::size_t c = 1; c < order.size(); ++c) EXPECT_LT(order[c - 1].second, order[c].second);
  EXPECT_TRUE(g.cell(-1, 0, 0).empty());
  EXPECT_TRUE(g.cell(d[0], 0, 0).empty());
}

TEST(DiskGrid, KnnMatchesBruteForce) {
  test::TempDir dir("disk_grid_knn");
  const DiskGrid g = DiskGrid::build(random_cloud(20000, 2), dir.path(), {});
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-80, 80);  // also outside the bounding box
  for (int t = 0; t < 200; ++t) {
    const Vec3 q = kOffset + Vec3{u(rng), u(rng), u(rng) * 0.5};
    for (std::size_t k : {1, 8, 30}) ASSERT_EQ(g.knn(q, k), brute_knn(g, q, k)) << t << " " << k;
  }
  EXPECT_EQ(g.knn(kOffset + Vec3{1e4, -1e4, 1e4}, 5), brute_knn(g, kOffset + Vec3{1e4, -1e4, 1e4}, 5));
  EXPECT_TRUE(g.knn(kOffset, 0).empty());
}

TEST(DiskGrid, RadiusSearchMatchesBruteForce) {
  test::TempDir dir("disk_grid_radius");
  const DiskGrid g = DiskGrid::build(random_cloud(20000, 3), dir.path(), {});
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-60, 60);
  for (int t = 0; t < 50; ++t) {
    const Vec3 q = kOffset + Vec3{u(rng), u(rng), u(rng) * 0.5};
    const double r = 1.0 + t * 0.1;
    std::vector<std::pair<double, std::size_t>> d;
    for (std::size_t i = 0; i < g.size(); ++i) {
      const double d2 = squared_norm(g.position(g.record(i)) - q);
      if (d2 <= r * r) d.emplace_back(d2, i);
    }
    std::sort(d.begin(), d.end());
    const auto got = g.radius_search(q, r);
    ASSERT_EQ(got.size(), d.size()) << t;
    std::vector<std::size_t> a(got), b;
    for (const auto& e : d) b.push_back(e.second);
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    EXPECT_EQ(a, b);
  }
}

TEST(DiskGrid, PointsPerCellMode) {
  test::TempDir dir("disk_grid_ppc");
  GridParams params;
  params.points_per_cell = 16;
  const DiskGrid g = DiskGrid::build(random_cloud(20000, 4), dir.path(), params);
  const double mean = double(g.size()) / double(g.cell_count());
  EXPECT_GT(mean, 16 * 0.7);
  EXPECT_LT(mean, 16 * 1.3);
}

TEST(DiskGrid, IdenticalAndFlatClouds) {
  test::TempDir dir("disk_grid_degenerate");
  PointCloud same;
  for (int i = 0; i < 100; ++i) same.positions.push_back(kOffset);
  const DiskGrid g = DiskGrid::build(same, dir.path(), {});
  EXPECT_EQ(g.size(), 100u);
  EXPECT_EQ(g.cell_count(), 1u);
  EXPECT_EQ(g.knn(kOffset, 10).size(), 10u);
  EXPECT_EQ(g.radius_search(kOffset + Vec3{1, 0, 0}, 0.5).size(), 0u);
  EXPECT_EQ(g.radius_search(kOffset, 0.0).size(), 100u);

  test::TempDir dir2("disk_grid_flat");
  DiskGrid flat = DiskGrid::build(random_cloud(5000, 5, 3.0), dir2.path(), {});
  EXPECT_EQ(flat.dims()[2], 1);
  const DiskGrid moved = std::move(flat);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-60, 60);
  for (int t = 0; t < 50; ++t) {
    const Vec3 q = kOffset + Vec3{u(rng), u(rng), u(rng)};
    ASSERT_EQ(moved.knn(q, 8), brute_knn(moved, q, 8));
  }
}

TEST(DiskGrid, PointsBeyondFloatRangeOfTheCentreAreAnInputErrorNamingThem) {
  test::TempDir dir("disk_grid_overflow");
  PointCloud cloud = random_cloud(1000, 7);
  cloud.positions[400] = {1e300, 0, 0};  // the centre is now near 5e299: every point is too far
  cloud.positions[700] = {0, -2e299, 5};
  try {
    (void)DiskGrid::build(cloud, dir.path(), {}, "scan.xyz");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.kind(), Error::Kind::input) << message;
    for (const char* part : {"scan.xyz: ", "1000 of 1000 points", "float32 range", "bounding-box centre",
                             "the first is point 0", "1e+300 in magnitude, is point 400's"})
      EXPECT_NE(message.find(part), std::string::npos) << part << " missing: " << message;
  }
  EXPECT_TRUE(std::filesystem::is_empty(dir.path())) << "nothing is written before the check";
}

TEST(DiskGrid, DistinctPointsFarApartStayDistinctAndExact) {
  // float32 records relative to the bounding-box centre merged 1,737 of 10,000 points of two
  // unit spheres 1e6 apart (steps of 0.03 at 5e5 from the centre)
  test::TempDir dir("disk_grid_far");
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  PointCloud cloud;
  for (int i = 0; i < 10000; ++i) {
    Vec3 v{normal(rng), normal(rng), normal(rng)};
    v = v / norm(v) + Vec3{i < 5000 ? 0.0 : 1e6, 0, i < 5000 ? 0.0 : 1e6};
    cloud.positions.push_back(v);
  }
  cloud.positions.push_back(cloud.positions[0] + Vec3{1e-12, 0, 0});  // distinct by one part in 1e12
  const DiskGrid g = DiskGrid::build(cloud, dir.path(), {});
  ASSERT_EQ(g.size(), cloud.positions.size());
  std::vector<Vec3> seen;
  for (const GridRecord& r : g.records()) {
    EXPECT_EQ(g.position(r), cloud.positions[r.index]);
    seen.push_back(r.position());
  }
  std::sort(seen.begin(), seen.end(), [](const Vec3& a, const Vec3& b) {
    return a.x != b.x ? a.x < b.x : a.y != b.y ? a.y < b.y : a.z < b.z;
  });
  EXPECT_EQ(std::unique(seen.begin(), seen.end()), seen.end()) << "no two records share a position";
  // the nearest neighbour of the planted point is the point it was planted beside
  const std::vector<std::size_t> nn = g.knn(cloud.positions[10000], 2);
  ASSERT_EQ(nn.size(), 2u);
  EXPECT_EQ(g.record(nn[0]).index, 10000u);
  EXPECT_EQ(g.record(nn[1]).index, 0u);
}

TEST(DiskGrid, AnExtentTooSmallForSquaredDistancesIsAnInputError) {
  // a sphere of radius 1e-310 (denormal coordinates) made an empty mesh, exit 0
  test::TempDir dir("disk_grid_tiny");
  PointCloud cloud = random_cloud(100, 12);
  for (Vec3& p : cloud.positions) p = p * 1e-312;
  try {
    (void)DiskGrid::build(cloud, dir.path(), {}, "tiny.xyz");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(e.kind(), Error::Kind::input) << message;
    for (const char* part : {"tiny.xyz: ", "the points span only ", "less than 1e-30", "scale the coordinates"})
      EXPECT_NE(message.find(part), std::string::npos) << part << " missing: " << message;
  }
  for (Vec3& p : cloud.positions) p = p * 1e282;  // 1e-30 of the original 100: small, but fine
  std::filesystem::create_directory(dir / "fine");
  EXPECT_EQ(DiskGrid::build(cloud, dir / "fine", {}).size(), 100u);
}

TEST(DiskGrid, BadWorkdirThrowsNamingIt) {
  test::TempDir dir("disk_grid_bad");
  const auto missing = dir / "missing";
  try {
    (void)DiskGrid::build(random_cloud(10, 6), missing, {});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos);
  }
  const auto file = dir / "a_file";
  std::ofstream(file) << "x";
  EXPECT_THROW((void)DiskGrid::build(random_cloud(10, 6), file, {}), Error);
}

}  // namespace
}  // namespace crust

#include "support/cli.hpp"
#include "support/surfaces.hpp"
#include "support/test_data.hpp"

namespace crust {
namespace {

TEST(CliGrid, BuildsTheGridFilesAndReportsTheCells) {
  test::TempDir dir("cligrid");
  test::write_xyz(dir / "s.xyz", test::sphere_uniform(5000, 1.0, {}, 2));
  const auto r = test::run_cli({"grid", (dir / "s.xyz").string(), "--workdir", (dir / "work").string(), "--report",
                                (dir / "g.json").string(), "--set", "grid.points_per_cell=8"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(test::dir_entries(dir / "work"), (std::vector<std::string>{"cells.vdb", "crust.lock", "points.bin"}));
  EXPECT_EQ(std::filesystem::file_size(dir / "work/points.bin"), 5000u * sizeof(GridRecord));
  const std::string report = test::read_text(dir / "g.json");
  EXPECT_NE(report.find("\"name\": \"grid\""), std::string::npos) << report;
  EXPECT_NE(report.find("\"cells\": "), std::string::npos) << report;
  const auto bad = test::run_cli({"grid", (dir / "s.xyz").string(), "--workdir", (dir / "w2").string(), "--set",
                                  "grid.density=0"});
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("grid.density"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace crust
