#include "crust/mesh/vertex_triangles.hpp"

namespace crust {

VertexTriangles vertex_triangles(const std::vector<Triangle>& triangles, std::size_t vertex_count) {
  VertexTriangles vt;
  vt.offsets.assign(vertex_count + 1, 0);
  for (const Triangle& t : triangles)
    for (PointId p : t) ++vt.offsets[p + 1];
  for (std::size_t v = 0; v < vertex_count; ++v) vt.offsets[v + 1] += vt.offsets[v];
  vt.tris.resize(vt.offsets[vertex_count]);
  std::vector<std::size_t> fill(vt.offsets.begin(), vt.offsets.end() - 1);
  for (FaceId t = 0; t < triangles.size(); ++t)
    for (PointId p : triangles[t]) vt.tris[fill[p]++] = t;
  return vt;
}

}  // namespace crust
