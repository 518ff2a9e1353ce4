// Internal: which boundary loops the hole filling treats as holes, sampling-gap candidates or
// boundaries (thesis 9.3, and the closed-object rules of docs/DESIGN.md).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "crust/util/types.hpp"
#include "crust/mesh/vertex_triangles.hpp"
#include "mesh/union_find.hpp"

namespace crust::detail {

/// A loop's local edge length: the lower-quartile length of the mesh's edges at its points (a
/// quartile, not the median: long triangles that still hang over a large hole must not
/// inflate it). 0 when its points have no edges.
double local_edge_length(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                         const VertexTriangles& vt, const std::vector<PointId>& loop);

/// A loop's perimeter over its local_edge_length (0 without edges).
double length_in_local_edges(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                             const VertexTriangles& vt, const std::vector<PointId>& loop);

/// A loop of at most max_edges edges and, `by_length`, at most max_edges local edges long.
bool is_hole(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles, const VertexTriangles& vt,
             const std::vector<PointId>& loop, std::size_t max_edges, bool by_length);

/// The largest hole of a component: max_edges, or `closed_fraction` times the square root of
/// the component's triangle count when that is more. On a surface that is closed but for its
/// holes, a sampling gap is small against the whole (a hole of 50-200 edges in 10^5-10^6
/// triangles), where the rim of an open scan, a terrain or a vase, or a large punched hole, is
/// more than about a square root (1.6 sqrt(T) for a hemisphere's rim, 2.8 for a square's).
class HoleLimits {
 public:
  HoleLimits(const std::vector<Triangle>& triangles, std::size_t vertex_count, std::size_t max_edges,
             double closed_fraction, double gap_fraction = 0)
      : sets_(vertex_count), size_(vertex_count, 0), max_edges_(max_edges), fraction_(closed_fraction),
        gap_fraction_(gap_fraction) {
    if (!(fraction_ > 0) && !(gap_fraction_ > 0)) return;
    for (const Triangle& t : triangles) sets_.unite(t[0], t[1]), sets_.unite(t[0], t[2]);
    for (const Triangle& t : triangles) ++size_[sets_.find(t[0])];
  }
  std::size_t of(PointId v) {
    if (!(fraction_ > 0)) return max_edges_;
    const double by_size = fraction_ * std::sqrt(static_cast<double>(size_[sets_.find(v)]));
    return std::max(max_edges_, static_cast<std::size_t>(by_size));
  }
  /// The largest sampling-gap candidate: gap_fraction times the square root of the
  /// component's triangle count (0 when off).
  std::size_t gap_of(PointId v) {
    if (!(gap_fraction_ > 0)) return 0;
    return static_cast<std::size_t>(gap_fraction_ * std::sqrt(static_cast<double>(size_[sets_.find(v)])));
  }

 private:
  UnionFind sets_;
  std::vector<std::uint32_t> size_;
  std::size_t max_edges_;
  double fraction_;
  double gap_fraction_;
};

}  // namespace crust::detail
