// Triangle-fan filtering (thesis 9.1, Figs. 9.2-9.5). The triangles around each point form
// a graph (nodes = triangles, links = shared edges through the point). Accepted: one cycle
// through every node (a full fan) or a single triangle. One cycle plus other triangles: the
// others go. Only subfans (no cycle): projected onto the plane of the point's normal, a lone
// subfan whose angles at the point sum to less than 2 pi stays, above 2 pi triangles are
// deleted from one end until the sum is below; of several subfans the one with the largest
// angle sum stays.
#pragma once

#include <cstddef>
#include <vector>

#include "crust/util/progress.hpp"
#include "crust/util/types.hpp"

namespace crust {

struct FanFilterStats {
  std::size_t extra_triangles_removed = 0;    // not on the point's cycle
  std::size_t overlap_triangles_removed = 0;  // from a lone subfan above 2 pi
  std::size_t subfan_triangles_removed = 0;   // from all subfans but the largest
};

/// Filters `triangles` in place. `normals` are unit point normals (sign irrelevant).
FanFilterStats fan_filter(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                          std::vector<Triangle>& triangles, Progress* progress = nullptr);

}  // namespace crust
