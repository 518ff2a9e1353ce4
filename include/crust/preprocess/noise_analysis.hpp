// What the automatic preprocessing looks at before it touches any point: the noise of the
// input relative to its own spacing, measured by local 2-jet (quadric) fits on a sample.
#pragma once

#include <cstddef>

#include "crust/grid/disk_grid.hpp"

namespace crust {

struct NoiseAnalysis {
  std::size_t sampled = 0;       // points whose neighbourhood was fitted
  double median_residual = 0;    // jet residual / spacing (pre::JetFit::residual)
  double p90_residual = 0;
  double median_spacing = 0;     // mean distance to the k nearest neighbours
  template <class F>
  void each(F&& f) const {
    f("sampled", sampled), f("median_residual", median_residual), f("p90_residual", p90_residual);
    f("median_spacing", median_spacing);
  }
};

/// Fits the 2-jet of the k nearest neighbours of at most `max_samples` points, evenly spread
/// over the grid's records (Morton order: spread over space), in parallel.
NoiseAnalysis analyse_noise(const DiskGrid& grid, std::size_t k, std::size_t max_samples = 10000);

}  // namespace crust
