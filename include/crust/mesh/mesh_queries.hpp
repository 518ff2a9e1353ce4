// What the layers above ask of a triangle mesh: boundary edges and fold-overs (the repair,
// the replay, the translation back and `crust inspect` use these; vertex_triangles.hpp has
// the vertex-triangle rows and stars, mesh_topology.hpp the whole topology).
#pragma once

#include <cstddef>
#include <vector>

#include "crust/mesh/vertex_triangles.hpp"
#include "crust/util/types.hpp"

namespace crust {

/// Number of edges of `triangles` (over vertex_count vertices) with exactly one triangle.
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
