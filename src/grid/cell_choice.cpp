// The grid's cells: the size chosen by measured occupancy, and the points per cell.
#include "grid/cell_choice.hpp"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "crust/util/memory.hpp"

namespace crust::grid {

namespace {

/// The cells of an occupancy target take at most this share of the memory budget (the
/// target grows for inputs whose cells would take more: 52 points per cell for 100M points
/// in 2 GiB).
constexpr double kCellBudgetShare = 1.0 / 8;
/// Inputs above this many points measure the occupancy of candidate sizes on a sample.
constexpr std::uint64_t kSampledAbove = 8'000'000;
/// The sample: the points whose hashed input index has its top two bits clear (a quarter).
constexpr int kSampleShift = 62;
constexpr double kSampleFraction = 0.25;
constexpr int kMaxPasses = 8;  // clusters far apart: the first cells hold whole clusters
constexpr double kTolerance = 0.15;

bool in_sample(std::uint64_t input_index) {
  return ((input_index + 1) * 0x9E3779B97F4A7C15ULL) >> kSampleShift == 0;
}

}  // namespace

void cell_codes(const PointBatch& batch, const Layout& layout, const Vec3& origin, std::vector<std::uint64_t>& codes) {
  codes.resize(batch.positions.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, codes.size(), 4096), [&](const auto& range) {
    for (std::size_t i = range.begin(); i < range.end(); ++i) codes[i] = layout.code(relative(batch.positions[i], origin));
  });
}

double sampled_mean(const DiskGrid::Scan& scan, const Layout& l, const Vec3& origin) {
  CellTable occupied;
  std::uint64_t sampled = 0;
  std::vector<std::uint64_t> codes;
  scan([&](const PointBatch& batch) {
    codes.clear();
    for (std::size_t i = 0; i < batch.positions.size(); ++i)
      if (in_sample(batch.input_index[i])) codes.push_back(l.code(relative(batch.positions[i], origin)));
    occupied.insert_all(codes);
    sampled += codes.size();
  });
  const std::vector<std::uint64_t> count = occupied.counts();  // sampled points by cell number
  if (count.empty()) return 0;
  // Cells the sample missed (they hold few points: the surface only grazes them), by Chao's
  // bias-corrected estimate from the cells sampled once and twice.
  double once = 0, twice = 0;
  for (const std::uint64_t c : count) once += c == 1, twice += c == 2;
  const double cells = static_cast<double>(count.size()) + once * (once - 1) / (2 * (twice + 1));
  return static_cast<double>(sampled) / kSampleFraction / cells;
}

CellCounts count_cells(const DiskGrid::Scan& scan, const Bounds& bounds, const Vec3& origin, double cell) {
  CellCounts c{make_layout(bounds, origin, cell), {}, {}};
  std::vector<std::uint64_t> codes;
  scan([&](const PointBatch& batch) {
    cell_codes(batch, c.layout, origin, codes);
    c.table.insert_all(codes);
  });
  c.count = c.table.counts();
  return c;
}

CellCounts choose_cells(const DiskGrid::Scan& scan, const Bounds& bounds, std::uint64_t n, const Vec3& origin,
                        const GridParams& params) {
  const Vec3 size = bounds.max - bounds.min;
  const double extent = std::fmax(size.x, std::fmax(size.y, size.z));
  const double points = static_cast<double>(n);
  if (!(extent > 0)) return count_cells(scan, bounds, origin, 1.0);
  if (params.cell_size > 0) return count_cells(scan, bounds, origin, params.cell_size);
  if (params.points_per_cell == 0) {
    const double d = params.density > 0 ? params.density : GridParams{}.density;
    return count_cells(scan, bounds, origin, extent / (std::cbrt(points) / d));
  }
  // Target occupancy: the cell size from the measured mean of non-empty cells. The mean grows
  // as a power of the cell size: 2 on a surface (cells cut it in patches of the cell's area),
  // 3 in a volume; it starts at 2 and is then measured between the last two passes.
  const double budget = static_cast<double>(resolve_memory_budget(params.memory_budget));
  const double target = std::fmax(static_cast<double>(params.points_per_cell),
                                  points * static_cast<double>(kBuildBytesPerCell) / (kCellBudgetShare * budget));
  double cell = extent / std::cbrt(std::fmax(points / target, 1.0));
  double exponent = 2, last_cell = 0, last_mean = 0;
  bool sampled = n > kSampledAbove;
  CellCounts counted;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    const Layout l = make_layout(bounds, origin, cell);
    double mean = 0;
    if (sampled) {
      mean = sampled_mean(scan, l, origin);
    } else {
      counted = count_cells(scan, bounds, origin, cell);
      mean = points / static_cast<double>(counted.table.size());
    }
    spdlog::debug("grid: cell size {:.6g}: {:.1f} points per cell{} (target {:.1f})", l.cell, mean,
                  sampled ? " on a quarter of the points" : "", target);
    if (std::fabs(mean / target - 1) < kTolerance) {
      if (!sampled) return counted;
      sampled = false;  // settled on the sample: count every point at this size
      continue;
    }
    if (last_cell > 0 && mean != last_mean && l.cell != last_cell)
      exponent = std::clamp(std::log(mean / last_mean) / std::log(l.cell / last_cell), 1.0, 3.0);
    last_cell = l.cell;
    last_mean = mean;
    cell = l.cell * std::pow(target / mean, 1 / exponent);
  }
  return count_cells(scan, bounds, origin, cell);
}

}  // namespace crust::grid
