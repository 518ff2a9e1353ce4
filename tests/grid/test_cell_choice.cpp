// The grid's cell choice (src/grid/cell_choice.cpp): occupancy measured on a quarter of the
// points agrees with the occupancy of all of them (within 5%: without the estimate of the
// cells the sample misses it is 8% high at 23 points per cell), and the counts are exact.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <vector>

#include "grid/cell_choice.hpp"
#include "support/surfaces.hpp"

namespace crust {
namespace {

DiskGrid::Scan scan_of(const std::vector<Vec3>& points) {
  return [&points](const PointStream::Visitor& visit) {
    std::vector<std::uint64_t> index;
    for (std::size_t first = 0; first < points.size(); first += 4096) {
      const std::size_t n = std::min<std::size_t>(4096, points.size() - first);
      index.resize(n);
      for (std::size_t i = 0; i < n; ++i) index[i] = first + i;
      visit(PointBatch{std::span(points).subspan(first, n), index});
    }
  };
}

Bounds bounds_of(const std::vector<Vec3>& points) {
  Bounds b;
  for (const Vec3& p : points) b.extend(p);
  return b;
}

TEST(CellChoice, OccupancyOnAQuarterOfThePointsMatchesAllOfThem) {
  const std::vector<Vec3> torus = test::torus(400'000, 1.0, 0.3, 5);
  const Bounds b = bounds_of(torus);
  const Vec3 origin = b.centre();
  for (const double cell : {0.03, 0.06, 0.15}) {  // about 23, 92 and 620 points per cell
    const grid::CellCounts exact = grid::count_cells(scan_of(torus), b, origin, cell);
    const double mean = double(torus.size()) / double(exact.table.size());
    const double sampled = grid::sampled_mean(grid::census_of(grid::sampled_cells(scan_of(torus), exact.layout, origin).count));
    EXPECT_NEAR(sampled / mean, 1.0, 0.05) << "cell " << cell << ": exact mean " << mean;
  }
}

TEST(CellChoice, CountsAreThePointsOfEveryCell) {
  const std::vector<Vec3> sphere = test::sphere_uniform(50'000, 1.0, {3e5, -2e5, 10}, 4);
  const Bounds b = bounds_of(sphere);
  GridParams params;
  params.points_per_cell = 20;
  const grid::CellCounts c = grid::choose_cells(scan_of(sphere), b, sphere.size(), b.centre(), params);
  std::map<std::uint64_t, std::uint64_t> brute;
  for (const Vec3& p : sphere) ++brute[c.layout.code(grid::relative(p, b.centre()))];
  ASSERT_EQ(c.table.size(), brute.size());
  for (const auto& [code, n] : brute) EXPECT_EQ(c.count[c.table.find(code)], n);
  const double mean = double(sphere.size()) / double(brute.size());
  EXPECT_NEAR(mean / 20, 1.0, 0.15);  // the target, within the search's tolerance
}

}  // namespace
}  // namespace crust
