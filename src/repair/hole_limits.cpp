// The hole filling's loop classification: local edge lengths and hole sizes.
#include "repair/hole_limits.hpp"

#include <algorithm>

namespace crust::detail {

// A loop's local edge length: the lower-quartile length of the mesh's edges at its points (a
// quartile, not the median: long triangles that still hang over a large hole must not
// inflate it). 0 when its points have no edges.
double local_edge_length(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                         const VertexTriangles& vt, const std::vector<PointId>& loop) {
  std::vector<double> lengths;
  for (const PointId v : loop)
    for (const FaceId t : vt.of(v))
      for (const PointId q : triangles[t])
        if (q != v) lengths.push_back(norm(points[q] - points[v]));
  if (lengths.empty()) return 0;
  const auto quartile = lengths.begin() + static_cast<std::ptrdiff_t>(lengths.size() / 4);
  std::nth_element(lengths.begin(), quartile, lengths.end());
  return *quartile;
}

// A loop's length in local edge lengths, its perimeter over local_edge_length. A few long
// edges (the rim of an open surface where the boundary filter left long triangles) make a
// boundary, not a small hole.
double length_in_local_edges(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                             const VertexTriangles& vt, const std::vector<PointId>& loop) {
  double perimeter = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) perimeter += norm(points[loop[(i + 1) % loop.size()]] - points[loop[i]]);
  const double edge = local_edge_length(points, triangles, vt, loop);
  return edge > 0 ? perimeter / edge : 0;
}

/// A loop of at most max_edges edges and, `by_length`, at most max_edges local edges long.
bool is_hole(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles, const VertexTriangles& vt,
             const std::vector<PointId>& loop, std::size_t max_edges, bool by_length) {
  return loop.size() <= max_edges &&
         (!by_length || length_in_local_edges(points, triangles, vt, loop) <= static_cast<double>(max_edges));
}

}  // namespace crust::detail
