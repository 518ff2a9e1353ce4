// Point preprocessing on the disk-backed grid (thesis 7.2 and the outlier removal users
// expect): each step streams over the grid brick by brick in parallel (TBB, within the
// memory budget) and writes its points to a new grid in the work directory; records keep
// their file index, so the final stage can translate the mesh back onto the raw scan.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>

#include "crust/preprocess/preprocess_params.hpp"
#include "crust/grid/grid_params.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/preprocess/noise_analysis.hpp"

namespace crust {

/// What an outlier removal did (the report's stage "outliers"): the statistical method's
/// mean distance and sigma, the radius method's radius, or the local method's ratio,
/// scattered distance and rounds, then the points before, removed and kept.
struct OutlierStats {
  std::optional<double> mean_distance, sigma, radius, local_ratio, scattered_distance;
  std::optional<int> rounds;
  std::uint64_t points_before = 0, removed = 0, points = 0;
  template <class F>
  void each(F&& f) const {
    for (const auto& [name, value] : {std::pair{"mean_distance", mean_distance}, std::pair{"sigma", sigma},
                                      std::pair{"radius", radius}, std::pair{"local_ratio", local_ratio},
                                      std::pair{"scattered_distance", scattered_distance}})
      if (value) f(name, *value);
    if (rounds) f("rounds", *rounds);
    f("points_before", points_before), f("removed", removed), f("points", points);
  }
};

/// What a denoising did (the report's stage "denoise"): normal or jet, k, the iterations, and
/// for the jet method of the automatic mode the points moved and the median residual before
/// and after (relative to the spacing).
struct DenoiseStats {
  std::optional<double> method_normal;
  double method_jet = 0;
  std::uint64_t k = 0;
  int iterations = 0;
  std::optional<double> moves, median_residual_before, median_residual_after;
  std::uint64_t points = 0;
  template <class F>
  void each(F&& f) const {
    if (method_normal) f("method_normal", *method_normal);
    f("method_jet", method_jet), f("k", k), f("iterations", iterations);
    for (const auto& [name, value] : {std::pair{"moves", moves}, std::pair{"median_residual_before", median_residual_before},
                                      std::pair{"median_residual_after", median_residual_after}})
      if (value) f(name, *value);
    f("points", points);
  }
};

/// Statistical outliers (mean distance to the k nearest neighbours above the global mean by
/// more than std_ratio standard deviations) or radius outliers (fewer than min_neighbours
/// within the radius) removed; with methods local and automatic, remove_local_outliers. Returns
/// the new grid; `stats`, when given, receives what it did.
DiskGrid remove_outliers(const DiskGrid& grid, const std::filesystem::path& dir, const OutlierParams& params,
                         const GridParams& grid_params, int threads, OutlierStats* stats = nullptr);

/// Who finds the candidates of a round of local outliers on `grid`: the records whose bound
/// of the mean distance to their k nearest from their own cell (no grid query) is above
/// `floor`, in record order. nullopt, or an empty finder: this process bounds every cell. In
/// an MPI job the ranks bound the cells of their parts of the input grid.
using CandidateFinder =
    std::function<std::optional<std::vector<std::size_t>>(const DiskGrid& grid, std::size_t k, double floor)>;

/// Local outliers (methods local and automatic): a point whose mean distance to its k nearest
/// neighbours is above local_ratio times the median of theirs. nullopt when every point is kept
/// (no new grid is written).
std::optional<DiskGrid> remove_local_outliers(const DiskGrid& grid, const std::filesystem::path& dir,
                                              const OutlierParams& params, const GridParams& grid_params, int threads,
                                              OutlierStats* stats = nullptr, const CandidateFinder& find = {});

/// One iteration of a denoising: `step(g, r)` is record r of grid g's new position (it reads
/// r's k + 1 nearest records of g and nothing else, so any grid holding those answers the
/// same; nullopt would drop the point).
struct GridPass {
  std::size_t k = 0;
  std::function<std::optional<Vec3>(const DiskGrid& g, std::size_t r)> step;
  NoiseRegions regions;  // automatic: where points may move (sent to the ranks with the pass)
};

/// The iteration of denoise.method: Laplace, normal, jet, or automatic's jet step (a point
/// in a noisy region of `regions` whose own fit is not clean, residual above target_residual,
/// moves: jet_denoise's).
GridPass denoise_pass(const DenoiseParams& params, const NoiseRegions& regions = {});

/// Who runs a pass over `from` into a new grid in `dir` with the cells of `from`, counting
/// in `moved` the points whose position changed. Empty: this process, brick by brick.
using PassRunner =
    std::function<DiskGrid(const DiskGrid& from, const std::filesystem::path& dir, const GridPass& pass, std::uint64_t& moved)>;

/// Laplace (7.2.1, eq. 16: each point to the centroid of itself and its k nearest
/// neighbours) or normal denoising (7.2.2: onto the tangent plane through the centroid of the
/// k nearest neighbours, along the smallest-eigenvalue direction of their covariance, eq.
/// 17); neighbours found afresh in every iteration. Returns the new grid.
DiskGrid denoise(const DiskGrid& grid, const std::filesystem::path& workdir, const DenoiseParams& params,
                 const GridParams& grid_params, int threads, DenoiseStats* stats = nullptr,
                 const PassRunner& runner = {});

/// The automatic denoising's jet step, for a grid `before` found noisy: each point of its
/// noisy regions onto the quadric of its k nearest neighbours (points whose own fit is clean
/// staying), iteration after iteration until the median residual of those regions is below
/// target_residual (at most `iterations`, 0 = 4). Every decision is logged. `moves`: the
/// points whose position changed.
DiskGrid jet_denoise(const DiskGrid& grid, const std::filesystem::path& workdir, const DenoiseParams& params,
                     const GridParams& grid_params, int threads, const NoiseAnalysis& before,
                     DenoiseStats* stats = nullptr, const PassRunner& runner = {});

}  // namespace crust
