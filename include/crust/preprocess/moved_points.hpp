// How far the denoising moved the points: what a run that moved any says on the console and
// in its report's summary (issue 37).
#pragma once

#include <cstddef>
#include <cstdint>

#include "crust/grid/disk_grid.hpp"

namespace crust {

struct MovedPoints {
  std::size_t sampled = 0;     // records of `after` compared with their record in `before`
  double moved_fraction = 0;   // of the sampled, at another position
  double points_moved = 0;     // moved_fraction of after.size() (exact when every record was sampled)
  double median_move = 0;      // distances of the moved ones, in the points' units
  double p90_move = 0;
  double max_move = 0;
  template <class F>
  void each(F&& f) const {
    f("moved_sampled", sampled), f("moved_fraction", moved_fraction), f("points_moved", points_moved);
    f("median_move", median_move), f("p90_move", p90_move), f("max_move", max_move);
  }
};

/// Compares at most `max_samples` records of `after`, evenly spread, with the records of
/// `before` of the same index (one pass over `before`): both grids of the same points, as a
/// denoising makes them.
MovedPoints measure_moved_points(const DiskGrid& before, const DiskGrid& after, std::size_t max_samples = 100000);

}  // namespace crust
