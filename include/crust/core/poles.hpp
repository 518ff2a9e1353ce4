// Poles (thesis 8.3, Fig. 8.1) and average normals (8.4).
#pragma once

#include <span>
#include <vector>

#include "crust/core/crust_params.hpp"
#include "crust/core/delaunay.hpp"
#include "crust/util/progress.hpp"
#include "crust/util/types.hpp"
#include "crust/core/voronoi.hpp"

namespace crust {

struct Poles {
  Vec3 positive;              // vector p+ - p; for a hull point the outward direction (unit)
  bool positive_at_infinity = false;
  Vec3 negative;              // vector p- - p (zero when there is none)
  bool has_negative = false;
};

/// Poles of point `p` from the Voronoi vertices of its cell. `hull_direction` is the sum of
/// the outward normals of the convex-hull faces at p (zero for interior points): the
/// Voronoi cell of a hull point is unbounded and its positive pole lies at infinity in
/// that direction (Amenta et al.).
Poles find_poles(const Vec3& p, std::span<const Vec3> voronoi_vertices, const Vec3& hull_direction);

/// 8.4: the sum of the vectors from p to every Voronoi vertex in the positive pole's
/// half-space, unnormalized so that far vertices weigh more; returned normalized. A pole at
/// infinity outweighs every finite vertex, so for hull points this is the pole direction.
Vec3 average_normal(const Vec3& p, std::span<const Vec3> voronoi_vertices, const Poles& poles);

/// Unit normal estimate of every point (its sign follows the positive pole), in parallel.
std::vector<Vec3> estimate_normals(const std::vector<Vec3>& points, const Tetrahedra& tets,
                                   const std::vector<Vec3>& centres, const PointCells& incidence,
                                   NormalMethod method, Progress* progress = nullptr);

/// Outward unit normal of the face of cell c opposite local vertex i (used for hull faces).
Vec3 outward_face_normal(const std::vector<Vec3>& points, const Tetrahedra& tets, CellId c, int i);

}  // namespace crust
