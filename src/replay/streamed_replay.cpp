// The streamed replay (see streamed_replay.hpp), as a whole or in parts (border_replay.hpp).
#include "crust/replay/streamed_replay.hpp"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "crust/decimate/merge_graph.hpp"
#include "crust/util/error.hpp"
#include "replay/border_replay.hpp"
#include "replay/replay_setup.hpp"
#include "replay/streamed_run.hpp"

namespace crust {

StagedMesh replay_streamed(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                           const std::filesystem::path& vertices_file, const std::filesystem::path& faces_file,
                           const StreamedReplayParams& params, ReplayStats* stats_out, StreamedReplayStats* streamed,
                           const std::vector<std::uint64_t>* left_out, const StreamedReplayCheckpoints& checkpoints) {
  replay::StreamedSetup setup(reduced, decimation, left_out);
  replay::StreamedState state;  // fresh, or a checkpoint's (load_streamed_state logs it)
  if (!checkpoints.resume_from.empty())
    replay::load_streamed_state(checkpoints.resume_from, state, setup.table.m.vertices(), setup.table.m.triangles());
  StagedMeshWriter out(vertices_file, faces_file, state.regions_done > 0 ? &state.staged : nullptr);
  replay::StreamedReplay replay(setup.table.m, setup.graph, decimation.merges, decimation.leaves, grid.origin(),
                                [&grid](std::uint64_t leaf) { return grid.record(leaf).index; }, out, params,
                                std::move(state));
  replay.run(checkpoints);
  StagedMesh staged = out.finish();
  const replay::RunTotals totals = replay.totals();
  replay::report_replay(staged, setup, totals, decimation, left_out, stats_out);
  if (streamed) {
    *streamed = {};
    streamed->regions = replay.regions();
    streamed->walled_splits = totals.walled;
    streamed->peak_vertices_in_memory = totals.peak_vertices;
    streamed->peak_triangles_in_memory = totals.peak_triangles;
  }
  return staged;
}

StagedMesh replay_streamed_in_parts(const Mesh& reduced, const DecimationResult& decimation, const DiskGrid& grid,
                                    const std::filesystem::path& vertices_file,
                                    const std::filesystem::path& faces_file, std::uint32_t parts,
                                    const StreamedReplayParams& params, ReplayStats* stats_out,
                                    StreamedReplayStats* streamed, const std::vector<std::uint64_t>* left_out) {
  if (parts <= 1) return replay_streamed(reduced, decimation, grid, vertices_file, faces_file, params, stats_out, streamed, left_out);
  replay::StreamedSetup setup(reduced, decimation, left_out);
  const replay::PartsInput in{setup.table.m, setup.graph, decimation.merges, decimation.leaves, grid.origin(),
                              [&grid](std::uint64_t leaf) { return grid.record(leaf).index; }, params};
  std::vector<std::uint32_t> region_of;
  const std::vector<std::uint32_t> starts = replay::region_starts(setup.table.m, params.region_points, region_of);
  const std::vector<std::uint32_t> cuts = replay::part_cuts(setup.table.m, starts, parts);
  StagedMeshWriter out(vertices_file, faces_file);
  std::vector<replay::Remainder> remainders;
  std::vector<std::uint64_t> offsets;
  replay::RunTotals totals;
  for (std::uint32_t p = 0; p < parts; ++p) {
    const std::filesystem::path v = vertices_file.string() + ".part", f = faces_file.string() + ".part";
    replay::PartResult part = replay::replay_part(in, cuts, p, v, f);
    offsets.push_back(out.vertices());
    append_staged_mesh(out, part.staged);
    remainders.push_back(std::move(part.remainder));
    totals += part.totals;
    std::filesystem::remove(v);
    std::filesystem::remove(f);
  }
  const auto regions = static_cast<std::uint32_t>(starts.size() - 1);
  const replay::RunTotals border = replay::replay_border(in, regions, remainders, offsets, out);
  totals += border;
  StagedMesh staged = out.finish();
  replay::report_replay(staged, setup, totals, decimation, left_out, stats_out);
  if (streamed) {
    *streamed = {};
    replay::record_parts(*streamed, regions, parts, totals, border);
  }
  return staged;
}

}  // namespace crust
