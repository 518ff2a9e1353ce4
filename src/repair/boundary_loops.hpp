// Boundary loops as the hole filling needs them (thesis 9.3, Fig. 9.17): the loop's vertices
// and, for each loop edge, the triangle on it. Implemented in hole_tracing.cpp.
#pragma once

#include <vector>

#include "crust/util/types.hpp"
#include "crust/mesh/vertex_triangles.hpp"

namespace crust::detail {

/// One boundary loop. Edge i runs from vertices[i] to vertices[(i + 1) % n], opposite to the
/// direction in which its only triangle faces[i] traverses it.
struct TracedLoop {
  std::vector<PointId> vertices;
  std::vector<FaceId> faces;
};

/// Traces every boundary loop of `triangles` (`vt` = their vertex-triangle rows). At a vertex
/// with more than one unused outgoing boundary edge the next edge is chosen with the
/// half-space rule of Fig. 9.17 (see choose_next_edge in hole_tracing.cpp). `normals` are
/// unit point normals of arbitrary sign (ignored when their count differs from the points').
std::vector<TracedLoop> trace_loops(const std::vector<Vec3>& points, const std::vector<Vec3>& normals,
                                    const std::vector<Triangle>& triangles, const VertexTriangles& vt);

/// Throws crust::Error (geometry) naming `caller` when a triangle references a missing point.
void check_triangle_indices(const std::vector<Vec3>& points, const std::vector<Triangle>& triangles,
                            const char* caller);

}  // namespace crust::detail
