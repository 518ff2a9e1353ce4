// Points decimation of large data (thesis 7.3) recording the merge graph (12.1): every
// iteration finds the exact nearest neighbour of every point through the grid, brick by
// brick in parallel, and merges each mutually nearest pair into one point at the centroid
// weighted by the original points each stands for; unpaired points carry over. Each level's
// points are a new disk-backed grid, so memory stays within the budget for any input size.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "crust/decimate/decimate_params.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// What the decimation did (the report's stage "decimate").
struct DecimationStats {
  std::uint64_t points_before = 0, points_after = 0, target = 0, iterations = 0, merges = 0;
  template <class F>
  void each(F&& f) const {
    f("points_before", points_before), f("points_after", points_after), f("target", target);
    f("iterations", iterations), f("merges", merges);
  }
};

/// One rank's share of a decimation over the ranks of an MPI job (the report's figures).
struct RankFigures {
  std::uint64_t points = 0;  // of the first level, owned by the rank
  double seconds = 0;
  std::uint64_t peak_private_bytes = 0, bytes_sent = 0;  // over the decimation; sent to other ranks
};

struct DecimationResult {
  /// The reduced points: absolute positions; input_index is each one's index in reduced_nodes.
  PointCloud reduced;
  std::vector<NodeId> reduced_nodes;  // the merge-graph node of each reduced point
  std::uint64_t leaves = 0;  // = grid.size(); leaf id r is grid record r
  std::size_t iterations = 0;
  std::filesystem::path merges, nodes;  // merges.bin, nodes.bin in the work directory
  DecimationStats stats;
  std::vector<RankFigures> ranks;  // decimate_on_ranks: every rank's, on rank 0
};

/// Where a decimation stands after a complete iteration, enough to continue from there: the
/// files it had then are merges.bin (its first merges_bytes), nodes.bin (next_id nodes) and
/// the current level's grid in `level_directory`.
struct DecimationLevel {
  std::size_t iterations = 0;
  std::uint64_t next_id = 0, merges_bytes = 0;
  std::string level_directory;  // relative to the work directory
  bool stopped = false;         // the iteration merged nothing: the decimation ends there
};

/// A decimation's checkpoints (resume after a crash): `level_done` is called after every
/// complete iteration, once its level grid is built and the previous one removed;
/// `resume_from` continues a decimation from such a level.
struct DecimationCheckpoints {
  std::function<void(const DecimationLevel&)> level_done;
  std::optional<DecimationLevel> resume_from;
};

/// Decimates the points of `grid` (built in `workdir`) until at most `target` remain, or
/// params.max_iterations have run. Level grids go to `workdir`/level-*, removed as soon as the
/// next level exists.
DecimationResult decimate(const DiskGrid& grid, const std::filesystem::path& workdir, std::uint64_t target,
                          const DecimateParams& params, const GridParams& grid_params, int threads,
                          const DecimationCheckpoints& checkpoints = {});

/// This rank's part of an input grid built over the ranks (build_grid_on_ranks): the records
/// of the cells it owns, which are the whole grid's records from `first` on.
struct GridPart {
  DiskGrid grid;
  std::uint64_t first = 0;
};

/// decimate() over the ranks of an MPI job (crust/dist): every rank calls it, rank 0 with the
/// grid (`grid`; nullptr on the others) and `target`, each with its own (node-local) work
/// directory. Each rank takes the cells of a Morton range of every level with a halo around
/// them, so the work and the level files are split over the ranks; the merge graph,
/// the nodes and the reduced points, on rank 0, are decimate()'s byte for byte. The other
/// ranks get the stats only. Not resumable within (a killed job decimates again). With `part`
/// on rank 0 (`grid` built over the ranks, unchanged since), every rank passes its own part and
/// the first level's records go from the parts to their owners and halos: rank 0 does not
/// send its grid (the same forest).
DecimationResult decimate_on_ranks(const DiskGrid* grid, const std::filesystem::path& workdir, std::uint64_t target,
                                   const DecimateParams& params, const GridParams& grid_params,
                                   const GridPart* part = nullptr);

}  // namespace crust
