// What the layers above ask of a triangle mesh: boundary edges and fold-overs (the repair,
// the replay, the translation back and `crust inspect` use these; vertex_triangles.hpp has
// the vertex-triangle rows and stars, mesh_topology.hpp the whole topology).
#pragma once

#include <cstddef>
#include <vector>

#include "crust/mesh/vertex_triangles.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// Calls `out(b, t)` for every boundary edge a -> b of a triangle t at vertex a, in t's
/// orientation: an edge of a non-degenerate triangle that no other non-degenerate triangle
/// has. Reads only a's row of `vt`, so callers split the vertices among threads; over all
/// vertices every boundary edge is found once.
template <class Out>
void boundary_edges_at(const std::vector<Triangle>& triangles, const VertexTriangles& vt, PointId a, Out&& out) {
  const auto around = vt.of(a);
  for (const FaceId t : around) {
    const Triangle& tr = triangles[t];
    if (is_degenerate(tr)) continue;
    const PointId b = tr[tr[0] == a ? 1 : (tr[1] == a ? 2 : 0)];
    bool shared = false;
    for (const FaceId s : around) {
      const Triangle& o = triangles[s];
      if (s != t && (o[0] == b || o[1] == b || o[2] == b) && !is_degenerate(o)) {
        shared = true;
        break;
      }
    }
    if (!shared) out(b, t);
  }
}

/// Number of boundary edges (boundary_edges_at) of `triangles` over vertex_count vertices.
std::size_t count_boundary_edges(const std::vector<Triangle>& triangles, std::size_t vertex_count);

/// The fold test: a triangle with normal `normal` is folded over when it faces against
/// `around`, the sum of its edge neighbours' unit normals.
inline bool faces_against(const Vec3& normal, const Vec3& around) {
  return norm(around) > 0 && dot(normal, around) < 0;
}

/// Triangles that face against the summed unit normals of their edge neighbours
/// (faces_against), in increasing order; `vt` are the rows of `triangles`.
std::vector<FaceId> folded_triangles(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                                     const VertexTriangles& vt);

/// The same for a mesh.
std::vector<FaceId> fold_over_triangles(const Mesh& mesh);

}  // namespace crust
