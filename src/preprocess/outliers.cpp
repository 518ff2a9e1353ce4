// Outlier removal: statistical (mean distance to the k nearest neighbours), radius-based, or
// local (that distance relative to the neighbours' own: the automatic default).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

#include <Eigen/Eigenvalues>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "crust/preprocess.hpp"
#include "preprocess/transform_grid.hpp"

namespace crust {

namespace {

/// Mean distance of record r to its k nearest other records.
double mean_neighbour_distance(const DiskGrid& g, std::size_t r, std::size_t k) {
  const Vec3 q = g.position(g.record(r));
  const std::vector<std::size_t> nn = g.knn(q, k + 1);
  double sum = 0;
  std::size_t n = 0;
  for (const std::size_t s : nn) {
    if (s == r) continue;
    sum += norm(g.position(g.record(s)) - q);
    ++n;
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

/// Record r's mean neighbour distance over the median of its k neighbours' own (`d`): about 1
/// inside any region however sparse, large for a point far from the points around it.
double local_density_ratio(const DiskGrid& g, const std::vector<float>& d, std::size_t r, std::size_t k) {
  const std::vector<std::size_t> nn = g.knn(g.position(g.record(r)), k + 1);
  std::vector<float> around;
  for (const std::size_t s : nn)
    if (s != r) around.push_back(d[s]);
  if (around.empty()) return 0;
  std::nth_element(around.begin(), around.begin() + static_cast<std::ptrdiff_t>(around.size() / 2), around.end());
  const double median = around[around.size() / 2];
  return median > 0 ? d[r] / median : (d[r] > 0 ? std::numeric_limits<double>::infinity() : 0.0);
}

constexpr double kScatteredDistance = 8.0;

/// The k nearest neighbours of r (and r) spread in all three directions: the smallest
/// eigenvalue of their covariance holds over 5% of the variance (a surface: near 0).
bool is_volumetric(const DiskGrid& g, std::size_t r, std::size_t k) {
  const Vec3 p = g.position(g.record(r));
  const std::vector<std::size_t> nn = g.knn(p, k + 1);
  if (nn.size() < 4) return false;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const std::size_t s : nn) {
    const Vec3 d = g.position(g.record(s)) - p;
    const Eigen::Vector3d e(d.x, d.y, d.z);
    mean += e;
    cov += e * e.transpose();
  }
  mean /= static_cast<double>(nn.size());
  cov = cov / static_cast<double>(nn.size()) - mean * mean.transpose();
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov, Eigen::EigenvaluesOnly).eigenvalues();
  return ev(0) > 0.05 * ev.sum();
}

}  // namespace

namespace {

/// One round of the local rule: which records of `grid` are outliers (1), and the distance
/// beyond which a point counts as scattered.
std::vector<char> local_outliers(const DiskGrid& grid, const OutlierParams& params, const GridParams& grid_params,
                                 int threads, double& scattered) {
  const std::size_t n = grid.size();
  // Pass 1: every point's mean neighbour distance (4 bytes per point).
  std::vector<float> d(n);
  pre::visit_grid(grid, grid_params, threads, (params.k + 1) * 24,
                  [&](std::size_t r) { d[r] = static_cast<float>(mean_neighbour_distance(grid, r, params.k)); });
  // Pass 2 only over the candidates: a point local_ratio times as far from its neighbours as
  // they are from theirs is at least local_ratio times the 0.1% quantile of all distances.
  // Outliers scattered through the volume (1% of a scan, say) are partly each other's
  // neighbours, so their ratio is small; they are also far from everything (8 times the
  // median distance) in a neighbourhood that fills a volume, where real sparse surfaces are
  // flat.
  // Quantiles over the positive distances: exact duplicates (d = 0) say nothing of spacing.
  std::vector<float> sorted;
  for (const float v : d)
    if (v > 0) sorted.push_back(v);
  const std::size_t at = sorted.size() / 1000, mid = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(mid), sorted.end());
  scattered = sorted.empty() ? 0.0 : kScatteredDistance * sorted[mid];
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(at), sorted.end());
  const double floor = sorted.empty() ? 0.0 : std::min(scattered, params.local_ratio * sorted[at]);
  sorted = {};
  std::vector<std::size_t> candidates;
  for (std::size_t r = 0; r < n; ++r)
    if (d[r] > floor) candidates.push_back(r);
  std::vector<char> outlier(n, 0);
  tbb::parallel_for(std::size_t{0}, candidates.size(), [&](std::size_t i) {
    const std::size_t r = candidates[i];
    const bool isolated = local_density_ratio(grid, d, r, params.k) > params.local_ratio;
    outlier[r] = isolated || (d[r] > scattered && is_volumetric(grid, r, params.k)) ? 1 : 0;
  });
  return outlier;
}

