// Internal: whether the points support a patch over a hole (hole filling's sampling-gap test).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "crust/mesh/vertex_triangles.hpp"
#include "crust/util/types.hpp"

namespace crust::detail {

/// The points in cubic cells of one size, sorted by cell: "is a point within r of x".
class PointLookup {
 public:
  PointLookup(const std::vector<Vec3>& points, double cell);
  bool any_within(const Vec3& x, double r) const;

 private:
  std::uint64_t key(std::int64_t i, std::int64_t j, std::int64_t k) const;
  const std::vector<Vec3>& points_;
  double cell_;
  Vec3 low_{0, 0, 0};
  std::vector<std::uint64_t> keys_;  // sorted
  std::vector<PointId> ids_;         // in keys_'s order
};

/// The median length of up to 4096 edges spread over the triangles (0 without triangles).
double typical_edge_length(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles);

/// Whether every triangle from `first` on has its centroid and its edges' midpoints within
/// `radius` of a point: a patch over a sampling gap (points there, or a narrow slit between
/// them), not a cap over a region nobody scanned.
bool patch_supported(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles, std::size_t first,
                     const PointLookup& lookup, double radius);

/// Whether the patch (triangles from `first` on) faces the way the mesh does at its corners:
/// more than a quarter of its area in triangles whose normal agrees with the summed unit normals
/// of the mesh triangles at their three corners (`vt` are the rows before the patch). The
/// closure of an open sheet's rim, by ear cutting or in an embedding, doubles the sheet back
/// onto itself, over points everywhere, but facing against it; a cap over a gap in a curved
/// part faces like the surface at its corners even where the whole ring around it does not.
bool faces_like_its_corners(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles, std::size_t first,
                            const VertexTriangles& vt);

/// The sampling-gap test of a patch over `loop` (its triangles from `first` on): it faces like
/// the mesh at its corners (faces_like_its_corners) and is patch_supported within `support` times
/// the loop's local edge length (hole_limits.hpp; `vt` are the rows of the triangles before
/// the patch). `lookup` is built on first use, over `points` with cells
/// of twice the typical edge length, and kept for the next patch.
bool gap_patch_supported(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles, std::size_t first,
                         const VertexTriangles& vt, const std::vector<PointId>& loop, double support,
                         std::optional<PointLookup>& lookup);

}  // namespace crust::detail
