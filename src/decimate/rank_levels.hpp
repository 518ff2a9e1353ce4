// Internal: a decimation level spread over the ranks of an MPI job (distributed_decimation.cpp):
// where a level's points come from, and this rank's part of it: the records of its own cells
// and of the cells within the halo width around them, in the whole level grid's order.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "crust/decimate/decimation.hpp"
#include "crust/grid/disk_grid.hpp"
#include "decimate/rank_partition.hpp"

namespace crust::decimation {

/// A level point on its way to its owner and to the ranks that hold it as halo.
struct RankPoint {
  double x, y, z;
  std::uint64_t node;
  std::uint32_t weight, unused;
};

/// Where a level comes from: rank 0's input grid (the first level), or every rank's level
/// file (RankPoints, the ranks' files in rank order being the level in order).
struct LevelSource {
  const DiskGrid* grid = nullptr;  // the first level, on rank 0 (nullptr on the others)
  const GridPart* part = nullptr;  // the first level: this rank's part of it, on every rank, when rank 0 has one
  bool first = true;
  std::filesystem::path file;      // later levels
  std::uint64_t count = 0;         // this rank's points of a later level
  GridGeometry geometry;           // the whole level grid's cells
  Bounds bounds;                   // later levels: what build_within needs for them
  GridParams params;               // later levels: with the cell size
};

/// This rank's part of a level.
struct RankLevel {
  std::optional<DiskGrid> grid;      // owned and halo records
  std::vector<std::uint64_t> node;   // merge-graph node by record
  std::vector<std::uint32_t> weight; // original points by record
  std::size_t own_first = 0, own_last = 0;  // the owned records
  RankCuts cuts;
  GridGeometry geometry;
  int width = 0;  // halo width in cells
  std::size_t owned() const { return own_last - own_first; }
};

/// The geometry build_within gives a level of points in `bounds` with `cell` (DiskGrid::build's rule).
GridGeometry level_geometry(const Bounds& bounds, double cell);

/// Sends the level's points to their owners and halo ranks and builds this rank's part in
/// `dir` (emptied first). Collective.
RankLevel distribute_level(const LevelSource& source, int width, const std::filesystem::path& dir,
                           std::uint64_t per_round);

}  // namespace crust::decimation
