// Parameters of the disk-backed 3D grid (thesis 7.1).
#pragma once

#include <cstddef>

namespace crust {

struct GridParams {
  /// Thesis 7.1: cell size = longest bbox side / (cbrt(N) / density); d = 2 is its compromise.
  double density = 2.0;
  /// When > 0: the cell size is chosen so that non-empty cells hold about this many points
  /// (a few counting passes over the cloud), and `density` is ignored.
  std::size_t points_per_cell = 0;
};

}  // namespace crust
