// Voronoi dualization (thesis 8.2): the Voronoi vertices are the circumcentres of the
// Delaunay cells; each point's Voronoi cell is bounded by the circumcentres of its cells.
#pragma once

#include <cstddef>
#include <vector>

#include "crust/core/delaunay.hpp"
#include "crust/util/progress.hpp"
#include "crust/util/types.hpp"

namespace crust {

struct CircumcentreStats {
  std::size_t long_double_cells = 0;  // ill-conditioned in double, recomputed in long double
  std::size_t exact_cells = 0;        // nearly flat, recomputed with exact arithmetic
};

/// Circumcentre of one tetrahedron, computed robustly: plain double when well conditioned,
/// long double or exact arithmetic (CGAL) for nearly flat cells. `level` (optional)
/// receives 0, 1 or 2 for the arithmetic used.
Vec3 robust_circumcentre(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, int* level = nullptr);

/// Circumcentres of all finite cells, in parallel.
std::vector<Vec3> circumcentres(const std::vector<Vec3>& points, const Tetrahedra& tets,
                                CircumcentreStats* stats = nullptr, Progress* progress = nullptr);

/// For every point, the cells incident to it (compressed rows: cells of point p are
/// cells[offsets[p] .. offsets[p+1])).
struct PointCells {
  std::vector<std::size_t> offsets;
  std::vector<CellId> cells;
};
PointCells incident_cells(std::size_t point_count, const Tetrahedra& tets);

/// The face of cell `c` opposite its local vertex `i`, as three point ids.
inline Triangle cell_face(const Tetrahedra& tets, CellId c, int i) {
  const auto& v = tets.vertices[c];
  return {v[(i + 1) & 3], v[(i + 2) & 3], v[(i + 3) & 3]};
}

}  // namespace crust
