// Delaunay tetrahedronization (thesis 8.1) with CGAL's exact predicates, exported to flat
// arrays so that no other step needs CGAL types.
#pragma once

#include <array>
#include <cstddef>
#include <vector>

#include "crust/core/crust_params.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// The finite tetrahedra of a Delaunay tetrahedronization.
/// Cell c has vertices vertices[c][0..3] (positively oriented) and, opposite vertex i, the
/// neighbour neighbours[c][i], or kNone when that face lies on the convex hull.
struct Tetrahedra {
  std::vector<std::array<PointId, 4>> vertices;
  std::vector<std::array<CellId, 4>> neighbours;
  std::size_t size() const { return vertices.size(); }
};

struct DelaunayStats {
  bool parallel = false;
  std::size_t cells = 0;
  std::size_t hull_faces = 0;
};

/// Tetrahedronizes `points` (recentred coordinates, pairwise distinct). Throws
/// crust::Error (geometry) when fewer than 4 points are given or they are coplanar or
/// collinear. `threads` is the worker count the run uses (1 forces the sequential build).
Tetrahedra delaunay_tetrahedralize(const std::vector<Vec3>& points, DelaunayMode mode, int threads,
                                   DelaunayStats* stats = nullptr);

}  // namespace crust
