// Non-manifold edges and pinched vertices repaired before an output is written (make_manifold.hpp).
#include "crust/mesh/make_manifold.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "crust/mesh/vertex_triangles.hpp"
#include "mesh/half_edges.hpp"
#include "mesh/vertex_fans.hpp"

namespace crust {

namespace {

/// Removes the triangles beyond two on each edge of three or more; returns the edges.
std::size_t remove_extra_triangles(std::vector<Triangle>& triangles, std::size_t& removed) {
  const std::vector<detail::HalfEdge> h = detail::sorted_half_edges(triangles);
  std::vector<std::uint8_t> drop(triangles.size(), 0);
  std::vector<detail::HalfEdge> live;  // of one edge, triangles not dropped at another edge yet
  std::size_t edges = 0;
  for (std::size_t first = 0; first < h.size();) {
    std::size_t last = first;
    while (last < h.size() && h[last].key == h[first].key) ++last;
    live.clear();
    for (std::size_t u = first; u < last; ++u)
      if (!drop[h[u].face]) live.push_back(h[u]);
    if (live.size() > 2) {
      ++edges;
      std::sort(live.begin(), live.end(), [](const auto& x, const auto& y) { return x.face < y.face; });
      std::size_t partner = 1;
      for (std::size_t i = 1; i < live.size(); ++i)
        if (live[i].forward != live[0].forward) {
          partner = i;
          break;
        }
      for (std::size_t i = 1; i < live.size(); ++i)
        if (i != partner) drop[live[i].face] = 1;
    }
    first = last;
  }
  std::size_t out = 0;
  for (FaceId t = 0; t < triangles.size(); ++t)
    if (!drop[t]) triangles[out++] = triangles[t];
  removed = triangles.size() - out;
  triangles.resize(out);
  return edges;
}

/// The corner of triangle `t` at `v` replaced by `w`.
void replace_corner(Triangle& t, PointId v, PointId w) {
  for (PointId& p : t)
    if (p == v) p = w;
}

}  // namespace

ManifoldRepair make_manifold(Mesh& mesh) {
  ManifoldRepair r;
  r.nonmanifold_edges = remove_extra_triangles(mesh.triangles, r.triangles_removed);
  const std::size_t n = mesh.vertices.size();
  const VertexTriangles vt = vertex_triangles(mesh.triangles, n);
  const bool indexed = mesh.vertex_input_index.size() == n;
  std::vector<int> label, size;
  for (PointId v = 0; v < n; ++v) {
    const std::span<const FaceId> around = vt.of(v);
    if (around.size() < 2) continue;
    const int keep = mesh::label_fans(mesh.triangles, around, v, label, size);
    if (size[keep] == static_cast<int>(around.size())) continue;
    ++r.pinched_vertices;
    std::vector<PointId> copy(around.size(), kNone);  // per fan root: its vertex
    for (std::size_t i = 0; i < around.size(); ++i) {
      if (label[i] == keep) continue;
      if (copy[label[i]] == kNone) {
        copy[label[i]] = static_cast<PointId>(mesh.vertices.size());
        mesh.vertices.push_back(mesh.vertices[v]);
        if (indexed) mesh.vertex_input_index.push_back(mesh.vertex_input_index[v]);
        ++r.vertices_split;
      }
      replace_corner(mesh.triangles[around[i]], v, copy[label[i]]);
    }
  }
  return r;
}

}  // namespace crust
