// Vertex -> incident triangles, as compressed rows (a counting sort over the corners).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "crust/util/types.hpp"

namespace crust {

struct VertexTriangles {
  std::vector<std::size_t> offsets;  // triangles of v: tris[offsets[v] .. offsets[v+1])
  std::vector<FaceId> tris;
  std::span<const FaceId> of(PointId v) const { return {tris.data() + offsets[v], offsets[v + 1] - offsets[v]}; }
};

VertexTriangles vertex_triangles(const std::vector<Triangle>& triangles, std::size_t vertex_count);

}  // namespace crust
