#include "crust/grid/brick_iteration.hpp"

#include <algorithm>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

namespace crust {

BrickPlan plan_bricks(std::uint64_t budget, std::size_t bytes_per_point, int threads) {
  BrickPlan plan;
  plan.concurrency = threads > 0 ? threads : tbb::info::default_concurrency();
  // Half of each share for the brick, half for its halo.
  const std::uint64_t share = budget / static_cast<std::uint64_t>(plan.concurrency) / 2;
  plan.max_points =
      static_cast<std::size_t>(std::max<std::uint64_t>(1, share / std::max<std::size_t>(bytes_per_point, 1)));
  return plan;
}

std::size_t for_each_brick(const DiskGrid& grid, const BrickPlan& plan, int halo_width,
                           const std::function<void(const BrickView&)>& work) {
  const std::vector<GridBrick> bricks = grid.bricks(plan.max_points);
  tbb::task_arena arena(std::max(1, plan.concurrency));
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, bricks.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t b = range.begin(); b != range.end(); ++b) {
            const std::vector<std::size_t> halo =
                halo_width > 0 ? grid.halo(bricks[b], halo_width) : std::vector<std::size_t>{};
            work(BrickView{bricks[b], b, halo});
          }
        },
        tbb::simple_partitioner());
  });
  return bricks.size();
}

}  // namespace crust
