// Laplace (7.2.1) and normal (7.2.2) point denoising.
#include <cmath>
#include <string>
#include <system_error>
#include <vector>

#include <Eigen/Eigenvalues>
#include <spdlog/spdlog.h>

#include "crust/error.hpp"
#include "crust/preprocess.hpp"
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
  Vec3 c{0, 0, 0};
  for (const std::size_t s : nn) c += g.position(g.record(s)) - p;  // relative: no cancellation
  c = c / static_cast<double>(nn.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const std::size_t s : nn) {
    const Vec3 d = g.position(g.record(s)) - p - c;
    const Eigen::Vector3d e(d.x, d.y, d.z);
    cov += e * e.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  const Eigen::Vector3d n = solver.eigenvectors().col(0);  // eigenvalues ascend
  const Vec3 normal{n.x(), n.y(), n.z()};
  return p + normal * dot(c, normal);  // p - ((p - centroid) . n) n, with p at 0
}

}  // namespace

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
  std::optional<DiskGrid> current;
  for (int it = 0; it < iterations; ++it) {
    const DiskGrid& from = current ? *current : grid;
    const std::filesystem::path dir = workdir / ("denoise-" + std::to_string(it % 2));
    DiskGrid next = pre::transform_grid(from, dir, grid_params, threads, (params.k + 1) * 24,
                                               [&](std::size_t r) -> std::optional<Vec3> {
                                                 return is_laplace ? laplace(from, r, params.k)
                                                                   : normal_denoise(from, r, params.k);
                                               });
    current.reset();
    std::error_code ec;
    if (it > 0) std::filesystem::remove_all(workdir / ("denoise-" + std::to_string((it + 1) % 2)), ec);
    current.emplace(std::move(next));
  }
  stage.count("method_normal", is_laplace ? 0 : 1);
  stage.count("k", static_cast<double>(params.k));
  stage.count("iterations", iterations);
  stage.count("points", static_cast<double>(current->size()));
  return std::move(*current);
}

std::optional<DiskGrid> preprocess(const DiskGrid& grid, const std::filesystem::path& workdir, const Config& config,
                                   int threads, Report& report) {
  std::optional<DiskGrid> current;
  int step = 0;
  for (const std::string& name : config.preprocess.order) {
    if (name != "outliers" && name != "denoise") {
      throw config_error("preprocess.order: unknown step '" + name + "' (the steps are \"outliers\" and \"denoise\")");
    }
    const DiskGrid& from = current ? *current : grid;
    if (name == "outliers" && config.outliers.method != OutlierMethod::none) {
      DiskGrid next = remove_outliers(from, workdir / ("pre-" + std::to_string(step++)), config.outliers, config.grid,
                                      threads, report);
      current.reset();
      current.emplace(std::move(next));
    } else if (name == "denoise" && config.denoise.method != DenoiseMethod::none) {
      DiskGrid next = denoise(from, workdir / ("pre-" + std::to_string(step++)), config.denoise, config.grid, threads,
                              report);
      current.reset();
      current.emplace(std::move(next));
    }
  }
  return current;
}

}  // namespace crust
