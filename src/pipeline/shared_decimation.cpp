// One input over the ranks of an MPI job (`mpirun -n K crust reconstruct`): rank 0 runs the
// pipeline; the grid (grid_on_ranks.cpp), the denoising iterations (shared_preprocess.cpp), the decimation
// (decimate_on_ranks), the replay (replay_on_ranks), the exact positions of a mesh left on the
// ranks (shared_positions.cpp), its .ply (shared_ply.cpp) and the tiles (shared_tiles.cpp) are
// the steps all ranks share. The other ranks wait for them here, each with its own work directory.
#include <spdlog/spdlog.h>

#include "crust/decimate/grid_on_ranks.hpp"
#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "crust/pipeline/pipeline.hpp"
#include "crust/replay/streamed_replay.hpp"
#include "crust/pipeline/work_directory.hpp"
#include "crust/util/memory.hpp"
#include "pipeline/run_stages.hpp"

namespace crust {

DecimationResult run_decimation(const DiskGrid& grid, const std::filesystem::path& workdir, std::uint64_t target,
                                const Config& config, const DecimationCheckpoints& checkpoints, StageTimer& stage,
                                const GridPart* part) {
  if (!dist::shared_job()) {
    return decimate(grid, workdir, target, config.decimate, config.grid, effective_threads(config), checkpoints);
  }
  spdlog::info("decimation over {} ranks (its level checkpoints are not kept: a killed job decimates again)",
               dist::ranks().size);
  dist::announce_work(kSharedDecimation);
  if (part) spdlog::info("the decimation's first level from the ranks' parts of the grid");
  DecimationResult d = decimate_on_ranks(&grid, workdir, target, config.decimate, config.grid, part);
  record_rank_figures(stage, d.ranks, "decimation", "points");
  return d;
}

void record_rank_figures(StageTimer& stage, const std::vector<RankFigures>& ranks, const std::string& step,
                         const std::string& points) {
  stage.count("ranks", static_cast<double>(ranks.size()));
  for (std::size_t r = 0; r < ranks.size(); ++r) {
    const RankFigures& f = ranks[r];
    const std::string rank = "rank" + std::to_string(r) + "_";
    stage.count(rank + points, static_cast<double>(f.points));
    stage.count(rank + "seconds", f.seconds);
    stage.count(rank + "peak_private_bytes", static_cast<double>(f.peak_private_bytes));
    stage.count(rank + "bytes_sent", static_cast<double>(f.bytes_sent));
    spdlog::info("{}, rank {}: {} {}, {:.2f} s, peak private {}, sent {}", step, r, f.points, points,
                 f.seconds, format_byte_size(f.peak_private_bytes), format_byte_size(f.bytes_sent));
  }
}

int serve_shared_job(const std::filesystem::path& input, const std::filesystem::path& output, const Config& config) {
  std::optional<WorkDirectory> workdir;  // made for the first step that needs it, removed at the end
  std::optional<GridPart> part;          // this rank's part of the grid, for the decimation
  std::optional<StagedOnRanks> mesh;     // this rank's part of the replayed mesh, when it stays here
  for (;;) {
    const std::string work = dist::await_work();
    if (work.empty()) return 0;  // rank 0's run is over (or it needed none of them, or failed)
    if (work == kSharedTiles) {
      serve_tiles(config.output);
      continue;
    }
    if (!workdir)
      workdir.emplace(work_directory_for(output, config).string() + ".rank-" + std::to_string(dist::ranks().rank),
                      config.run.keep_workdir);
    const std::filesystem::path dir = workdir->path();
    if (work == kSharedGrid) {
      PointStream stream(input);
      part = std::move(build_grid_on_ranks(stream, dir, dir / "grid-part", config.grid).part);
    } else if (work == kSharedOutliers) {
      if (!part) throw std::logic_error("rank 0 asked for the outliers' candidates: this rank has no part of the grid");
      outlier_candidates_on_ranks(*part, 0, 0, nullptr);
    } else if (work == kSharedDenoise) {
      std::string regions;  // rank 0's noise regions (the automatic step's)
      dist::broadcast(regions);
      pass_on_ranks(nullptr, {}, dir / "pass", config.grid, denoise_pass(config.denoise, NoiseRegions::from_bytes(regions)),
                    nullptr, nullptr, part ? &*part : nullptr);
    } else if (work == kSharedReplay) {
      replay_on_ranks(nullptr, nullptr, nullptr, dir, {}, mesh.emplace());
    } else if (work == kSharedGather) {
      if (!mesh) throw std::logic_error("rank 0 asked for the mesh's parts: this rank has none");
      gather_on_root(*mesh, dir, {}, {});
      mesh.reset();
    } else if (work == kSharedPositions) {
      if (!mesh) throw std::logic_error("rank 0 asked for the mesh's positions: this rank has no part of it");
      restore_positions_on_ranks(*mesh, input, dir, resolve_memory_budget(config.grid.memory_budget) / 4, nullptr);
    } else if (work == kSharedPly) {
      if (!mesh) throw std::logic_error("rank 0 asked for the mesh's output: this rank has no part of it");
      write_ply_on_ranks({}, *mesh, config.output);
    } else if (work == kSharedDecimation) {
      const DecimationResult d =
          decimate_on_ranks(nullptr, dir, 0, config.decimate, config.grid, part ? &*part : nullptr);
      spdlog::info("decimation done: {} iterations", d.stats.iterations);
    } else {
      throw std::logic_error("rank 0 asked for unknown work: " + work);
    }
  }
}

}  // namespace crust
