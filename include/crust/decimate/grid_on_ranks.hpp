// The input grid of an MPI job built by all its ranks from their own shares of the file
// (src/decimate/grid_on_ranks.cpp): no rank reads or sorts the whole input.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "crust/decimate/decimation.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/io/point_stream.hpp"

namespace crust {

struct GridOnRanks {
  std::optional<DiskGrid> grid;  // rank 0: the whole grid; nothing on the others
  std::uint64_t points_in_file = 0, dropped_nonfinite = 0;  // of the whole file
  std::vector<RankFigures> ranks;  // rank 0: every rank's (points: the records of its cells)
  std::optional<GridPart> part;    // every rank's own part, kept in part_dir
};

/// Collective: every rank of a shared job calls it with the same input and parameters.
/// 1. Every rank reads its share of `stream` (ReadShare: binary PLY and LAS by record,
///    text by lines) into `part_dir`, once; the file indices follow from the shares' record
///    counts.
/// 2. The bounding box, the point count and the cell size (DiskGrid::build's rule, its
///    occupancy censuses counted over all ranks) are the whole file's.
/// 3. Every rank owns a Morton range of the cells, balanced by point count, receives the
///    points of its cells from every share and builds that part of the grid in `part_dir`.
/// 4. Rank 0 gathers the parts in rank order into `workdir`: DiskGrid::build's grid of the
///    whole file (its records and cells; the records' padding bytes are not set), and every
///    rank keeps its part in `part_dir` (for the decimation's first level).
/// A malformed input (any share) or a coordinate beyond the outputs' float32 range fails on
/// rank 0 with the error one process gives; the other ranks then return no grid.
GridOnRanks build_grid_on_ranks(PointStream& stream, const std::filesystem::path& workdir,
                                const std::filesystem::path& part_dir, const GridParams& params);

}  // namespace crust
