// Internal to the mesh layer: the fold test over candidate neighbours.
#pragma once

#include <vector>

#include "crust/mesh/mesh_queries.hpp"
#include "crust/util/types.hpp"

namespace crust::detail {

inline bool has_vertex(const Triangle& t, PointId v) { return t[0] == v || t[1] == v || t[2] == v; }

inline Vec3 triangle_normal_of(const std::vector<Vec3>& p, const Triangle& t) {
  return cross(p[t[1]] - p[t[0]], p[t[2]] - p[t[0]]);
}

/// Whether triangle t faces against the summed unit normals of its edge neighbours, found
/// among `candidates(a)` for each of its vertices a.
template <class Candidates>
bool folded_among(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles, FaceId t,
                  const Candidates& candidates) {
  const Triangle& tr = triangles[t];
  Vec3 around{0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    const PointId a = tr[k], b = tr[(k + 1) % 3];
    for (const FaceId g : candidates(a)) {
      if (g != t && has_vertex(triangles[g], a) && has_vertex(triangles[g], b)) {
        const Vec3 ng = triangle_normal_of(points, triangles[g]);
        if (norm(ng) > 0) around += normalized(ng);
      }
    }
  }
  return faces_against(triangle_normal_of(points, tr), around);
}

}  // namespace crust::detail
