// Boundary filtering (thesis 9.2, Fig. 9.11): at each point p, a triangle whose two edges
// at p are both longer than m times the referential edge is deleted, with
// m = c_be + c_se |n_p . n_t|; the referential edge is the median length of the edges at p
// and at p's neighbours. When triangles are deleted their other points are filtered again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "crust/repair/repair_params.hpp"
#include "crust/util/progress.hpp"
#include "crust/util/types.hpp"
#include "crust/mesh/vertex_triangles.hpp"

namespace crust {

struct BoundaryFilterStats {
  std::size_t triangles_removed = 0;
  std::size_t points_refiltered = 0;  // stack pushes after deletions
};

/// Median length of the edges at p and at p's neighbours; 0 for a point on no triangle.
/// Triangles with removed[t] set do not count.
double referential_edge(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                        const VertexTriangles& vt, const std::vector<std::uint8_t>& removed, PointId p);

/// Filters `triangles` in place. `normals` are unit point normals (sign irrelevant).
BoundaryFilterStats boundary_filter(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                    std::vector<Triangle>& triangles, const RepairParams& params,
                                    Progress* progress = nullptr);

}  // namespace crust
