// Laplace (7.2.1) and normal (7.2.2) point denoising.
#include <atomic>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include <spdlog/spdlog.h>

#include "crust/util/error.hpp"
#include "crust/preprocess/noise_analysis.hpp"
#include "crust/preprocess/preprocess.hpp"
#include "preprocess/jet_fit.hpp"
#include "preprocess/local_frame.hpp"
#include "preprocess/transform_grid.hpp"

namespace crust {

namespace {

/// Eq. 16: the centroid of the point and its k nearest neighbours, the point counted twice:
/// with eq. 16's single count, points whose k + 1 neighbourhoods coincide (4.5% of a 200k
/// bunny scan at k = 20) all land on one spot and are merged as duplicates, no longer
/// vertices of their own. Twice, two such points stay (p - q) / (k + 2) apart.
Vec3 laplace(const DiskGrid& g, std::size_t r, std::size_t k) {
  const Vec3 p = g.position(g.record(r));
  const std::vector<std::size_t> nn = g.knn(p, k + 1);  // includes r
  Vec3 c = p;
  for (const std::size_t s : nn) c += g.position(g.record(s));
  return c / static_cast<double>(nn.size() + 1);
}

/// 7.2.2: the point moved along the smallest-eigenvalue direction of the covariance of its
/// neighbourhood (eq. 17) onto the plane through the neighbourhood's centroid.
Vec3 normal_denoise(const DiskGrid& g, std::size_t r, std::size_t k) {
  const Vec3 p = g.position(g.record(r));
  const std::vector<std::size_t> nn = g.knn(p, k + 1);
  if (nn.size() < 4) return p;
  const neighbourhood::LocalFrame f = neighbourhood::local_frame(g, p, nn);
  const Vec3 normal{f.eigenvectors(0, 0), f.eigenvectors(1, 0), f.eigenvectors(2, 0)};
  return p + normal * dot(f.centroid, normal);  // p - ((p - centroid) . n) n, with p at 0
}

/// Iterations into workdir/denoise-0 and -1 alternately, each by `runner` (this process when
/// empty); `moved` adds up the points each moved; `done(grid)` may end them early.
DiskGrid iterate(const DiskGrid& grid, const std::filesystem::path& workdir, int iterations,
                 const GridParams& grid_params, int threads, const GridPass& pass, const PassRunner& runner,
                 std::uint64_t& moved, const std::function<bool(const DiskGrid&)>& done = {}) {
  const PassRunner here = [&](const DiskGrid& from, const std::filesystem::path& dir, const GridPass& p,
                              std::uint64_t& count) {
    std::atomic<std::uint64_t> changed{0};
    DiskGrid next = neighbourhood::transform_grid(from, dir, grid_params, threads, (p.k + 1) * 24 + 512,
                                                  [&](std::size_t r) -> std::optional<Vec3> {
                                                    const std::optional<Vec3> q = p.step(from, r);
                                                    if (q && *q != from.position(from.record(r)))
                                                      changed.fetch_add(1, std::memory_order_relaxed);
                                                    return q;
                                                  });
    count += changed.load();
    return next;
  };
  const PassRunner& run = runner ? runner : here;
  std::optional<DiskGrid> current;
  for (int it = 0; it < iterations; ++it) {
    const DiskGrid& from = current ? *current : grid;
    const std::filesystem::path dir = workdir / ("denoise-" + std::to_string(it % 2));
    DiskGrid next = run(from, dir, pass, moved);
    current.reset();
    std::error_code ec;
    if (it > 0) std::filesystem::remove_all(workdir / ("denoise-" + std::to_string((it + 1) % 2)), ec);
    current.emplace(std::move(next));
    if (done && done(*current)) break;
  }
  return std::move(*current);
}

}  // namespace

GridPass denoise_pass(const DenoiseParams& params, const NoiseRegions& regions) {
  GridPass pass;
  pass.k = params.method == DenoiseMethod::automatic && regions.k > 0 ? regions.k : params.k;
  pass.regions = regions;
  switch (params.method) {
    case DenoiseMethod::laplace:
      pass.step = [k = params.k](const DiskGrid& g, std::size_t r) -> std::optional<Vec3> { return laplace(g, r, k); };
      break;
    case DenoiseMethod::jet:
      pass.step = [k = params.k](const DiskGrid& g, std::size_t r) -> std::optional<Vec3> {
        return neighbourhood::fit_jet(g, r, k).projected;
      };
      break;
    case DenoiseMethod::automatic:  // jet_denoise's: a point whose own fit is clean stays
      pass.step = [k = pass.k, target = params.target_residual, regions](const DiskGrid& g,
                                                                           std::size_t r) -> std::optional<Vec3> {
        if (!regions.is_noisy(g.position(g.record(r)))) return g.position(g.record(r));
        const neighbourhood::JetFit fit = neighbourhood::fit_jet(g, r, k);
        if (!fit.valid || fit.residual <= target) return g.position(g.record(r));
        return fit.projected;
      };
      break;
    default:
      pass.step = [k = params.k](const DiskGrid& g, std::size_t r) -> std::optional<Vec3> { return normal_denoise(g, r, k); };
  }
  return pass;
}

DiskGrid jet_denoise(const DiskGrid& grid, const std::filesystem::path& workdir, const DenoiseParams& params,
                     const GridParams& grid_params, int threads, const NoiseAnalysis& before, DenoiseStats* stats,
                     const PassRunner& runner) {
  const int max_iterations = params.iterations > 0 ? params.iterations : 4;
  std::uint64_t moved = 0;
  int iterations = 0;
  NoiseAnalysis after = before;
  DenoiseParams automatic = params;
  automatic.method = DenoiseMethod::automatic;
  DiskGrid result = iterate(grid, workdir, max_iterations, grid_params, threads, denoise_pass(automatic, before.table),
                            runner, moved, [&](const DiskGrid& next) {
                              ++iterations;
                              after = analyse_noise(next, params, 0, &before.table);
                              spdlog::info("denoise: iteration {}: median jet residual {:.3f} of the spacing in the "
                                           "noisy regions",
                                           iterations, after.median_residual);
                              return after.median_residual <= params.target_residual;
                            });
  if (stats) {
    *stats = {};
    stats->method_jet = 1, stats->k = params.k, stats->iterations = iterations;
    stats->moves = static_cast<double>(moved);
    stats->median_residual_before = before.median_residual, stats->median_residual_after = after.median_residual;
    stats->points = result.size();
  }
  return result;
}

DiskGrid denoise(const DiskGrid& grid, const std::filesystem::path& workdir, const DenoiseParams& params,
                 const GridParams& grid_params, int threads, DenoiseStats* stats, const PassRunner& runner) {
  const bool is_laplace = params.method == DenoiseMethod::laplace;
  const int iterations = params.iterations > 0 ? params.iterations : (is_laplace ? 1 : 2);
  if (is_laplace && iterations > 1) {
    spdlog::warn("denoise: {} Laplace iterations: the thesis (7.2.1) shows that more than one moves the points "
                 "into clusters and shrinks the surface",
                 iterations);
  }
  std::uint64_t moved = 0;
  DiskGrid result = iterate(grid, workdir, iterations, grid_params, threads, denoise_pass(params), runner, moved);
  if (stats) {
    *stats = {};
    stats->method_normal = params.method == DenoiseMethod::normal ? 1 : 0;
    stats->method_jet = params.method == DenoiseMethod::jet ? 1 : 0;
    stats->k = params.k, stats->iterations = iterations, stats->points = result.size();
  }
  return result;
}

}  // namespace crust
