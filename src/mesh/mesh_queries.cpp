// The mesh queries: boundary edges (in parallel over the vertex-triangle rows) and fold-overs.
#include "crust/mesh/mesh_queries.hpp"

#include <functional>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "mesh/fold_test.hpp"

namespace crust {

std::size_t count_boundary_edges(const std::vector<Triangle>& triangles, std::size_t vertex_count) {
  const VertexTriangles vt = vertex_triangles(triangles, vertex_count);
  return tbb::parallel_reduce(
      tbb::blocked_range<FaceId>(0, static_cast<FaceId>(triangles.size()), 8192), std::size_t{0},
      [&](const auto& r, std::size_t boundary) {
        for (FaceId t = r.begin(); t != r.end(); ++t)
          for (int k = 0; k < 3; ++k) {
            const PointId a = triangles[t][k], b = triangles[t][(k + 1) % 3];
            bool shared = false;
            for (const FaceId s : vt.of(a)) {
              const Triangle& o = triangles[s];
              shared |= s != t && (o[0] == b || o[1] == b || o[2] == b);
            }
            boundary += !shared;
          }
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
