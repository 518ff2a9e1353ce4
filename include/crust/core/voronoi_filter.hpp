// Voronoi filtering (thesis 4.4, 8.5, Fig. 8.4): the primary surface is every Delaunay face
// whose dual Voronoi edge crosses, at each of its three vertices, the band of directions
// within theta of the tangent plane.
#pragma once

#include <cstdint>
#include <vector>

#include "crust/core/delaunay.hpp"
#include "crust/util/progress.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// One face mask per cell: bit i set when the face opposite local vertex i is marked.
/// A face shared by two cells is tested once and carries the same bit in both cells.
using FaceMarks = std::vector<std::uint8_t>;

/// The test at one vertex p (unit normal n) for a face with dual Voronoi edge w1-w2: the interval
/// of angles <(w1 - p, n), <(w2 - p, n)> intersects [pi/2 - theta, pi/2 + theta].
bool edge_crosses_band(const Vec3& p, const Vec3& n, const Vec3& w1, const Vec3& w2, double theta);

/// The one-sided test for a convex-hull face (its dual edge is a ray from w1 along the
/// outward face normal): with n turned to the outward side, <(p - w1, n) < pi/2 + theta.
bool ray_crosses_band(const Vec3& p, const Vec3& n, const Vec3& w1, const Vec3& outward, double theta);

/// Marks the primary surface, in parallel over cells.
FaceMarks mark_surface_faces(const std::vector<Vec3>& points, const Tetrahedra& tets,
                             const std::vector<Vec3>& centres, const std::vector<Vec3>& normals,
                             double theta_rad, Progress* progress = nullptr);

/// Number of distinct marked faces.
std::size_t count_marked_faces(const Tetrahedra& tets, const FaceMarks& marks);

/// Local index j such that neighbours[d][j] == c.
int mirror_index(const Tetrahedra& tets, CellId c, CellId d);

}  // namespace crust
