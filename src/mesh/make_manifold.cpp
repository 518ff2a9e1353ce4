// Non-manifold edges and pinched vertices repaired before an output is written (make_manifold.hpp).
#include "crust/mesh/make_manifold.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "crust/mesh/vertex_triangles.hpp"
#include "mesh/vertex_fans.hpp"

namespace crust {

namespace {

struct EdgeUse {
  PointId a, b;  // a < b
  FaceId t;
  bool forward;  // the triangle runs a -> b
};

/// Removes the triangles beyond two on each edge of three or more; returns the edges.
std::size_t remove_extra_triangles(std::vector<Triangle>& triangles, std::size_t& removed) {
  std::vector<EdgeUse> uses;
  uses.reserve(3 * triangles.size());
  for (FaceId t = 0; t < triangles.size(); ++t)
    for (int i = 0; i < 3; ++i) {
      const PointId p = triangles[t][i], q = triangles[t][(i + 1) % 3];
      uses.push_back({std::min(p, q), std::max(p, q), t, p < q});
    }
  std::sort(uses.begin(), uses.end(), [](const EdgeUse& x, const EdgeUse& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.t < y.t;
  });
  std::vector<std::uint8_t> drop(triangles.size(), 0);
  std::size_t edges = 0;
  for (std::size_t first = 0; first < uses.size();) {
    std::size_t last = first;
    while (last < uses.size() && uses[last].a == uses[first].a && uses[last].b == uses[first].b) ++last;
    std::vector<std::size_t> live;  // triangles not dropped at another edge yet
    for (std::size_t u = first; u < last; ++u)
      if (!drop[uses[u].t]) live.push_back(u);
    if (live.size() > 2) {
      ++edges;
      std::size_t partner = live[1];
      for (std::size_t i = 1; i < live.size(); ++i)
        if (uses[live[i]].forward != uses[live[0]].forward) {
          partner = live[i];
          break;
        }
      for (std::size_t i = 1; i < live.size(); ++i)
        if (live[i] != partner) drop[uses[live[i]].t] = 1;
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
