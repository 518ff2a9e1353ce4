// Parameters of the disk-backed 3D grid (thesis 7.1) and of the memory budget.
#pragma once

#include <cstddef>
#include <cstdint>

namespace crust {

struct GridParams {
  /// Thesis 7.1: cell size = longest bbox side / (cbrt(N) / density); d = 2 is its compromise.
  /// Used when points_per_cell is 0.
  double density = 2.0;
  /// When > 0 (the default): the cell size is chosen so that non-empty cells hold about this
  /// many points (counting passes over the input, usually two), and `density` is ignored. The
  /// thesis's rule gives cells of N^(1/3) points on a surface (324 at 20M points), so that
  /// every k-nearest query gets slower as the input grows; 32 keeps the query rate flat
  /// (docs/BENCHMARKS.md).
  std::size_t points_per_cell = 32;
  /// Above this many points, points_per_cell's candidate sizes are measured on a quarter of
  /// the points (a hash of their file index picks them), then every point is counted once at
  /// the size found.
  std::uint64_t sample_above = 8'000'000;
  /// Bound on the process's private (anonymous) memory in bytes: buffers, the cell
  /// directory, per-brick working sets. 0 = half of the physical memory (see
  /// resolve_memory_budget in memory.hpp). Pages of mapped files are not counted.
  std::uint64_t memory_budget = 0;
  /// When > 0 (set by stages, not a config key): this cell size, overriding both rules.
  double cell_size = 0;
};

}  // namespace crust
