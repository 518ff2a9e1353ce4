// Keeps one fan per vertex.
#include "crust/mesh/pinched_vertices.hpp"

#include <algorithm>

#include "crust/mesh/vertex_triangles.hpp"
#include "mesh/vertex_fans.hpp"

namespace crust {
namespace {

// Marks for removal the triangles of every fan of v but the largest; triangles sharing an
// edge through v (a second common corner) belong to one fan. Returns how many it marked.
struct Scratch {
  std::vector<FaceId> around;
  std::vector<int> label, size;
};

std::size_t drop_small_fans(const std::vector<Triangle>& tris, const VertexTriangles& vt, PointId v,
                            std::vector<std::uint8_t>& removed, Scratch& scratch) {
  auto& around = scratch.around;
  around.clear();
  for (FaceId t : vt.of(v))
    if (!removed[t]) around.push_back(t);
  if (around.size() < 2) return 0;
  auto &label = scratch.label, &size = scratch.size;
  const int keep = mesh::label_fans(tris, around, v, label, size);
  if (size[keep] == static_cast<int>(around.size())) return 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < around.size(); ++i)
    if (label[i] != keep) removed[around[i]] = 1, ++n;
  return n;
}

}  // namespace

std::size_t remove_pinched_fans(std::vector<Triangle>& triangles, std::size_t vertex_count,
                                const std::vector<PointId>* only) {
  if (only && only->empty()) return 0;
  const VertexTriangles vt = vertex_triangles(triangles, vertex_count);
  std::vector<std::uint8_t> removed(triangles.size(), 0);
  std::vector<PointId> suspects;
  if (only) {
    suspects = *only;
  } else {
    suspects.resize(vertex_count);
    for (PointId v = 0; v < vertex_count; ++v) suspects[v] = v;
  }
  std::size_t total = 0;
  Scratch scratch;
  while (!suspects.empty()) {
    std::vector<PointId> next;
    for (const PointId v : suspects) {
      const std::size_t before = total;
      total += drop_small_fans(triangles, vt, v, removed, scratch);
      if (total == before) continue;
      // Removing triangles may split the fans of their other corners.
      for (FaceId t : vt.of(v))
        if (removed[t])
          for (PointId p : triangles[t])
            if (p != v) next.push_back(p);
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    suspects = std::move(next);
  }
  if (total) {
    std::size_t out = 0;
    for (FaceId t = 0; t < triangles.size(); ++t)
      if (!removed[t]) triangles[out++] = triangles[t];
    triangles.resize(out);
  }
  return total;
}

}  // namespace crust
