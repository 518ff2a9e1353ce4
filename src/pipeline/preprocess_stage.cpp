// The preprocessing stage: the steps of preprocess.order, each by its configured method
// (outlier removal and denoising, thesis 7.2, and the automatic methods).
#include "pipeline/preprocess_stage.hpp"

#include <algorithm>
#include <string>

#include <spdlog/spdlog.h>

#include "crust/dist/collectives.hpp"
#include "crust/preprocess/moved_points.hpp"
#include "crust/preprocess/preprocess.hpp"
#include "pipeline/run_stages.hpp"
#include "crust/util/error.hpp"

namespace crust {

std::optional<DiskGrid> outlier_stage(const DiskGrid& grid, const std::filesystem::path& dir,
                                      const OutlierParams& params, const GridParams& grid_params, int threads,
                                      Report& report, const GridPart* part) {
  if (params.method == OutlierMethod::none) return std::nullopt;
  StageTimer stage(report, StageId::outliers);
  OutlierStats stats;
  std::optional<DiskGrid> out;
  std::vector<RankFigures> ranks;
  CandidateFinder find;
  if (part && dist::shared_job()) {
    find = [&](const DiskGrid& g, std::size_t k, double floor) -> std::optional<std::vector<std::size_t>> {
      if (&g != &grid) return std::nullopt;  // a later round's grid: the parts are of the input grid
      dist::announce_work(kSharedOutliers);
      return outlier_candidates_on_ranks(*part, k, floor, &ranks);
    };
  }
  if (params.method == OutlierMethod::local || params.method == OutlierMethod::automatic) {
    out = remove_local_outliers(grid, dir, params, grid_params, threads, &stats, find);
  } else {
    out.emplace(remove_outliers(grid, dir, params, grid_params, threads, &stats));
  }
  record(stage, stats);
  if (!ranks.empty()) record_rank_figures(stage, ranks, "outliers", "points");
  return out;
}

namespace {

/// How many points the denoising moved and how far, in the stage's counts and on the console.
void record_moved_points(StageTimer& stage, const DiskGrid& before, const DiskGrid& after) {
  const MovedPoints m = measure_moved_points(before, after);
  record(stage, m);
  spdlog::info("denoise: {}{:.0f} of {} points moved ({:.1f}%), by {:.3g} at the median, {:.3g} at the 90th "
               "percentile, {:.3g} at most{}",
               m.sampled < after.size() ? "about " : "", m.points_moved, after.size(), 100 * m.moved_fraction,
               m.median_move, m.p90_move, m.max_move,
               m.sampled < after.size() ? fmt::format(" (of {} sampled)", m.sampled) : "");
}

/// What the analysis measured and decided, on the console.
void log_noise_analysis(const NoiseAnalysis& a, const DenoiseParams& params) {
  spdlog::info("analyse: over {} sampled points, median jet residual {:.3f} of the spacing (denoise.noisy_residual = "
               "{}); the quadric keeps {:.2f} of a plane's residual (noise: {:.2f}) and {:.2f} times it over twice the "
               "neighbours (noise: {:.2f}): {}",
               a.sampled, a.median_residual, params.noisy_residual, a.median_plane_ratio, a.noise_plane_ratio,
               a.median_scale_ratio, a.noise_scale_ratio,
               a.median_residual <= params.noisy_residual ? "smooth"
               : a.looks_like_noise(params)              ? "noise"
                                                         : "detail, not noise");
  if (a.noisy() && !a.noisy_bounds.empty())
    spdlog::info("analyse: the noisy regions' samples lie within ({:.6g}, {:.6g}, {:.6g}) - ({:.6g}, {:.6g}, {:.6g})",
                 a.noisy_bounds.min.x, a.noisy_bounds.min.y, a.noisy_bounds.min.z, a.noisy_bounds.max.x,
                 a.noisy_bounds.max.y, a.noisy_bounds.max.z);
  if (a.noisy())
    spdlog::info("analyse: {} of {} regions noisy ({:.0f}% of the samples{}): jet denoising there{}", a.noisy_regions,
                 a.regions, 100 * a.noisy_fraction,
                 a.table.noisy_elsewhere && a.unmeasured > 0 ? ", with the regions too sparse to measure" : "",
                 a.table.k > 0 ? fmt::format(", over {} neighbours (the noise is wider than {})", a.table.k, params.k) : "");
  else if (a.noise_like_regions > 0)
    spdlog::info("analyse: {} of {} regions look like noise, too few to be a sensor's (thin parts whose two sides "
                 "share a neighbourhood look alike): clean, no point is moved",
                 a.noise_like_regions, a.regions);
  else
    spdlog::info("analyse: none of {} regions noisy: clean, no point is moved", a.regions);
}


/// In a shared job (rank 0), every denoising iteration over all ranks (pass_on_ranks); the
/// first from the ranks' parts when `input` is the grid they built (`part` rank 0's).
struct SharedPasses {
  RankPass figures;
  PassRunner runner;
  SharedPasses(const GridParams& grid_params, const DiskGrid* input, const GridPart* part) {
    if (!dist::shared_job()) return;
    runner = [this, grid_params, input, part](const DiskGrid& from, const std::filesystem::path& dir,
                                              const GridPass& pass, std::uint64_t& moved) {
      dist::announce_work(kSharedDenoise);
      std::string regions = pass.regions.bytes();  // where the automatic step may move points
      dist::broadcast(regions);
      if (&from == input && part) spdlog::info("denoise: the first iteration from the ranks' parts of the grid");
      return std::move(*pass_on_ranks(&from, dir, dir.string() + ".rank-part", grid_params, pass, &moved, &figures,
                                      &from == input ? part : nullptr));
    };
  }
  void record(StageTimer& stage) const {
    if (!runner) return;
    stage.count("ranks", static_cast<double>(figures.seconds.size()));
    for (std::size_t r = 0; r < figures.seconds.size(); ++r) {
      const std::string rank = "rank" + std::to_string(r) + "_";
      stage.count(rank + "seconds", figures.seconds[r]);
      stage.count(rank + "peak_private_bytes", static_cast<double>(figures.peak_private_bytes[r]));
      stage.count(rank + "bytes_sent", static_cast<double>(figures.bytes_sent[r]));
    }
    stage.count("moved_on_rank0", static_cast<double>(figures.unproven));
    spdlog::info("denoise over {} ranks: {} points moved on rank 0 (their neighbours beyond a rank's halo)",
                 figures.seconds.size(), figures.unproven);
  }
};

}  // namespace

std::optional<DiskGrid> auto_denoise(const DiskGrid& grid, const std::filesystem::path& workdir,
                                     const DenoiseParams& params, const GridParams& grid_params, int threads,
                                     Report& report, const GridPart* part) {
  NoiseAnalysis before;
  bool noisy = false;
  {
    StageTimer stage(report, StageId::analyse);
    before = analyse_noise(grid, params);
    noisy = before.noisy() && grid.size() >= params.min_points;
    record(stage, before);
    stage.count("noisy", noisy ? 1 : 0);
    stage.count("denoise_k", static_cast<double>(before.table.k > 0 ? before.table.k : params.k));
    log_noise_analysis(before, params);
    if (before.noisy() && !noisy)
      spdlog::info("analyse: but {} points are fewer than denoise.min_points = {} (a shape sampled this sparsely "
                   "looks like noise): no point is moved",
                   grid.size(), params.min_points);
  }
  if (!noisy) return std::nullopt;
  StageTimer stage(report, StageId::denoise);
  DenoiseStats stats;
  const SharedPasses shared(grid_params, &grid, part);
  DiskGrid out = jet_denoise(grid, workdir, params, grid_params, threads, before, &stats, shared.runner);
  record(stage, stats);
  record_moved_points(stage, grid, out);
  shared.record(stage);
  return out;
}

std::optional<DiskGrid> denoise_stage(const DiskGrid& grid, const std::filesystem::path& dir,
                                      const DenoiseParams& params, const GridParams& grid_params, int threads,
                                      Report& report, const GridPart* part) {
  if (params.method == DenoiseMethod::none) return std::nullopt;
  if (params.method == DenoiseMethod::automatic)
    return auto_denoise(grid, dir, params, grid_params, threads, report, part);
  StageTimer stage(report, StageId::denoise);
  DenoiseStats stats;
  const SharedPasses shared(grid_params, &grid, part);
  DiskGrid out = denoise(grid, dir, params, grid_params, threads, &stats, shared.runner);
  record(stage, stats);
  record_moved_points(stage, grid, out);
  shared.record(stage);
  return out;
}

std::optional<DiskGrid> preprocess_pass(const std::string& name, const DiskGrid& from, const std::filesystem::path& dir,
                                        const Config& config, int threads, Report& report, const GridPart* part) {
  if (name == "outliers") return outlier_stage(from, dir, config.outliers, config.grid, threads, report, part);
  if (name == "denoise") return denoise_stage(from, dir, config.denoise, config.grid, threads, report, part);
  throw config_error("preprocess.order: unknown step '" + name + "' (the steps are \"outliers\" and \"denoise\")");
}

std::vector<PreprocessPass> preprocess_passes(const Config& config, const std::filesystem::path& workdir) {
  const std::vector<std::string>& order = config.preprocess.order;
  std::vector<PreprocessPass> passes;
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (order[i] != "outliers" && order[i] != "denoise")
      throw config_error("preprocess.order: unknown step '" + order[i] + "' (the steps are \"outliers\" and \"denoise\")");
    const auto before = std::count(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(i), order[i]);
    passes.push_back({order[i], before == 0 ? order[i] : order[i] + "-" + std::to_string(before + 1),
                      workdir / ("pre-" + std::to_string(i))});
  }
  return passes;
}

std::optional<DiskGrid> preprocess(const DiskGrid& grid, const std::filesystem::path& workdir, const Config& config,
                                   int threads, Report& report) {
  std::optional<DiskGrid> current;
  for (const PreprocessPass& pass : preprocess_passes(config, workdir)) {
    std::optional<DiskGrid> next = preprocess_pass(pass.step, current ? *current : grid, pass.dir, config, threads, report);
    if (next) {
      current.reset();  // the previous grid's mapping goes before the next is kept
      current.emplace(std::move(*next));
    }
  }
  return current;
}

}  // namespace crust
