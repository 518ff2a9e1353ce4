#include "preprocess/transform_grid.hpp"

#include <algorithm>
#include <system_error>
#include <vector>


#include "crust/grid/brick_iteration.hpp"
#include "crust/util/error.hpp"
#include "crust/util/memory.hpp"
#include "grid/level_file.hpp"
#include "io/positioned_file.hpp"

namespace crust::neighbourhood {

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
    std::uint64_t written = 0;
    for_each_brick_in_order<std::vector<grid::LevelPoint>>(
        grid, plan,
        [&](const GridBrick& b) {
          std::vector<grid::LevelPoint> kept;
          for (std::size_t r = b.first; r < b.last; ++r) {
            if (const std::optional<Vec3> p = step(r)) kept.push_back({p->x, p->y, p->z, grid.record(r).index});
          }
          return kept;
        },
        [&](std::span<std::vector<grid::LevelPoint>> outputs) {
          for (const auto& o : outputs) {
            out.write_at(o.data(), o.size() * sizeof(grid::LevelPoint), written * sizeof(grid::LevelPoint));
            written += o.size();
          }
        });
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

}  // namespace crust::neighbourhood
