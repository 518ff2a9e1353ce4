#include "crust/mesh/vertex_triangles.hpp"

#include <algorithm>

#include "mesh/fold_test.hpp"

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

void update_vertex_triangles(VertexTriangles& vt, const std::vector<Triangle>& triangles,
                             const std::vector<std::pair<FaceId, Triangle>>& replaced, std::size_t first_new) {
  std::vector<FaceId> faces;  // those that changed
  std::vector<PointId> vertices;  // whose rows may change: the old and new corners of those faces
  for (const auto& [f, old] : replaced) {
    faces.push_back(f);
    vertices.insert(vertices.end(), old.begin(), old.end());
  }
  for (std::size_t f = first_new; f < triangles.size(); ++f) faces.push_back(static_cast<FaceId>(f));
  for (const FaceId f : faces) vertices.insert(vertices.end(), triangles[f].begin(), triangles[f].end());
  std::sort(vertices.begin(), vertices.end());
  vertices.erase(std::unique(vertices.begin(), vertices.end()), vertices.end());
  if (vt.changed.empty()) vt.changed.assign(vt.offsets.size() - 1, 0);
  for (const PointId p : vertices) {
    const std::span<const FaceId> current = vt.of(p);
    std::vector<FaceId> row;
    for (const FaceId f : current)
      if (detail::has_vertex(triangles[f], p)) row.push_back(f);
    for (const FaceId f : faces)
      if (detail::has_vertex(triangles[f], p) && std::find(current.begin(), current.end(), f) == current.end()) row.push_back(f);
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    if (vt.changed[p] == 0) {
      vt.changed_rows.push_back(std::move(row));
      vt.changed[p] = static_cast<std::uint32_t>(vt.changed_rows.size());
    } else {
      vt.changed_rows[vt.changed[p] - 1] = std::move(row);
    }
  }
}

}  // namespace crust
