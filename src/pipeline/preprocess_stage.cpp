// The preprocessing stage: the steps of preprocess.order, each by its configured method
// (outlier removal and denoising, thesis 7.2, and the automatic methods).
#include "pipeline/preprocess_stage.hpp"

#include <string>

#include "crust/preprocess/preprocess.hpp"
#include "crust/util/error.hpp"

namespace crust {

namespace {

/// One preprocessing step on `from`, into `dir`: the new grid, or nullopt when the step is
/// off or (automatic) leaves every point as it is.
std::optional<DiskGrid> preprocess_step(const std::string& name, const DiskGrid& from, const std::filesystem::path& dir,
                                        const Config& config, int threads, Report& report) {
  if (name == "outliers") {
    switch (config.outliers.method) {
      case OutlierMethod::none: return std::nullopt;
      case OutlierMethod::local:
      case OutlierMethod::automatic: return remove_local_outliers(from, dir, config.outliers, config.grid, threads, report);
      default: return remove_outliers(from, dir, config.outliers, config.grid, threads, report);
    }
  }
  switch (config.denoise.method) {
    case DenoiseMethod::none: return std::nullopt;
    case DenoiseMethod::automatic: return auto_denoise(from, dir, config.denoise, config.grid, threads, report);
    default: return denoise(from, dir, config.denoise, config.grid, threads, report);
  }
}

}  // namespace

std::optional<DiskGrid> preprocess(const DiskGrid& grid, const std::filesystem::path& workdir, const Config& config,
                                   int threads, Report& report) {
  std::optional<DiskGrid> current;
  int step = 0;
  for (const std::string& name : config.preprocess.order) {
    if (name != "outliers" && name != "denoise") {
      throw config_error("preprocess.order: unknown step '" + name + "' (the steps are \"outliers\" and \"denoise\")");
    }
    std::optional<DiskGrid> next = preprocess_step(name, current ? *current : grid,
                                                   workdir / ("pre-" + std::to_string(step++)), config, threads, report);
    if (next) {
      current.reset();  // the previous grid's mapping goes before the next is kept
      current.emplace(std::move(*next));
    }
  }
  return current;
}

}  // namespace crust