/// Rounds until one removes fewer than 0.05% of the points (outliers that were each other's
/// neighbours become isolated once the others are gone), at most this many.
constexpr int kMaxRounds = 3;

}  // namespace

std::optional<DiskGrid> remove_local_outliers(const DiskGrid& grid, const std::filesystem::path& dir,
                                              const OutlierParams& params, const GridParams& grid_params, int threads,
                                              Report& report) {
  StageTimer stage(report, "outliers");
  std::optional<DiskGrid> current;
  std::size_t removed = 0;
  int rounds = 0;
  double scattered = 0;
  for (; rounds < kMaxRounds; ++rounds) {
    const DiskGrid& from = current ? *current : grid;
    const std::vector<char> outlier = local_outliers(from, params, grid_params, threads, scattered);
    const auto now = static_cast<std::size_t>(std::count(outlier.begin(), outlier.end(), 1));
    if (now == 0) break;
    removed += now;
    DiskGrid next = pre::transform_grid(from, dir / ("round-" + std::to_string(rounds % 2)), grid_params, threads, 0,
                                        [&](std::size_t r) -> std::optional<Vec3> {
                                          if (outlier[r]) return std::nullopt;
                                          return from.position(from.record(r));
                                        });
    current.reset();
    current.emplace(std::move(next));
    if (now * 2000 < from.size()) {
      ++rounds;
      break;
    }
  }
  stage.count("local_ratio", params.local_ratio);
  stage.count("scattered_distance", scattered);
  stage.count("rounds", rounds);
  stage.count("points_before", static_cast<double>(grid.size()));
  stage.count("removed", static_cast<double>(removed));
  stage.count("points", static_cast<double>(current ? current->size() : grid.size()));
  spdlog::info("outliers: {} of {} points are more than {} times as far from their neighbours as those are from "
               "theirs, or scattered in space more than {:.3g} from theirs{}",
               removed, grid.size(), params.local_ratio, scattered, removed ? ": removed" : ": every point kept");
  return current;
}

DiskGrid remove_outliers(const DiskGrid& grid, const std::filesystem::path& dir, const OutlierParams& params,
                         const GridParams& grid_params, int threads, Report& report) {
  StageTimer stage(report, "outliers");
  const std::size_t n = grid.size();
  std::atomic<std::size_t> removed{0};
  DiskGrid out = [&] {
    if (params.method == OutlierMethod::local || params.method == OutlierMethod::automatic) {
      std::optional<DiskGrid> kept = remove_local_outliers(grid, dir, params, grid_params, threads, report);
      if (kept) return std::move(*kept);
      return pre::transform_grid(grid, dir, grid_params, threads, 0,
                                 [&](std::size_t r) -> std::optional<Vec3> { return grid.position(grid.record(r)); });
    }
    if (params.method == OutlierMethod::statistical) {
      // Pass 1: every point's mean neighbour distance (4 bytes per point), its mean and sigma.
      std::vector<float> d(n);
      pre::visit_grid(grid, grid_params, threads, (params.k + 1) * 24,
                             [&](std::size_t r) { d[r] = static_cast<float>(mean_neighbour_distance(grid, r, params.k)); });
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
      stage.count("mean_distance", mean);
      stage.count("sigma", sigma);
      return pre::transform_grid(grid, dir, grid_params, threads, 0, [&](std::size_t r) -> std::optional<Vec3> {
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
      for (std::size_t r = 0; r < n; r += stride, ++count) sum += mean_neighbour_distance(grid, r, 1);
      radius = count ? 4 * sum / static_cast<double>(count) : 0;
    }
    stage.count("radius", radius);
    return pre::transform_grid(grid, dir, grid_params, threads, 64, [&](std::size_t r) -> std::optional<Vec3> {
      const Vec3 q = grid.position(grid.record(r));
      if (grid.radius_search(q, radius).size() < params.min_neighbours + 1) return ++removed, std::nullopt;
      return q;
    });
  }();
  stage.count("points_before", static_cast<double>(n));
  stage.count("removed", static_cast<double>(removed.load()));
  stage.count("points", static_cast<double>(out.size()));
  spdlog::info("outliers: removed {} of {} points", removed.load(), n);
  return out;
}

}  // namespace crust
