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
  const pre::LocalFrame f = pre::local_frame(g, p, nn);
  const Vec3 normal{f.eigenvectors(0, 0), f.eigenvectors(1, 0), f.eigenvectors(2, 0)};
  return p + normal * dot(f.centroid, normal);  // p - ((p - centroid) . n) n, with p at 0
}

Vec3 denoised(const DiskGrid& g, std::size_t r, const DenoiseParams& params) {
  switch (params.method) {
    case DenoiseMethod::laplace: return laplace(g, r, params.k);
    case DenoiseMethod::jet: return pre::fit_jet(g, r, params.k).projected;
    default: return normal_denoise(g, r, params.k);
  }
}

/// Iterations into workdir/denoise-0 and -1 alternately; `step(from, r)` moves record r.
template <class Step>
DiskGrid iterate(const DiskGrid& grid, const std::filesystem::path& workdir, int iterations,
                 const GridParams& grid_params, int threads, std::size_t k, const Step& step,
                 const std::function<bool(const DiskGrid&)>& done = {}) {
  std::optional<DiskGrid> current;
  for (int it = 0; it < iterations; ++it) {
    const DiskGrid& from = current ? *current : grid;
    const std::filesystem::path dir = workdir / ("denoise-" + std::to_string(it % 2));
    DiskGrid next = pre::transform_grid(from, dir, grid_params, threads, (k + 1) * 24 + 512,
                                        [&](std::size_t r) -> std::optional<Vec3> { return step(from, r); });
    current.reset();
    std::error_code ec;
    if (it > 0) std::filesystem::remove_all(workdir / ("denoise-" + std::to_string((it + 1) % 2)), ec);
    current.emplace(std::move(next));
    if (done && done(*current)) break;
  }
  return std::move(*current);
}

}  // namespace

std::optional<DiskGrid> auto_denoise(const DiskGrid& grid, const std::filesystem::path& workdir,
                                     const DenoiseParams& params, const GridParams& grid_params, int threads,
                                     Report& report) {
  NoiseAnalysis before;
  bool noisy = false;
  {
    StageTimer stage(report, "analyse");
    before = analyse_noise(grid, params.k);
    noisy = before.median_residual > params.noisy_residual;
    stage.count("sampled", static_cast<double>(before.sampled));
    stage.count("median_residual", before.median_residual);
    stage.count("p90_residual", before.p90_residual);
    stage.count("median_spacing", before.median_spacing);
    stage.count("noisy", noisy ? 1 : 0);
    spdlog::info("analyse: median jet residual {:.3f} of the spacing (90th percentile {:.3f}) over {} sampled "
                 "points, {} denoise.noisy_residual = {}: {}",
                 before.median_residual, before.p90_residual, before.sampled, noisy ? "above" : "not above",
                 params.noisy_residual, noisy ? "jet denoising" : "clean, no point is moved");
  }
  if (!noisy) return std::nullopt;
  StageTimer stage(report, "denoise");
  const int max_iterations = params.iterations > 0 ? params.iterations : 4;
  std::atomic<std::size_t> moved{0};
  int iterations = 0;
  NoiseAnalysis after = before;
  DiskGrid result = iterate(
      grid, workdir, max_iterations, grid_params, threads, params.k,
      [&](const DiskGrid& from, std::size_t r) -> std::optional<Vec3> {
        const pre::JetFit fit = pre::fit_jet(from, r, params.k);
        if (!fit.valid || fit.residual <= params.target_residual) return from.position(from.record(r));
        moved.fetch_add(1, std::memory_order_relaxed);
        return fit.projected;
      },
      [&](const DiskGrid& next) {
        ++iterations;
        after = analyse_noise(next, params.k);
        spdlog::info("denoise: iteration {}: median jet residual {:.3f} of the spacing", iterations,
                     after.median_residual);
        return after.median_residual <= params.target_residual;
      });
  stage.count("method_jet", 1);
  stage.count("k", static_cast<double>(params.k));
  stage.count("iterations", iterations);
  stage.count("moves", static_cast<double>(moved.load()));
  stage.count("median_residual_before", before.median_residual);
  stage.count("median_residual_after", after.median_residual);
  stage.count("points", static_cast<double>(result.size()));
  return result;
}

DiskGrid denoise(const DiskGrid& grid, const std::filesystem::path& workdir, const DenoiseParams& params,
                 const GridParams& grid_params, int threads, Report& report) {
  StageTimer stage(report, "denoise");
  const bool is_laplace = params.method == DenoiseMethod::laplace;
  const int iterations = params.iterations > 0 ? params.iterations : (is_laplace ? 1 : 2);
  if (is_laplace && iterations > 1) {
    spdlog::warn("denoise: {} Laplace iterations: the thesis (7.2.1) shows that more than one moves the points "
                 "into clusters and shrinks the surface",
                 iterations);
  }
  DiskGrid result = iterate(grid, workdir, iterations, grid_params, threads, params.k,
                            [&](const DiskGrid& from, std::size_t r) -> std::optional<Vec3> {
                              return denoised(from, r, params);
                            });
  stage.count("method_normal", params.method == DenoiseMethod::normal ? 1 : 0);
  stage.count("method_jet", params.method == DenoiseMethod::jet ? 1 : 0);
  stage.count("k", static_cast<double>(params.k));
  stage.count("iterations", iterations);
  stage.count("points", static_cast<double>(result.size()));
  return result;
}

}  // namespace crust
