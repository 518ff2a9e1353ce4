// The replay over the ranks of a shared job as the pipeline runs it (run_stages.hpp): the
// other ranks called in for replay_on_ranks, which leaves the parts on them; their exact
// positions restored on every rank; and, when rank 0 writes the output, the parts gathered
// on it into the staged mesh of one process replaying in as many parts.
#include <spdlog/spdlog.h>

#include "crust/dist/collectives.hpp"
#include "crust/dist/ranks.hpp"
#include "pipeline/run_stages.hpp"
#include "pipeline/replay_checkpoints.hpp"

namespace crust {

StagedOnRanks replay_parts_on_ranks(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                                    const std::filesystem::path& workdir, const std::vector<std::uint64_t>& stray,
                                    const StreamedReplayParams& params, StageTimer& stage, ReplayStats& stats,
                                    StreamedReplayStats& streamed) {
  spdlog::info("replay in parts over {} ranks (not resumable inside: a killed job replays again)", dist::ranks().size);
  dist::announce_work(kSharedReplay);
  std::vector<RankFigures> ranks;
  StagedOnRanks mesh;
  replay_on_ranks(&reduced, &decimation, &grid, workdir, params, mesh, &stats, &streamed, &stray, &ranks);
  record_rank_figures(stage, ranks, "replay", "vertices");
  for (std::size_t r = 0; r < streamed.part_seconds.size(); ++r)
    stage.count("rank" + std::to_string(r) + "_part_seconds", streamed.part_seconds[r]);
  stage.count("share_seconds", streamed.share_seconds);
  stage.count("remainders_seconds", streamed.gather_seconds);
  stage.count("border_seconds", streamed.border_seconds);
  stage.count("border_vertices", static_cast<double>(streamed.border_vertices));
  stage.count("deferred_splits", static_cast<double>(streamed.deferred_splits));
  return mesh;
}

void positions_on_ranks_stage(StagedOnRanks& mesh, const std::filesystem::path& input,
                              const std::filesystem::path& workdir, std::uint64_t window_bytes, StageTimer& stage) {
  dist::announce_work(kSharedPositions);
  std::vector<RankFigures> ranks;
  const std::uint64_t set = restore_positions_on_ranks(mesh, input, workdir, window_bytes, &ranks);
  record_rank_figures(stage, ranks, "input positions", "vertices");
  stage.count("vertices", static_cast<double>(set));
}

StagedMesh gather_parts_stage(const StagedOnRanks& mesh, const std::filesystem::path& workdir, StageTimer& stage) {
  dist::announce_work(kSharedGather);
  double gather = 0, concatenate = 0;
  StagedMesh staged = gather_on_root(mesh, workdir, workdir / detail::kStagedVerticesFile,
                                     workdir / detail::kStagedFacesFile, &gather, &concatenate);
  stage.count("gather_seconds", gather);
  stage.count("concatenate_seconds", concatenate);
  spdlog::info("the parts of the mesh gathered on rank 0 in {:.2f} s, concatenated in {:.2f} s", gather, concatenate);
  return staged;
}

}  // namespace crust
