// Local outliers, the automatic default (preprocess.hpp: remove_local_outliers): a point far
// from its neighbours compared with how far they are from theirs, or scattered through the
// volume far from everything.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>

#include "crust/preprocess/preprocess.hpp"
#include "preprocess/local_frame.hpp"
#include "preprocess/neighbour_distance.hpp"
#include "preprocess/transform_grid.hpp"

namespace crust {

namespace {

constexpr double kScatteredDistance = 8.0;   // times the median mean-neighbour distance
constexpr std::size_t kQuantileSamples = 20000;
/// Rounds until one removes fewer than 0.05% of the points (outliers that were each other's
/// neighbours become isolated once the others are gone), at most this many.
constexpr int kMaxRounds = 3;

/// Record r's mean neighbour distance `dr` over the median of its neighbours' own (`nn`: r and
/// its k nearest; `d(s)`):
/// about 1 inside any region however sparse, large for a point far from the points around it.
template <class Distance>
double local_density_ratio(std::size_t r, const std::vector<std::size_t>& nn, double dr, const Distance& d) {
  std::vector<double> around;
  for (const std::size_t s : nn)
    if (s != r) around.push_back(d(s));
  if (around.empty()) return 0;
  std::nth_element(around.begin(), around.begin() + static_cast<std::ptrdiff_t>(around.size() / 2), around.end());
  const double median = around[around.size() / 2];
  return median > 0 ? dr / median : (dr > 0 ? std::numeric_limits<double>::infinity() : 0.0);
}

/// The neighbourhood `nn` of r (r included) spreads in all three directions: the smallest
/// eigenvalue of its covariance holds over 5% of the variance (a surface: near 0).
bool is_volumetric(const DiskGrid& g, std::size_t r, const std::vector<std::size_t>& nn) {
  if (nn.size() < 4) return false;
  const Eigen::Vector3d ev = neighbourhood::local_frame(g, g.position(g.record(r)), nn).eigenvalues;
  return ev(0) > 0.05 * ev.sum();
}

/// The 0.1% quantile and the median of the positive mean neighbour distances, from a sample
/// of records evenly spread over the grid (exact duplicates, d = 0, say nothing of spacing).
std::pair<double, double> distance_quantiles(const DiskGrid& g, std::size_t k) {
  const std::size_t n = g.size(), stride = std::max<std::size_t>(1, n / kQuantileSamples);
  std::vector<double> d((n + stride - 1) / stride);
  tbb::parallel_for(std::size_t{0}, d.size(), [&](std::size_t i) { d[i] = neighbourhood::mean_neighbour_distance(g, i * stride, k); });
  d.erase(std::remove_if(d.begin(), d.end(), [](double v) { return !(v > 0); }), d.end());
  if (d.empty()) return {0.0, 0.0};
  const auto at = [&](std::size_t i) {
    std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(i), d.end());
    return d[i];
  };
  const double median = at(d.size() / 2);
  return {at(d.size() / 1000), median};
}

/// One round of the rule: which records of `grid` are outliers (1), and the distance beyond
/// which a point counts as scattered. Only candidates get a grid query: a point local_ratio
/// times as far from its neighbours as they are from theirs is at least local_ratio times the
/// 0.1% quantile of the distances, a scattered one 8 times the median; the cheap per-cell
/// bound rules out the rest.
std::vector<char> local_outliers(const DiskGrid& grid, const OutlierParams& params, const CandidateFinder& find,
                                 double& scattered) {
  const std::size_t n = grid.size();
  const auto [low, median] = distance_quantiles(grid, params.k);
  scattered = kScatteredDistance * median;
  const double floor = std::min(scattered, params.local_ratio * low);
  std::optional<std::vector<std::size_t>> found = find ? find(grid, params.k, floor) : std::nullopt;
  const std::vector<std::size_t> candidates =
      found ? std::move(*found) : neighbourhood::bounded_above(grid, params.k, floor);
  // Few candidates (clean or dense input): their neighbours' distances are queried as needed.
  // Many (exact duplicates make the 0.1% quantile tiny): every distance once, as an array.
  std::vector<float> exact;
  if (candidates.size() > n / 20) {
    exact.resize(n);
    tbb::parallel_for(std::size_t{0}, n, [&](std::size_t r) {
      exact[r] = static_cast<float>(neighbourhood::mean_neighbour_distance(grid, r, params.k));
    });
  }
  const auto distance = [&](std::size_t s) {
    return exact.empty() ? neighbourhood::mean_neighbour_distance(grid, s, params.k) : static_cast<double>(exact[s]);
  };
  std::vector<char> outlier(n, 0);
  tbb::parallel_for(std::size_t{0}, candidates.size(), [&](std::size_t i) {
    const std::size_t r = candidates[i];
    const double dr = distance(r);
    if (!(dr > floor)) return;
    const std::vector<std::size_t> nn = grid.knn(grid.position(grid.record(r)), params.k + 1);
    const bool isolated = local_density_ratio(r, nn, dr, distance) > params.local_ratio;
    outlier[r] = isolated || (dr > scattered && is_volumetric(grid, r, nn)) ? 1 : 0;
  });
  return outlier;
}

}  // namespace

std::optional<DiskGrid> remove_local_outliers(const DiskGrid& grid, const std::filesystem::path& dir,
                                              const OutlierParams& params, const GridParams& grid_params, int threads,
                                              OutlierStats* stats, const CandidateFinder& find) {
  std::optional<DiskGrid> current;
  std::size_t removed = 0;
  int rounds = 0;
  double scattered = 0;
  for (; rounds < kMaxRounds; ++rounds) {
    const DiskGrid& from = current ? *current : grid;
    const std::vector<char> outlier = local_outliers(from, params, find, scattered);
    const auto now = static_cast<std::size_t>(std::count(outlier.begin(), outlier.end(), 1));
    if (now == 0) break;
    removed += now;
    DiskGrid next = neighbourhood::transform_grid(from, dir / ("round-" + std::to_string(rounds % 2)), grid_params, threads, 0,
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
  if (stats) {
    *stats = {};
    stats->local_ratio = params.local_ratio, stats->scattered_distance = scattered, stats->rounds = rounds;
    stats->points_before = grid.size(), stats->removed = removed;
    stats->points = current ? current->size() : grid.size();
  }
  spdlog::info("outliers: {} of {} points are more than {} times as far from their neighbours as those are from "
               "theirs, or scattered in space more than {:.3g} from theirs{}",
               removed, grid.size(), params.local_ratio, scattered, removed ? ": removed" : ": every point kept");
  return current;
}

}  // namespace crust
