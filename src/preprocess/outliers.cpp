// Outlier removal: statistical (mean distance to the k nearest neighbours) or radius-based;
// the local rule (the automatic default) is in local_outliers.cpp.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

#include <spdlog/spdlog.h>

#include "crust/preprocess/preprocess.hpp"
#include "preprocess/neighbour_distance.hpp"
#include "preprocess/transform_grid.hpp"

namespace crust {

DiskGrid remove_outliers(const DiskGrid& grid, const std::filesystem::path& dir, const OutlierParams& params,
                         const GridParams& grid_params, int threads, OutlierStats* stats) {
  OutlierStats local;
  OutlierStats& out_stats = stats ? *stats : local;
  out_stats = {};
  const std::size_t n = grid.size();
  std::atomic<std::size_t> removed{0};
  DiskGrid out = [&] {
    if (params.method == OutlierMethod::local || params.method == OutlierMethod::automatic) {
      std::optional<DiskGrid> kept = remove_local_outliers(grid, dir, params, grid_params, threads, &out_stats);
      removed = out_stats.removed;
      if (kept) return std::move(*kept);
      return neighbourhood::transform_grid(grid, dir, grid_params, threads, 0,
                                 [&](std::size_t r) -> std::optional<Vec3> { return grid.position(grid.record(r)); });
    }
    if (params.method == OutlierMethod::statistical) {
      // Pass 1: every point's mean neighbour distance (4 bytes per point), its mean and sigma.
      std::vector<float> d(n);
      neighbourhood::visit_grid(grid, grid_params, threads, (params.k + 1) * 24,
                             [&](std::size_t r) { d[r] = static_cast<float>(neighbourhood::mean_neighbour_distance(grid, r, params.k)); });
      // The mean and sigma of the inliers: the outliers' own large distances would inflate
      // sigma and hide the outliers close to the surface, so the statistics are recomputed
      // over the points within the limit until it settles (sigma clipping, 5 rounds at most).
      double limit = std::numeric_limits<double>::infinity(), mean = 0, sigma = 0;
      for (int round = 0; round < 5; ++round) {
        double sum = 0, sum2 = 0;
        std::size_t count = 0;
        for (const float v : d) {
          if (v > limit) continue;
          sum += v, sum2 += static_cast<double>(v) * v;
          ++count;
        }
        if (count == 0) break;
        mean = sum / static_cast<double>(count);
        sigma = std::sqrt(std::fmax(0.0, sum2 / static_cast<double>(count) - mean * mean));
        const double next = mean + params.std_ratio * sigma;
        if (next == limit) break;
        limit = next;
      }
      out_stats.mean_distance = mean, out_stats.sigma = sigma;
      return neighbourhood::transform_grid(grid, dir, grid_params, threads, 0, [&](std::size_t r) -> std::optional<Vec3> {
        if (d[r] > limit) return ++removed, std::nullopt;
        return grid.position(grid.record(r));
      });
    }
    // Radius: the radius given, or 4 x the mean nearest-neighbour distance (from a sample).
    double radius = params.radius;
    if (!(radius > 0)) {
      double sum = 0;
      std::size_t count = 0;
      const std::size_t stride = std::max<std::size_t>(1, n / 20000);
      for (std::size_t r = 0; r < n; r += stride, ++count) sum += neighbourhood::mean_neighbour_distance(grid, r, 1);
      radius = count ? 4 * sum / static_cast<double>(count) : 0;
    }
    out_stats.radius = radius;
    return neighbourhood::transform_grid(grid, dir, grid_params, threads, 64, [&](std::size_t r) -> std::optional<Vec3> {
      const Vec3 q = grid.position(grid.record(r));
      if (grid.radius_search(q, radius).size() < params.min_neighbours + 1) return ++removed, std::nullopt;
      return q;
    });
  }();
  out_stats.points_before = n, out_stats.removed = removed.load(), out_stats.points = out.size();
  spdlog::info("outliers: removed {} of {} points", out_stats.removed, n);
  return out;
}

}  // namespace crust
