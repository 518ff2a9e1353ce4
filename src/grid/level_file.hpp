// Internal: a stage's output points on their way to the next grid (decimation levels,
// preprocessing steps): records of absolute double position and an index, appended with
// pwrite in a deterministic order, then streamed into DiskGrid::build from a mapping.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "crust/grid/disk_grid.hpp"
#include "crust/io/point_stream.hpp"
#include "io/mapped_file.hpp"

namespace crust::grid {

struct LevelPoint {
  double x, y, z;
  std::uint64_t index;  // merge graph node (decimation) or file index (preprocessing)
};

/// The points of a mapped level file as a grid source (batches of PointStream::kBatchSize),
/// `index_base` added to their indices.
inline DiskGrid::Scan level_scan(const io::MappedFile& file, std::uint64_t index_base = 0) {
  return [&file, index_base](const PointStream::Visitor& visit) {
    const auto* pts = static_cast<const LevelPoint*>(file.data());
    const std::size_t n = file.size() / sizeof(LevelPoint);
    std::vector<Vec3> pos;
    std::vector<std::uint64_t> ids;
    for (std::size_t first = 0; first < n; first += PointStream::kBatchSize) {
      const std::size_t count = std::min(PointStream::kBatchSize, n - first);
      pos.resize(count);
      ids.resize(count);
      for (std::size_t i = 0; i < count; ++i) {
        pos[i] = {pts[first + i].x, pts[first + i].y, pts[first + i].z};
        ids[i] = pts[first + i].index + index_base;
      }
      visit(PointBatch{pos, ids});
    }
  };
}

}  // namespace crust::grid
