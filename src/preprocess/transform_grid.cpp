#include "preprocess/transform_grid.hpp"

#include <algorithm>
#include <system_error>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "crust/brick_iteration.hpp"
#include "crust/error.hpp"
#include "crust/memory.hpp"
#include "grid/level_file.hpp"
#include "io/positioned_file.hpp"

namespace crust::pre {

namespace fs = std::filesystem;

DiskGrid transform_grid(const DiskGrid& grid, const fs::path& dir, const GridParams& params, int threads,
                        std::size_t bytes_per_point, const std::function<std::optional<Vec3>(std::size_t)>& step) {
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir, ec);
  if (ec) throw resource_error(dir.string() + ": cannot create a preprocessing directory (" + ec.message() + ")");
  const fs::path level_file = dir / "level.tmp";
  {
    io::PositionedFile out(level_file);
    const BrickPlan plan = plan_bricks(resolve_memory_budget(params.memory_budget) / 4, bytes_per_point + 32, threads);
    const std::vector<GridBrick> bricks = grid.bricks(plan.max_points);
    const std::size_t chunk = static_cast<std::size_t>(plan.concurrency) * 4;
    std::vector<std::vector<grid::LevelPoint>> outputs;
    tbb::task_arena arena(plan.concurrency);
    std::uint64_t written = 0;
    for (std::size_t c0 = 0; c0 < bricks.size(); c0 += chunk) {
      const std::size_t c1 = std::min(bricks.size(), c0 + chunk);
      outputs.assign(c1 - c0, {});
      arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(c0, c1, 1), [&](const auto& range) {
          for (std::size_t b = range.begin(); b != range.end(); ++b) {
            auto& o = outputs[b - c0];
            for (std::size_t r = bricks[b].first; r < bricks[b].last; ++r) {
              if (const std::optional<Vec3> p = step(r)) o.push_back({p->x, p->y, p->z, grid.record(r).index});
            }
          }
        }, tbb::simple_partitioner());
      });
      for (const auto& o : outputs) {
        out.write_at(o.data(), o.size() * sizeof(grid::LevelPoint), written * sizeof(grid::LevelPoint));
        written += o.size();
      }
    }
    out.close();
  }
  GridParams same = params;
  same.cell_size = grid.cell_size();  // the same cells: the points barely move
  DiskGrid next = [&] {
    const io::MappedFile points(level_file);
    return DiskGrid::build(grid::level_scan(points), dir, same);
  }();
  fs::remove(level_file, ec);
  return next;
}

void visit_grid(const DiskGrid& grid, const GridParams& params, int threads, std::size_t bytes_per_point,
                const std::function<void(std::size_t)>& visit) {
  const BrickPlan plan = plan_bricks(resolve_memory_budget(params.memory_budget) / 4, bytes_per_point, threads);
  for_each_brick(grid, plan, 0, [&](const BrickView& view) {
    for (std::size_t r = view.brick.first; r < view.brick.last; ++r) visit(r);
  });
}

}  // namespace crust::pre
