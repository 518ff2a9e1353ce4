// Stray clusters are outliers, not surfaces: after the repair, a connected component with a
// handful of vertices, in a mesh that also has a component many times its size, is removed
// (its points are reported as stray, never a reason to fail).
#pragma once

#include <cstddef>
#include <vector>

#include "crust/util/types.hpp"

namespace crust {

struct StrayComponentStats {
  std::size_t components = 0;  // connected components (by shared vertices) before
  std::size_t removed = 0;     // components removed
  std::size_t vertices = 0;    // their vertices
  std::size_t triangles = 0;   // their triangles
};

/// Components are edge-connected (a flap hanging from the surface at one vertex is one of its
/// own: outliers attached so made 5 of a noisy dragon's 6 components). Removes every
/// component with fewer than `max_vertices` vertices while the largest
/// component has at least 10 times as many. With `points`, also every component of less than
/// 1% of the largest's vertices whose median edge is over 8 times the largest's: outliers
/// scattered in space, triangulated among themselves (1% outliers left 2 such components of
/// 30-40 vertices on the bunny, edges a thirteenth of the diagonal: F@0.5% 0.957 for 0.998).
/// Triangle order is kept otherwise. With `stray_vertices`, appends the removed components'
/// vertices that no kept triangle uses to it (in order).
StrayComponentStats remove_stray_components(std::vector<Triangle>& triangles, std::size_t vertex_count,
                                            std::size_t max_vertices, std::vector<PointId>* stray_vertices = nullptr,
                                            const std::vector<Vec3>* points = nullptr);

}  // namespace crust
