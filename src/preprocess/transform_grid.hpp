// Internal: a pass over a grid that moves or drops every point, brick by brick in parallel
// within the memory budget, writing the kept points (in brick order: the same output on
// every run) into a new grid.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>

#include "crust/grid/disk_grid.hpp"

namespace crust::neighbourhood {

/// `step(r)`: the new absolute position of record r, or nullopt to drop it; called
/// concurrently. `bytes_per_point`: what a step needs per point of a brick in flight.
DiskGrid transform_grid(const DiskGrid& grid, const std::filesystem::path& dir, const GridParams& params,
                        int threads, std::size_t bytes_per_point,
                        const std::function<std::optional<Vec3>(std::size_t r)>& step);

/// Calls `visit(r)` for every record, brick by brick in parallel (no output).
void visit_grid(const DiskGrid& grid, const GridParams& params, int threads, std::size_t bytes_per_point,
                const std::function<void(std::size_t r)>& visit);

}  // namespace crust::neighbourhood
