// Vertex -> incident triangles, as compressed rows (a counting sort over the corners).
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <span>
#include <vector>

#include "crust/util/types.hpp"

namespace crust {

struct VertexTriangles {
  std::vector<std::size_t> offsets;  // triangles of v: tris[offsets[v] .. offsets[v+1])
  std::vector<FaceId> tris;
  /// Rows changed since (update_vertex_triangles): per vertex 1 + its row in changed_rows,
  /// 0 for none; empty while no row has changed.
  std::vector<std::uint32_t> changed;
  std::vector<std::vector<FaceId>> changed_rows;
  std::span<const FaceId> of(PointId v) const {
    if (!changed.empty() && changed[v] != 0) return changed_rows[changed[v] - 1];
    return {tris.data() + offsets[v], offsets[v + 1] - offsets[v]};
  }
};

/// The rows of `triangles`' vertices, each in increasing triangle order.
VertexTriangles vertex_triangles(const std::vector<Triangle>& triangles, std::size_t vertex_count);

/// The rows after a local change, as vertex_triangles would build them anew: `replaced` holds
/// the faces overwritten with their former corners, and the faces from `first_new` on are new.
/// Costs the rows of the vertices involved, not the mesh (hole filling updates it after every
/// hole it closes).
void update_vertex_triangles(VertexTriangles& vt, const std::vector<Triangle>& triangles,
                             const std::vector<std::pair<FaceId, Triangle>>& replaced, std::size_t first_new);

}  // namespace crust
