// Internal to the pipeline: the preprocessing stage over the configured steps.
#pragma once

#include <filesystem>
#include <optional>

#include "crust/grid/disk_grid.hpp"
#include "crust/pipeline/config.hpp"
#include "crust/util/report.hpp"

namespace crust {

/// Runs the steps of config.preprocess.order on `grid`, each into its own directory under
/// `workdir`: the last new grid, or nullopt when every step was off or left every point as it
/// is. Throws crust::Error (config) on an unknown step name.
std::optional<DiskGrid> preprocess(const DiskGrid& grid, const std::filesystem::path& workdir, const Config& config,
                                   int threads, Report& report);

}  // namespace crust
