// Internal to the pipeline: the preprocessing stage over the configured steps.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "crust/decimate/decimation.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/pipeline/config.hpp"
#include "crust/pipeline/report.hpp"

namespace crust {

/// The outlier removal of `params.method` as the stage "outliers": the new grid, or nullopt
/// when the method is none or (local, automatic) every point is kept. `part`: this rank's part
/// of `grid` when a shared job's ranks built it (its first round's candidates are then found
/// over the ranks).
std::optional<DiskGrid> outlier_stage(const DiskGrid& grid, const std::filesystem::path& dir,
                                      const OutlierParams& params, const GridParams& grid_params, int threads,
                                      Report& report, const GridPart* part = nullptr);

/// The automatic denoising (the default): stage "analyse" measures the noise on a sample
/// (noise_analysis.hpp, and whether it is noisy); a clean input is left as it is (nullopt: no
/// point moved); a noisy one is jet-denoised (jet_denoise) as the stage "denoise".
std::optional<DiskGrid> auto_denoise(const DiskGrid& grid, const std::filesystem::path& workdir,
                                     const DenoiseParams& params, const GridParams& grid_params, int threads,
                                     Report& report, const GridPart* part = nullptr);

/// The denoising of `params.method` as the stage "denoise" (auto_denoise for automatic):
/// the new grid, or nullopt when the method is none or the automatic mode moves no point.
/// `part`: as outlier_stage's (the first iteration starts from the ranks' parts).
std::optional<DiskGrid> denoise_stage(const DiskGrid& grid, const std::filesystem::path& dir,
                                      const DenoiseParams& params, const GridParams& grid_params, int threads,
                                      Report& report, const GridPart* part = nullptr);

/// One step of config.preprocess.order ("outliers" or "denoise") on `from`, into `dir`: the
/// new grid, or nullopt when the step is off or (automatic) leaves every point as it is.
/// Throws crust::Error (config) on an unknown step name.
std::optional<DiskGrid> preprocess_pass(const std::string& name, const DiskGrid& from, const std::filesystem::path& dir,
                                        const Config& config, int threads, Report& report,
                                        const GridPart* part = nullptr);

/// A step of config.preprocess.order: "outliers" or "denoise", its name as a resumable step
/// ("denoise-2" for a second denoise) and the directory it writes its grid into (workdir/pre-N).
struct PreprocessPass {
  std::string step, name;
  std::filesystem::path dir;
};

/// The steps of config.preprocess.order, in order. Throws crust::Error (config) on an
/// unknown step name, before any step runs.
std::vector<PreprocessPass> preprocess_passes(const Config& config, const std::filesystem::path& workdir);

/// Runs the steps of config.preprocess.order on `grid`, each into its own directory under
/// `workdir`: the last new grid, or nullopt when every step was off or left every point as it
/// is. Throws crust::Error (config) on an unknown step name.
std::optional<DiskGrid> preprocess(const DiskGrid& grid, const std::filesystem::path& workdir, const Config& config,
                                   int threads, Report& report);

}  // namespace crust
