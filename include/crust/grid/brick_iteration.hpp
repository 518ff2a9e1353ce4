// Streaming a stage over the grid brick by brick, in parallel, within the memory budget:
// the budget is shared among the bricks in flight, each of which may use `bytes_per_point`
// for every point of the brick and of its halo.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "crust/grid/disk_grid.hpp"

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

/// Runs `work(brick)` for every brick of grid.bricks(plan.max_points), plan.concurrency at
/// once, in chunks of 4 bricks per worker, and hands each chunk's results in brick order to
/// `consume` on the calling thread: a stage's output then does not depend on thread timing,
/// and at most one chunk of results is held.
template <class Result>
void for_each_brick_in_order(const DiskGrid& grid, const BrickPlan& plan,
                             const std::function<Result(const GridBrick&)>& work,
                             const std::function<void(std::span<Result>)>& consume) {
  const std::vector<GridBrick> bricks = grid.bricks(plan.max_points);
  const std::size_t chunk = static_cast<std::size_t>(std::max(1, plan.concurrency)) * 4;
  tbb::task_arena arena(std::max(1, plan.concurrency));
  std::vector<Result> results;
  for (std::size_t c0 = 0; c0 < bricks.size(); c0 += chunk) {
    const std::size_t c1 = std::min(bricks.size(), c0 + chunk);
    results.assign(c1 - c0, Result{});
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(c0, c1, 1),
          [&](const tbb::blocked_range<std::size_t>& range) {
            for (std::size_t b = range.begin(); b != range.end(); ++b) results[b - c0] = work(bricks[b]);
          },
          tbb::simple_partitioner());
    });
    consume(results);
  }
}

}  // namespace crust
