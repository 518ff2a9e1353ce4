// Points decimation of large data (thesis 7.3) recording the merge graph (12.1): every
// iteration finds the exact nearest neighbour of every point through the grid, brick by
// brick in parallel, and merges each mutually nearest pair into one point at the centroid
// weighted by the original points each stands for; unpaired points carry over. Each level's
// points are a new disk-backed grid, so memory stays within the budget for any input size.
#pragma once

#include <cstdint>
#include <filesystem>

#include "crust/decimate/decimate_params.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/util/report.hpp"
#include "crust/util/types.hpp"

namespace crust {

struct DecimationResult {
  /// The reduced points: absolute positions; input_index holds each one's merge graph node.
  PointCloud reduced;
  std::uint64_t leaves = 0;  // = grid.size(); leaf id r is grid record r
  std::size_t iterations = 0;
  std::filesystem::path merges, nodes;  // merges.bin, nodes.bin in the work directory
};

/// Decimates the points of `grid` (built in `workdir`) until at most `target` remain, or
/// params.max_iterations have run. Level grids go to `workdir`/level-*, removed as soon as the
/// next level exists. Adds the stage "decimate" to `report`.
DecimationResult decimate(const DiskGrid& grid, const std::filesystem::path& workdir, std::uint64_t target,
                          const DecimateParams& params, const GridParams& grid_params, int threads,
                          Report& report);

}  // namespace crust
