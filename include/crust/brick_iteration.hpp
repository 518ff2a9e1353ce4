// Streaming a stage over the grid brick by brick, in parallel, within the memory budget:
// the budget is shared among the bricks in flight, each of which may use `bytes_per_point`
// for every point of the brick and of its halo.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>

#include "crust/disk_grid.hpp"

namespace crust {

struct BrickPlan {
  std::size_t max_points = 1;  // records per brick (a single cell may hold more)
  int concurrency = 1;         // bricks in flight
};

/// The plan for a stage using `bytes_per_point` per point of a brick and its halo, with
/// `threads` workers (0 = all) and `budget` bytes of private memory for the working sets.
BrickPlan plan_bricks(std::uint64_t budget, std::size_t bytes_per_point, int threads = 0);

struct BrickView {
  const GridBrick& brick;
  std::size_t index;                // of the brick, in Morton order
  std::span<const std::size_t> halo;  // records around it (DiskGrid::halo)
};

/// Calls `work` for every brick of `grid.bricks(plan.max_points)`, at most plan.concurrency
/// at once (TBB), each with its halo of `halo_width` cells (none for 0). Returns the number
/// of bricks. Exceptions from `work` propagate (the first one).
std::size_t for_each_brick(const DiskGrid& grid, const BrickPlan& plan, int halo_width,
                           const std::function<void(const BrickView&)>& work);

}  // namespace crust
