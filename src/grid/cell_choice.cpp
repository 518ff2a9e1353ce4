// The grid's cells: the size chosen by measured occupancy, and the points per cell.
#include "grid/cell_choice.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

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

CellCounts sampled_cells(const DiskGrid::Scan& scan, const Layout& l, const Vec3& origin) {
  CellCounts c{l, {}, {}};
  std::vector<std::uint64_t> codes;
  scan([&](const PointBatch& batch) {
    codes.clear();
    for (std::size_t i = 0; i < batch.positions.size(); ++i)
      if (in_sample(batch.input_index[i])) codes.push_back(l.code(relative(batch.positions[i], origin)));
    c.table.insert_all(codes);
  });
  c.count = c.table.counts();
  return c;
}

CellCensus census_of(const std::vector<std::uint64_t>& count) {
  CellCensus c;
  c.cells = count.size();
  for (const std::uint64_t n : count) c.points += n, c.once += n == 1, c.twice += n == 2;
  return c;
}

double sampled_mean(const CellCensus& c) {
  if (c.cells == 0) return 0;
  const auto once = static_cast<double>(c.once), twice = static_cast<double>(c.twice);
  const double cells = static_cast<double>(c.cells) + once * (once - 1) / (2 * (twice + 1));
  return static_cast<double>(c.points) / kSampleFraction / cells;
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

double choose_cell_size(const CellCensusFn& census, const Bounds& bounds, std::uint64_t n, const Vec3& origin,
                        const GridParams& params) {
  const Vec3 size = bounds.max - bounds.min;
  const double extent = std::fmax(size.x, std::fmax(size.y, size.z));
  const double points = static_cast<double>(n);
  if (!(extent > 0)) return 1.0;
  if (params.cell_size > 0) return params.cell_size;
  if (params.points_per_cell == 0) {
    const double d = params.density > 0 ? params.density : GridParams{}.density;
    return extent / (std::cbrt(points) / d);
  }
  // Target occupancy: the cell size from the measured mean of non-empty cells. The mean grows
  // as a power of the cell size: 2 on a surface (cells cut it in patches of the cell's area),
  // 3 in a volume; it starts at 2 and is then measured between the last two passes.
  const double budget = static_cast<double>(resolve_memory_budget(params.memory_budget));
  const double target = std::fmax(static_cast<double>(params.points_per_cell),
                                  points * static_cast<double>(kBuildBytesPerCell) / (kCellBudgetShare * budget));
  double cell = extent / std::cbrt(std::fmax(points / target, 1.0));
  double exponent = 2, last_cell = 0, last_mean = 0;
  bool sampled = n > params.sample_above;
  for (int pass = 0; pass < kMaxPasses; ++pass) {
    const Layout l = make_layout(bounds, origin, cell);
    const CellCensus c = census(l, sampled);
    const double mean = sampled ? sampled_mean(c) : points / static_cast<double>(c.cells);
    spdlog::debug("grid: cell size {:.6g}: {:.1f} points per cell{} (target {:.1f})", l.cell, mean,
                  sampled ? " on a quarter of the points" : "", target);
    if (std::fabs(mean / target - 1) < kTolerance) {
      if (!sampled) return l.cell;
      sampled = false;  // settled on the sample: count every point at this size
      continue;
    }
    if (last_cell > 0 && mean != last_mean && l.cell != last_cell)
      exponent = std::clamp(std::log(mean / last_mean) / std::log(l.cell / last_cell), 1.0, 3.0);
    last_cell = l.cell;
    last_mean = mean;
    cell = l.cell * std::pow(target / mean, 1 / exponent);
  }
  return cell;
}

CellCounts choose_cells(const DiskGrid::Scan& scan, const Bounds& bounds, std::uint64_t n, const Vec3& origin,
                        const GridParams& params) {
  std::optional<CellCounts> last;  // the last full count: the one chosen when it converged
  const auto census = [&](const Layout& l, bool sample) {
    if (sample) return census_of(sampled_cells(scan, l, origin).count);
    last = count_cells(scan, bounds, origin, l.cell);
    return census_of(last->count);
  };
  const double cell = choose_cell_size(census, bounds, n, origin, params);
  if (last && last->layout.cell == make_layout(bounds, origin, cell).cell) return std::move(*last);
  return count_cells(scan, bounds, origin, cell);
}

}  // namespace crust::grid
