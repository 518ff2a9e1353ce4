// The mesh queries: boundary edges (in parallel over the vertices) and fold-overs.
#include "crust/mesh/mesh_queries.hpp"

#include <functional>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "mesh/fold_test.hpp"

namespace crust {

std::size_t count_boundary_edges(const std::vector<Triangle>& triangles, std::size_t vertex_count) {
  const VertexTriangles vt = vertex_triangles(triangles, vertex_count);
  return tbb::parallel_reduce(
      tbb::blocked_range<PointId>(0, static_cast<PointId>(vertex_count), 8192), std::size_t{0},
      [&](const auto& r, std::size_t boundary) {
        for (PointId a = r.begin(); a != r.end(); ++a) boundary_edges_at(triangles, vt, a, [&](PointId, FaceId) { ++boundary; });
        return boundary;
      },
      std::plus<>());
}

std::vector<FaceId> folded_triangles(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                                     const VertexTriangles& vt) {
  std::vector<FaceId> folded;
  for (FaceId t = 0; t < triangles.size(); ++t) {
    if (detail::folded_among(points, triangles, t, [&](PointId a) { return vt.of(a); })) folded.push_back(t);
  }
  return folded;
}

std::vector<FaceId> fold_over_triangles(const Mesh& mesh) {
  return folded_triangles(mesh.vertices, mesh.triangles, vertex_triangles(mesh.triangles, mesh.vertices.size()));
}

}  // namespace crust
