// Internal: the grid's cell size and the points per cell at that size (pass 2 of the build).
#pragma once

#include <cstdint>
#include <vector>

#include "crust/grid/disk_grid.hpp"
#include "grid/cell_table.hpp"
#include "grid/grid_layout.hpp"

namespace crust::grid {

/// Private bytes per occupied cell while building: the count map (node, bucket) and the
/// sorted code list, plus the directory's two trees.
inline constexpr std::uint64_t kBuildBytesPerCell = 96;

/// The occupied cells of one cell size: Morton code -> cell number, and points per cell number.
struct CellCounts {
  Layout layout;
  CellTable table;
  std::vector<std::uint64_t> count;
};

/// The cell codes of a batch's points (in parallel).
void cell_codes(const PointBatch& batch, const Layout& layout, const Vec3& origin, std::vector<std::uint64_t>& codes);

/// Counts the points of every cell of `cell`'s layout in one pass over the source.
CellCounts count_cells(const DiskGrid::Scan& scan, const Bounds& bounds, const Vec3& origin, double cell);

/// The mean points per non-empty cell of `layout`, measured on a quarter of the points
/// (picked by a hash of their input index) and scaled to all of them.
double sampled_mean(const DiskGrid::Scan& scan, const Layout& layout, const Vec3& origin);

/// The cells of the build: `params.cell_size`, the thesis rule (`points_per_cell` 0), or the
/// size whose measured mean occupancy is `points_per_cell` (raised when the cells of that
/// many would take more than an eighth of the budget), with the counts of the size chosen.
/// Occupancy is first measured on a quarter of the points of inputs above 8M points, then
/// on all of them at the size it settles on, a pass that gives the counts too.
CellCounts choose_cells(const DiskGrid::Scan& scan, const Bounds& bounds, std::uint64_t n, const Vec3& origin,
                        const GridParams& params);

}  // namespace crust::grid
