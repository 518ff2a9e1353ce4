// Internal: the steps of one decimation iteration that the single-process decimation
// (decimation.cpp) and the decimation over MPI ranks (distributed_decimation.cpp) share, so
// that both build the same merge forest bit for bit.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <system_error>
#include <vector>

#include "crust/decimate/merge_graph.hpp"
#include "crust/grid/disk_grid.hpp"
#include "crust/io/point_stream.hpp"
#include "crust/util/error.hpp"
#include "crust/util/types.hpp"
#include "io/positioned_file.hpp"

namespace crust::decimation {

/// Cells of the levels' grids, in expected spacings of the level's points: 10 gives about 20
/// points per cell on a surface (measured: 4 gave 3.4 points per cell, 2M cells for 6.9M
/// points, and the cell directory then took 44 bytes per point: 3 GiB at 100M points), few
/// enough for the nearest-neighbour queries, while the thesis's rule gives hundreds.
inline constexpr double kLevelCellSpacings = 10;

/// The sum of the points' nearest-neighbour distances, in fixed point (2^-32 of the level's
/// cell size): integers add up to the same total in any order, so the next level's cell size
/// is the same however the points were split into bricks, threads or ranks.
struct NeighbourDistanceSum {
  unsigned __int128 units = 0;
  void add(double distance, double cell) {
    const double cells = std::min(distance / cell, 1073741824.0);  // 2^30 cells: far beyond any grid
    units += static_cast<unsigned __int128>(std::llround(std::ldexp(cells, 32)));
  }
  void merge(const NeighbourDistanceSum& o) { units += o.units; }
  double value(double cell) const { return std::ldexp(static_cast<double>(units), -32) * cell; }
};

/// The expected spacing of the next level's `written` points: the mean nearest-neighbour
/// distance of this level's `n`, scaled for the sparser level (points on a surface).
inline double next_level_spacing(const NeighbourDistanceSum& sum, double cell, std::uint64_t n, std::uint64_t written) {
  const double count = static_cast<double>(std::max<std::uint64_t>(n, 1));
  return sum.value(cell) / count * std::sqrt(count / static_cast<double>(std::max<std::uint64_t>(written, 1)));
}

/// A mutually nearest pair's parent: at the centroid weighted by the original points each
/// stands for; its node relative to the first grid's origin.
struct PairMerge {
  Vec3 position;  // absolute
  GraphNode node;
};

inline PairMerge merge_pair(const Vec3& a, std::uint32_t wa, const Vec3& b, std::uint32_t wb, const Vec3& origin0) {
  const double fa = wa, fb = wb;
  const Vec3 p = (a * fa + b * fb) / (fa + fb);
  const Vec3 rel = p - origin0;
  return {p, {rel.x, rel.y, rel.z, wa + wb}};
}

/// The nearest other record of record r (ties by record number), or kNoNeighbour.
inline constexpr std::size_t kNoNeighbour = static_cast<std::size_t>(-1);

inline std::size_t nearest_other(const DiskGrid& g, std::size_t r) {
  for (const std::size_t s : g.knn(g.position(g.record(r)), 2))
    if (s != r) return s;
  return kNoNeighbour;
}

/// Empties (or creates) a level's directory. Throws crust::Error (resource) naming it.
inline void fresh_level_directory(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir, ec);
  if (ec) throw resource_error(dir.string() + ": cannot create a decimation level directory (" + ec.message() + ")");
}

/// The leaves of the merge graph: the first grid's records (node r is record r), weight 1.
inline void write_leaves(const DiskGrid& g, const io::PositionedFile& nodes) {
  std::vector<GraphNode> chunk;
  for (std::size_t first = 0; first < g.size(); first += PointStream::kBatchSize) {
    const std::size_t count = std::min(PointStream::kBatchSize, g.size() - first);
    chunk.clear();
    for (std::size_t r = first; r < first + count; ++r) {
      const Vec3 rel = g.record(r).position() - g.origin();
      chunk.push_back({rel.x, rel.y, rel.z, 1});
    }
    nodes.write_at(chunk.data(), chunk.size() * sizeof(GraphNode), first * sizeof(GraphNode));
  }
}

}  // namespace crust::decimation
