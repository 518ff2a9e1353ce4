// Edges of a triangle soup: edge ids per triangle corner and the triangles of each edge.
#pragma once

#include <array>
#include <vector>

#include "crust/util/types.hpp"
#include "crust/mesh/vertex_triangles.hpp"

namespace crust::detail {

struct EdgeAdjacency {
  // Edge k of triangle t joins corners k and (k+1)%3; its id is tri_edges[t][k].
  std::vector<std::array<std::uint32_t, 3>> tri_edges;
  std::vector<std::array<PointId, 2>> edge_ends;  // (smaller, larger) point id
  std::vector<std::size_t> offsets;               // triangles of edge e: tris[offsets[e]..offsets[e+1])
  std::vector<FaceId> tris;
  std::size_t edge_count() const { return edge_ends.size(); }
};

/// Linear in the triangles: an edge's triangles are found among the triangles of one end.
inline EdgeAdjacency build_edge_adjacency(const std::vector<Triangle>& triangles, const VertexTriangles& vt) {
  EdgeAdjacency adj;
  adj.tri_edges.assign(triangles.size(), {kNone, kNone, kNone});
  adj.tris.reserve(triangles.size() * 3);
  for (FaceId t = 0; t < triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) {
      if (adj.tri_edges[t][k] != kNone) continue;
      const PointId a = triangles[t][k], b = triangles[t][(k + 1) % 3];
      const auto e = static_cast<std::uint32_t>(adj.edge_ends.size());
      adj.edge_ends.push_back({std::min(a, b), std::max(a, b)});
      adj.offsets.push_back(adj.tris.size());
      for (const FaceId s : vt.of(a)) {
        const Triangle& o = triangles[s];
        for (int j = 0; j < 3; ++j) {
          const PointId x = o[j], y = o[(j + 1) % 3];
          if ((x == a && y == b) || (x == b && y == a)) {
            adj.tri_edges[s][j] = e;
            adj.tris.push_back(s);
            break;
          }
        }
      }
    }
  adj.offsets.push_back(adj.tris.size());
  return adj;
}

}  // namespace crust::detail
