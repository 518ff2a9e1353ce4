// Point preprocessing on the disk-backed grid (thesis 7.2 and the outlier removal users
// expect): each step streams over the grid brick by brick in parallel (TBB, within the
// memory budget) and writes its points to a new grid in the work directory; records keep
// their file index, so the final stage can translate the mesh back onto the raw scan.
#pragma once

#include <filesystem>
#include <optional>

#include "crust/preprocess/preprocess_params.hpp"
#include "crust/grid/grid_params.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/util/report.hpp"

namespace crust {

/// Statistical outliers (mean distance to the k nearest neighbours above the global mean by
/// more than std_ratio standard deviations) or radius outliers (fewer than min_neighbours
/// within the radius) removed. Stage "outliers". Returns the new grid.
DiskGrid remove_outliers(const DiskGrid& grid, const std::filesystem::path& dir, const OutlierParams& params,
                         const GridParams& grid_params, int threads, Report& report);

/// Local outliers (methods local and automatic): a point whose mean distance to its k nearest
/// neighbours is above local_ratio times the median of theirs. Stage "outliers". nullopt when
/// every point is kept (no new grid is written).
std::optional<DiskGrid> remove_local_outliers(const DiskGrid& grid, const std::filesystem::path& dir,
                                              const OutlierParams& params, const GridParams& grid_params, int threads,
                                              Report& report);

/// Laplace (7.2.1, eq. 16: each point to the centroid of itself and its k nearest
/// neighbours) or normal denoising (7.2.2: onto the tangent plane through the centroid of the
/// k nearest neighbours, along the smallest-eigenvalue direction of their covariance, eq.
/// 17); neighbours found afresh in every iteration. Stage "denoise". Returns the new grid.
DiskGrid denoise(const DiskGrid& grid, const std::filesystem::path& workdir, const DenoiseParams& params,
                 const GridParams& grid_params, int threads, Report& report);

/// The automatic denoising (the default): stage "analyse" measures the noise on a sample
/// (noise_analysis.hpp); a clean input is left as it is (nullopt: no point moved); a noisy one
/// is jet-denoised (each point onto the quadric of its k nearest neighbours, points whose own
/// fit is clean staying), iteration after iteration until the median residual is below
/// target_residual (at most `iterations`, 0 = 4). Stage "denoise" then. Every decision is logged.
std::optional<DiskGrid> auto_denoise(const DiskGrid& grid, const std::filesystem::path& workdir,
                                     const DenoiseParams& params, const GridParams& grid_params, int threads,
                                     Report& report);

}  // namespace crust
