// Internal: the grid's cell size and the points per cell at that size (pass 2 of the build).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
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

/// The outputs hold positions relative to the bounding-box centre as float32: points beyond
/// that range are an input error naming `source`, how many they are, the first, and the point
/// with the largest coordinate (usually a stray point that stretched the bounding box). One
/// pass over `scan` when the bounds do not fit.
void check_float_range(const DiskGrid::Scan& scan, const Bounds& bounds, std::uint64_t count, const Vec3& origin,
                       const std::string& source);

/// The smallest extent (longest side of the bounding box) the reconstruction can work with:
/// below it the squared distances of the normals and filters underflow (a sphere of radius
/// 1e-310 gave an empty mesh) and float32 outputs cannot tell the points apart.
inline constexpr double kMinExtent = 1e-30;
/// An input error naming `source` when more than one distinct point spans less than kMinExtent.
void check_extent(const Bounds& bounds, std::uint64_t count, const std::string& source);

/// The cell codes of a batch's points (in parallel).
void cell_codes(const PointBatch& batch, const Layout& layout, const Vec3& origin, std::vector<std::uint64_t>& codes);

/// Counts the points of every cell of `cell`'s layout in one pass over the source.
CellCounts count_cells(const DiskGrid::Scan& scan, const Bounds& bounds, const Vec3& origin, double cell);

/// What a candidate cell size gives: the points counted, the non-empty cells, and those of
/// them holding one and two of the counted points.
struct CellCensus {
  std::uint64_t points = 0, cells = 0, once = 0, twice = 0;
};
/// The census of `layout`'s cells over every point or, with `sample`, over the occupancy
/// sample (a quarter of the points, picked by a hash of their file index): one process's
/// points, or an MPI job's over its ranks.
using CellCensusFn = std::function<CellCensus(const Layout& layout, bool sample)>;

/// The cells of `layout` holding points of the occupancy sample, with their sampled counts.
CellCounts sampled_cells(const DiskGrid::Scan& scan, const Layout& layout, const Vec3& origin);

/// The census of the counted points per cell.
CellCensus census_of(const std::vector<std::uint64_t>& count);

/// The mean points per non-empty cell of a sample's census, scaled to all points: the cells
/// the sample missed (they hold few points: the surface only grazes them) added by Chao's
/// bias-corrected estimate from the cells sampled once and twice.
double sampled_mean(const CellCensus& sample);

/// The cell size choose_cells settles on for `n` points in `bounds`, its censuses taken by
/// `census` (the size to give make_layout).
double choose_cell_size(const CellCensusFn& census, const Bounds& bounds, std::uint64_t n, const Vec3& origin,
                        const GridParams& params);

/// The cells of the build: `params.cell_size`, the thesis rule (`points_per_cell` 0), or the
/// size whose measured mean occupancy is `points_per_cell` (raised when the cells of that
/// many would take more than an eighth of the budget), with the counts of the size chosen.
/// Occupancy is first measured on a quarter of the points of inputs above 8M points, then
/// on all of them at the size it settles on, a pass that gives the counts too.
CellCounts choose_cells(const DiskGrid::Scan& scan, const Bounds& bounds, std::uint64_t n, const Vec3& origin,
                        const GridParams& params);

}  // namespace crust::grid
