// Input preparation: recentre in double on the bounding-box centre (huge georeferenced
// offsets lose no precision), merge exact duplicates while remembering their file
// indices, put the points in a spatial (Morton) order, and reject sets that cannot be
// tetrahedronized.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "crust/util/types.hpp"

namespace crust {

struct PreparedPoints {
  Vec3 origin;                                 // add to positions for file coordinates
  std::vector<Vec3> positions;                 // distinct points, recentred, in Morton order
  std::vector<std::uint64_t> input_index;      // file index of each distinct point (first occurrence)
  std::vector<std::pair<std::uint64_t, PointId>> duplicates;  // (file index, point it merged into)
};

/// Throws crust::Error (input) naming `source` when there are no points or fewer than 4
/// distinct ones.
PreparedPoints prepare_points(const PointCloud& cloud, const std::string& source);

}  // namespace crust
